// Edge-swap optimization (thesis 2.3.2): swap evaluations per second and full optimization
// times, next to a peer in the same run: the same greedy F2 algorithm written the usual way on
// CGAL's Surface_mesh (halfedge queries, face normals recomputed, lazy std::priority_queue,
// CGAL::Euler::flip_edge). Inputs: fandisk as it is, and fandisk and lion-head scrambled by
// seeded random valid flips (so there is much to optimize). Every measurement is a forked child
// (its own peak memory); the mesh is read and scrambled before, I/O excluded.
// Usage: bench_optimize [data-dir] [repetitions=5]
#include "bench_util.hpp"

#include <mercator/io/mesh_io.hpp>
#include <mercator/optimize/edge_swap.hpp>

#include <CGAL/boost/graph/Euler_operations.h>
#include <Eigen/Geometry>

#include <time.h>

#include <cmath>
#include <filesystem>
#include <queue>
#include <random>

namespace fs = std::filesystem;
using namespace mercator;

namespace {

//! CPU seconds of this process (all threads): the machine may be shared, wall time is noisy.
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

bool flippable(const SurfaceMesh& m, Edge e) {
  if (m.is_border(e)) return false;
  const Halfedge h = m.halfedge(e);
  const Vertex c = m.target(m.next(h)), d = m.target(m.next(m.opposite(h)));
  if (m.degree(m.source(h)) <= 3 || m.degree(m.target(h)) <= 3 || c == d) return false;
  return !CGAL::halfedge(c, d, m).second;
}

void scramble(SurfaceMesh& m, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, m.number_of_edges() - 1);
  for (int done = 0; done < count;) {
    const Edge e(static_cast<SurfaceMesh::size_type>(pick(rng)));
    if (!flippable(m, e)) continue;
    CGAL::Euler::flip_edge(m.halfedge(e), m);
    ++done;
  }
}

// ---------------------------------------------------------------- the CGAL peer (F2)
Vec3 vec(const Point3& p) {
  return {p.x(), p.y(), p.z()};
}
Vec3 unit_normal(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = (b - a).cross(c - a);
  const double l = n.norm();
  return l > 0 ? Vec3(n / l) : Vec3(Vec3::Zero());
}
double angle(const Vec3& n1, const Vec3& n2) {
  return std::atan2(n1.cross(n2).norm(), n1.dot(n2));
}
double edge_term(const SurfaceMesh& m, Halfedge h, const Vec3& n) {  // ||e|| |β| against face(opp)
  const Halfedge o = m.opposite(h);
  if (m.is_border(o)) return 0.0;
  const Vec3 p = vec(m.point(m.source(o))), q = vec(m.point(m.target(o)));
  const Vec3 r = vec(m.point(m.target(m.next(o))));
  return (q - p).norm() * angle(n, unit_normal(p, q, r));
}
Vec3 face_normal(const SurfaceMesh& m, Halfedge h) {
  return unit_normal(vec(m.point(m.source(h))), vec(m.point(m.target(h))),
                     vec(m.point(m.target(m.next(h)))));
}

//! The F2 swap value of edge e on the CGAL mesh (−inf if not flippable).
double cgal_gain(const SurfaceMesh& m, Edge e) {
  if (!flippable(m, e)) return -HUGE_VAL;
  const Halfedge h = m.halfedge(e), g = m.opposite(h);
  const Vec3 a = vec(m.point(m.source(h))), b = vec(m.point(m.target(h)));
  const Vec3 c = vec(m.point(m.target(m.next(h)))), d = vec(m.point(m.target(m.next(g))));
  const Vec3 n1 = face_normal(m, h), n2 = face_normal(m, g);
  double before = (b - a).norm() * angle(n1, n2);
  before += edge_term(m, m.next(h), n1) + edge_term(m, m.prev(h), n1);
  before += edge_term(m, m.next(g), n2) + edge_term(m, m.prev(g), n2);
  const Vec3 t1 = unit_normal(c, d, b), t2 = unit_normal(d, c, a);
  if (t1.isZero() || t2.isZero()) return -HUGE_VAL;
  double after = (d - c).norm() * angle(t1, t2);
  after += edge_term(m, m.next(h), t1) + edge_term(m, m.prev(g), t1);  // b-c, d-b
  after += edge_term(m, m.prev(h), t2) + edge_term(m, m.next(g), t2);  // c-a, a-d
  return 0.5 * (before - after);
}

//! Greedy F2 swaps on the CGAL mesh; returns {seconds, evaluations, swaps, F2 after}.
std::vector<double> cgal_optimize(SurfaceMesh m) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<int> version(m.number_of_edges(), 0);
  using Entry = std::tuple<double, int, int>;  // gain, edge, version
  std::priority_queue<Entry> queue;
  double evaluations = 0, swaps = 0;
  auto push = [&](Edge e) {
    ++evaluations;
    const double gain = cgal_gain(m, e);
    ++version[e.idx()];
    if (gain > 1e-10) queue.emplace(gain, static_cast<int>(e.idx()), version[e.idx()]);
  };
  for (Edge e : m.edges()) push(e);
  while (!queue.empty()) {
    const auto [gain, id, v] = queue.top();
    queue.pop();
    const Edge e(static_cast<SurfaceMesh::size_type>(id));
    if (v != version[id] || !flippable(m, e)) continue;
    const Halfedge h = m.halfedge(e);
    CGAL::Euler::flip_edge(h, m);
    ++swaps;
    std::vector<Edge> around;  // the butterfly: edges of the two faces and their neighbours
    for (Halfedge t : {h, m.opposite(h)})
      for (Halfedge x : CGAL::halfedges_around_face(t, m)) {
        around.push_back(m.edge(x));
        if (!m.is_border(m.opposite(x)))
          for (Halfedge y : CGAL::halfedges_around_face(m.opposite(x), m))
            around.push_back(m.edge(y));
      }
    std::sort(around.begin(), around.end());
    around.erase(std::unique(around.begin(), around.end()), around.end());
    for (Edge x : around) push(x);
  }
  const double seconds = bench::seconds_since(start);
  return {seconds, evaluations, swaps,
          smoothness_functional(m, SmoothnessFunctional::mean_curvature_l1)};
}

std::string load_average() {
  double l[3] = {0, 0, 0};
  if (getloadavg(l, 3) != 3) return "unknown";
  char text[64];
  std::snprintf(text, sizeof text, "%.1f %.1f %.1f", l[0], l[1], l[2]);
  return text;
}

struct Input {
  std::string name;
  SurfaceMesh mesh;
};

}  // namespace

int main(int argc, char** argv) {
  const fs::path data = argc > 1 ? fs::path(argv[1]) : fs::path("../shared/data/meshes");
  const int repetitions = argc > 2 ? std::atoi(argv[2]) : 5;
  std::vector<Input> inputs;
  inputs.push_back({"fandisk", read_mesh(data / "fandisk.off").mesh});
  SurfaceMesh f = inputs[0].mesh;
  scramble(f, 20000, 1);
  inputs.push_back({"fandisk, 20k random flips", f});
  SurfaceMesh lion = read_mesh(data / "lion-head.off").mesh;
  scramble(lion, 30000, 2);
  inputs.push_back({"lion-head, 30k random flips", lion});

  std::printf("Machine: %s; medians of %d runs, each in its own process.\n\n",
              bench::machine_description().c_str(), repetitions);
  std::printf("Load average at the start: %s\n\n", load_average().c_str());
  std::printf(
      "| mesh | faces | functional | F before | F after | swaps | evaluations | seconds | "
      "CPU seconds | evaluations per CPU s | peak MB |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Input& in : inputs) {
    for (SmoothnessFunctional fn :
         {SmoothnessFunctional::mean_curvature_l1, SmoothnessFunctional::mean_curvature_l2,
          SmoothnessFunctional::gauss_curvature_l1}) {
      std::vector<std::vector<double>> runs;
      std::vector<double> peak;
      for (int r = 0; r < repetitions; ++r) {
        const bench::ChildResult c = bench::run_values_in_child(6, [&] {
          SurfaceMesh m = in.mesh;
          const double cpu = cpu_seconds();
          const EdgeSwapResult x = optimize_edge_swaps(m, {.functional = fn});
          return std::vector<double>{x.seconds,
                                     static_cast<double>(x.evaluations),
                                     static_cast<double>(x.swaps),
                                     x.functional_before,
                                     x.functional_after,
                                     cpu_seconds() - cpu};
        });
        runs.push_back(c.values);
        peak.push_back(c.peak_rss_mb);
      }
      std::vector<double> seconds, cpu, rate;
      for (const auto& v : runs) {
        seconds.push_back(v[0]);
        cpu.push_back(v[5]);
        rate.push_back(v[1] / v[5]);
      }
      std::printf(
          "| %s | %zu | mercator %s | %.6g | %.6g | %.0f | %.0f | %.4f | %.4f | %.3g | %.0f |\n",
          in.name.c_str(), static_cast<std::size_t>(in.mesh.number_of_faces()),
          to_string(fn).c_str(), runs[0][3], runs[0][4], runs[0][2], runs[0][1],
          bench::median(seconds), bench::median(cpu), bench::median(rate), bench::median(peak));
    }
    std::vector<double> seconds, cpu, rate, peak;
    std::vector<double> last;
    for (int r = 0; r < repetitions; ++r) {
      const bench::ChildResult c = bench::run_values_in_child(5, [&] {
        const double start = cpu_seconds();
        std::vector<double> v = cgal_optimize(in.mesh);
        v.push_back(cpu_seconds() - start);
        return v;
      });
      seconds.push_back(c.values[0]);
      cpu.push_back(c.values[4]);
      rate.push_back(c.values[1] / c.values[4]);
      peak.push_back(c.peak_rss_mb);
      last = c.values;
    }
    std::printf(
        "| %s | %zu | CGAL flip_edge loop F2 | | %.6g | %.0f | %.0f | %.4f | %.4f | %.3g | %.0f "
        "|\n",
        in.name.c_str(), static_cast<std::size_t>(in.mesh.number_of_faces()), last[3], last[2],
        last[1], bench::median(seconds), bench::median(cpu), bench::median(rate),
        bench::median(peak));
  }
  return 0;
}
