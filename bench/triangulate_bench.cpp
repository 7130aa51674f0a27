// Triangulating point clouds (thesis 2.2): mercator triangulate next to CGAL's
// Advancing_front_surface_reconstruction (default parameters) and Open3D's ball pivoting
// (bench/triangulate_peers.py, Debian python3-open3d) on the same clouds in the same run:
// kitten.xyz, sphere_20k.xyz, the fandisk vertices, a 100k and a 1M sample of a Loop-subdivided
// lion-head's vertices (loop3: 534k vertices, loop4: 2.1M; the samples are drawn with a fixed
// seed). Each run is a child process that reads its cloud from a file (not timed), resets its
// peak-memory mark (/proc/self/clear_refs), and times the reconstruction only; the parent holds
// no meshes. The first run's triangles are then checked the same way for every method: points
// used, non-manifold edges / vertices (validate), boundary loops, genus and components (after
// build_mesh's repair), and the two-sided sampled Hausdorff distance to the ground truth in % of
// its bounding box diagonal (AABB tree; sphere: the unit sphere).
// Wall and CPU seconds (all threads of the child) are both given: the machine may be shared.
// Usage: bench_triangulate [data-dir=../shared/data] [out-dir=bench-out] [repetitions=3]
//                          [peers=bench/triangulate_peers.py] [only=clouds whose name has this]
//                          [open3d=1]
#include "../apps/program/allocator_tuning.hpp"
#include "bench_util.hpp"

#include <mercator/core/polygon_soup.hpp>
#include <mercator/core/topology.hpp>
#include <mercator/io/mesh_io.hpp>
#include <mercator/io/point_cloud_io.hpp>
#include <mercator/points/triangulate.hpp>
#include <mercator/remesh/subdivision.hpp>

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Advancing_front_surface_reconstruction.h>

#include <malloc.h>
#include <time.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

namespace fs = std::filesystem;
using namespace mercator;

namespace {

struct CloudCase {
  std::string name;
  fs::path cloud;         // XYZ
  fs::path ground_truth;  // mesh; empty: none; "sphere": the unit sphere
};

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

double cpu_seconds() {  // this process, all threads
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void reset_peak_memory() {
  std::ofstream("/proc/self/clear_refs") << "5";
}
double peak_memory_mb() {  // VmHWM since the last reset
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0.0;
}

std::vector<Vec3> read_xyz(const fs::path& path) {
  std::vector<Vec3> out;
  for (const Point3& p : read_point_cloud(path).points) out.emplace_back(p.x(), p.y(), p.z());
  return out;
}

void write_xyz(const fs::path& path, const std::vector<Vec3>& points) {
  PointCloud cloud;
  for (const Vec3& p : points) cloud.points.emplace_back(p.x(), p.y(), p.z());
  write_point_cloud(path, cloud);
}

std::vector<Vec3> vertices(const SurfaceMesh& m) {
  std::vector<Vec3> out;
  for (const Vertex v : m.vertices()) {
    const Point3& p = m.point(v);
    out.emplace_back(p.x(), p.y(), p.z());
  }
  return out;
}

// Writes the clouds and ground truths that are not in out_dir yet (in a child: the parent stays
// small, so the children's peak memory is their own).
std::vector<CloudCase> prepare(const fs::path& data, const fs::path& out) {
  std::vector<CloudCase> cases{
      {"kitten", data / "points/kitten.xyz", {}},
      {"sphere_20k", data / "points/sphere_20k.xyz", "sphere"},
      {"fandisk vertices", out / "fandisk.xyz", data / "meshes/fandisk.off"},
      {"lion-head loop3, 100k sample", out / "lion-100k.xyz", out / "lion-loop3.ply"},
      {"lion-head loop4, 1M sample", out / "lion-1m.xyz", out / "lion-loop4.ply"},
  };
  (void)bench::run_values_in_child(1, [&] {
    if (!fs::exists(cases[2].cloud))
      write_xyz(cases[2].cloud, vertices(read_mesh(cases[2].ground_truth).mesh));
    SurfaceMesh lion = read_mesh(data / "meshes/lion-head.off").mesh;
    std::mt19937_64 rng(19);
    for (const auto& [level, index, count] :
         {std::tuple{3, 3, std::size_t{100000}}, std::tuple{4, 4, std::size_t{1000000}}}) {
      while (static_cast<int>(lion.number_of_faces()) < 16674 * (1 << (2 * level)))
        (void)loop_subdivide(lion, {.levels = 1});
      if (!fs::exists(cases[index].ground_truth)) {
        WriteMeshOptions binary;
        binary.binary = true;
        write_mesh(cases[index].ground_truth, lion, binary);
      }
      if (!fs::exists(cases[index].cloud)) {
        std::vector<Vec3> all = vertices(lion);
        std::shuffle(all.begin(), all.end(), rng);
        all.resize(count);
        write_xyz(cases[index].cloud, all);
      }
    }
    return std::vector<double>{1.0};
  });
  return cases;
}

// ---------------------------------------------------------------- the methods

PolygonSoup soup_of(const SurfaceMesh& m) {
  PolygonSoup s;
  for (const Vertex v : m.vertices()) s.points.push_back(m.point(v));
  for (const Face f : m.faces()) {
    std::array<int, 3> t{};
    int i = 0;
    for (const Vertex v : CGAL::vertices_around_face(m.halfedge(f), m)) t[i++] = int(v);
    s.triangles.push_back(t);
  }
  return s;
}

PolygonSoup run_mercator(const std::vector<Vec3>& points) {
  const PointTriangulation r = triangulate_points(points);
  PolygonSoup s = soup_of(r.mesh);
  s.points.resize(points.size(), Point3(0, 0, 0));  // merged duplicates would be unused points
  return s;
}

// The same without the edge swaps of thesis 2.3 (--optimize none): what the F2 stage costs and
// gains.
PolygonSoup run_mercator_no_swaps(const std::vector<Vec3>& points) {
  TriangulateOptions options;
  options.optimize = std::nullopt;
  const PointTriangulation r = triangulate_points(points, options);
  PolygonSoup s = soup_of(r.mesh);
  s.points.resize(points.size(), Point3(0, 0, 0));
  return s;
}

PolygonSoup run_cgal_afsr(const std::vector<Vec3>& points) {
  PolygonSoup s;
  for (const Vec3& p : points) s.points.emplace_back(p.x(), p.y(), p.z());
  std::vector<std::array<std::size_t, 3>> facets;
  CGAL::advancing_front_surface_reconstruction(s.points.begin(), s.points.end(),
                                               std::back_inserter(facets));
  for (const auto& f : facets) s.triangles.push_back({int(f[0]), int(f[1]), int(f[2])});
  return s;
}

// ---------------------------------------------------------------- the checks

struct Quality {
  double used = 0.0, non_manifold_edges = 0.0, non_manifold_vertices = 0.0, loops = 0.0,
         genus = 0.0, components = 0.0, faces = 0.0, to_truth = NAN, from_truth = NAN;
};

using Primitive = CGAL::AABB_face_graph_triangle_primitive<SurfaceMesh>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

// Face centroids and edge midpoints of m (every stride-th).
std::vector<Point3> samples(const SurfaceMesh& m, std::size_t cap) {
  std::vector<Point3> out;
  const std::size_t stride = std::max<std::size_t>(1, (m.number_of_faces() * 5 / 2) / cap);
  std::size_t i = 0;
  for (const Face f : m.faces())
    if (i++ % stride == 0) {
      const Halfedge h = m.halfedge(f);
      out.push_back(
          CGAL::centroid(m.point(m.source(h)), m.point(m.target(h)), m.point(m.target(m.next(h)))));
    }
  for (const Edge e : m.edges())
    if (i++ % stride == 0)
      out.push_back(CGAL::midpoint(m.point(m.vertex(e, 0)), m.point(m.vertex(e, 1))));
  return out;
}

double max_distance(const std::vector<Point3>& from, const SurfaceMesh& to) {
  Tree tree(faces(to).first, faces(to).second, to);
  tree.accelerate_distance_queries();
  double worst = 0.0;
  for (const Point3& p : from)
    worst = std::max(worst, std::sqrt(CGAL::to_double(tree.squared_distance(p))));
  return worst;
}

// Fibonacci points on the unit sphere.
std::vector<Point3> unit_sphere_samples(int n) {
  std::vector<Point3> out;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1.0 - z * z);
    out.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  return out;
}

Quality check(const PolygonSoup& soup, const CloudCase& c) {
  Quality q;
  std::vector<std::uint8_t> used(soup.points.size(), 0);
  for (const auto& t : soup.triangles)
    for (const int v : t) used[v] = 1;
  q.used = 100.0 * static_cast<double>(std::count(used.begin(), used.end(), 1)) /
           static_cast<double>(soup.points.size());
  q.faces = static_cast<double>(soup.triangles.size());
  const ValidationReport v = validate(soup);
  q.non_manifold_edges = static_cast<double>(v.non_manifold_edges.count);
  q.non_manifold_vertices = static_cast<double>(v.non_manifold_vertices.count);
  if (soup.triangles.empty()) return q;
  const SurfaceMesh mesh = build_mesh(soup, {.remove_isolated_vertices = true}).mesh;
  const TopologySummary t = summarize_topology(mesh);
  q.loops = static_cast<double>(t.boundary_loop_lengths.size());
  q.genus = t.genus;
  q.components = t.components;
  if (c.ground_truth == "sphere") {
    double worst = 0.0;
    for (const Point3& p : samples(mesh, 1000000))
      worst = std::max(
          worst, std::abs(std::sqrt(CGAL::to_double((p - CGAL::ORIGIN).squared_length())) - 1.0));
    q.to_truth = 100.0 * worst / (2.0 * std::sqrt(3.0));
    q.from_truth = 100.0 * max_distance(unit_sphere_samples(200000), mesh) / (2.0 * std::sqrt(3.0));
  } else if (!c.ground_truth.empty()) {
    const SurfaceMesh truth = read_mesh(c.ground_truth).mesh;
    const double diagonal = bounding_box(truth).diagonal();
    q.to_truth = 100.0 * max_distance(samples(mesh, 1000000), truth) / diagonal;
    q.from_truth = 100.0 * max_distance(samples(truth, 1000000), mesh) / diagonal;
  }
  return q;
}

std::vector<double> to_values(double seconds, double peak, const Quality& q, double cpu) {
  return {seconds,
          peak,
          q.used,
          q.non_manifold_edges,
          q.non_manifold_vertices,
          q.loops,
          q.genus,
          q.components,
          q.faces,
          q.to_truth,
          q.from_truth,
          cpu};
}
constexpr std::size_t kValues = 12;

// One child run of an in-process method: {seconds, peak MB, quality...} (quality on `check`).
std::vector<double> run_method(const CloudCase& c,
                               const std::function<PolygonSoup(const std::vector<Vec3>&)>& method,
                               bool with_check) {
  const bench::ChildResult r = bench::run_values_in_child(kValues, [&] {
    const std::vector<Vec3> points = read_xyz(c.cloud);
    malloc_trim(0);
    reset_peak_memory();
    const auto start = std::chrono::steady_clock::now();
    const double cpu = cpu_seconds();
    const PolygonSoup soup = method(points);
    const double seconds = bench::seconds_since(start), peak = peak_memory_mb();
    const double used_cpu = cpu_seconds() - cpu;
    return to_values(seconds, peak, with_check ? check(soup, c) : Quality{}, used_cpu);
  });
  return r.values;
}

// Open3D through the Python script: it times `repetitions` runs itself and writes the first
// result; the triangles are then checked here like the others.
std::vector<double> run_open3d(const CloudCase& c, const std::string& script, int repetitions,
                               const fs::path& out) {
  const fs::path mesh = out / "open3d-result.ply", times = out / "open3d-times.txt";
  fs::remove(times);
  const std::string command = "/usr/bin/python3 " + script + " '" + c.cloud.string() + "' '" +
                              mesh.string() + "' " + std::to_string(repetitions) + " > '" +
                              times.string() + "'";
  if (std::system(command.c_str()) != 0) return {};
  double seconds = 0.0, peak = 0.0, cpu = 0.0;
  std::ifstream(times) >> seconds >> peak >> cpu;
  const bench::ChildResult r = bench::run_values_in_child(kValues, [&] {
    PolygonSoup soup = read_mesh_file(mesh).soup;
    soup.points.resize(read_point_cloud(c.cloud).points.size(), Point3(0, 0, 0));
    return to_values(seconds, peak, check(soup, c), cpu);
  });
  return r.values;
}

std::string cell(double v, const char* format) {
  if (std::isnan(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

void print_row(const std::string& cloud, std::size_t points, const std::string& method,
               const std::vector<double>& seconds, const std::vector<double>& cpu,
               const std::vector<double>& peaks, const std::vector<double>& q) {
  std::printf(
      "| %s | %zu | %s | %s | %s | %s | %s | %.0f / %.0f | %.0f | %.0f | %.0f | %s / %s |\n",
      cloud.c_str(), points, method.c_str(), cell(bench::median(seconds), "%.2f").c_str(),
      cell(bench::median(cpu), "%.2f").c_str(), cell(bench::median(peaks), "%.0f").c_str(),
      cell(q[2], "%.2f%%").c_str(), q[3], q[4], q[5], q[6], q[7], cell(q[9], "%.2f").c_str(),
      cell(q[10], "%.2f").c_str());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  // The allocator settings of the mercator program, inherited by every child: mercator's and
  // CGAL's runs both keep freed memory for reuse.
  mercator::program::keep_freed_memory_for_reuse();
  const fs::path data = argc > 1 ? fs::path(argv[1]) : fs::path("../shared/data");
  const fs::path out = argc > 2 ? fs::path(argv[2]) : fs::path("bench-out");
  const int repetitions = argc > 3 ? std::max(1, std::atoi(argv[3])) : 3;
  const std::string peers = argc > 4 ? argv[4] : "bench/triangulate_peers.py";
  const std::string only = argc > 5 ? argv[5] : "";
  const bool with_open3d = argc > 6 ? std::atoi(argv[6]) != 0 : true;
  fs::create_directories(out);
  const std::vector<CloudCase> cases = prepare(data, out);
  const bool open3d =
      with_open3d && std::system("/usr/bin/python3 -c 'import open3d' 2>/dev/null") == 0;

  std::printf(
      "Machine: %s; load average at the start: %s. Medians of %d runs, each in its own "
      "process; the cloud is read before the clock starts.%s\n\n",
      bench::machine_description().c_str(), load_average().c_str(), repetitions,
      open3d ? "" : " Open3D is not installed: its rows are left out.");
  std::printf(
      "| cloud | points | method | seconds | CPU seconds | peak MB | points used | non-manifold "
      "edges / "
      "vertices | boundary loops | genus | components | Hausdorff %% of diagonal (result to "
      "truth / truth to result) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::fflush(stdout);  // before the first fork: a child's exit would print the buffer again
  for (const CloudCase& c : cases) {
    if (c.name.find(only) == std::string::npos) continue;
    // counted in a child: the reader's TBB threads started here would leave every forked
    // child without worker threads (one core)
    const auto n = static_cast<std::size_t>(bench::run_values_in_child(1, [&] {
                                              return std::vector<double>{
                                                  double(read_point_cloud(c.cloud).points.size())};
                                            }).values[0]);
    for (const auto& [name, method] :
         {std::pair<std::string, std::function<PolygonSoup(const std::vector<Vec3>&)>>{
              "mercator triangulate", run_mercator},
          {"mercator triangulate --optimize none", run_mercator_no_swaps},
          {"CGAL advancing front", run_cgal_afsr}}) {
      std::vector<double> seconds, cpu, peaks, quality;
      for (int r = 0; r < repetitions; ++r) {
        try {
          const std::vector<double> v = run_method(c, method, r == 0);
          seconds.push_back(v[0]);
          peaks.push_back(v[1]);
          cpu.push_back(v[11]);
          if (r == 0) quality = v;
        } catch (const std::exception& e) {
          std::fprintf(stderr, "%s on %s failed: %s\n", name.c_str(), c.name.c_str(), e.what());
          break;
        }
      }
      if (!quality.empty())
        print_row(c.name, n, name, seconds, cpu, peaks, quality);
      else
        std::printf("| %s | %zu | %s | failed (the reason is on stderr) | | | | | | | | |\n",
                    c.name.c_str(), n, name.c_str());
    }
    if (open3d) {
      const std::vector<double> v = run_open3d(c, peers, repetitions, out);
      if (!v.empty()) print_row(c.name, n, "Open3D ball pivoting", {v[0]}, {v[11]}, {v[1]}, v);
    }
  }
  return 0;
}
