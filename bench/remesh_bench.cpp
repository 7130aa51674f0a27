// Subdivision-connectivity remeshing (thesis 3.2) to about 100k faces, by stage, with peak
// memory and quality (Hausdorff both ways relative to the bounding-box diagonal, minimum angle,
// valence-6 share of the interior vertices and of those off the base mesh), next to CGAL 5.5's
// Polygon_mesh_processing::isotropic_remeshing (3 iterations) with the target edge length that
// gives the same face count, on the same input in the same run. Every measurement is a forked
// child (its own peak memory); quality is measured after the timed work. CPU s: user + system
// seconds of the child's process over the timed work (all threads), the figure to compare on a
// loaded machine. On the disc also the regular quad remesh (thesis 3.3, 1 x 1 base grid) with
// its Hausdorff distance, measured on the grid split into two triangles per quad.
// Inputs: lion-head after one Loop subdivision (67k faces, a disc; also the quad rows), lion-head
// and nefertiti (discs), camel (closed genus 0), elephant (genus 3).
// Usage: bench_remesh [data-dir] [repetitions=3] [faces=100000] [mesh-name-filter]
#include "bench_util.hpp"

#include <mercator/io/mesh_io.hpp>
#include <mercator/remesh/quad.hpp>
#include <mercator/remesh/quality.hpp>
#include <mercator/remesh/subdivision.hpp>
#include <mercator/remesh/subdivision_remesh.hpp>

#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>

#include <sys/resource.h>

#include <cmath>
#include <filesystem>

namespace fs = std::filesystem;
namespace PMP = CGAL::Polygon_mesh_processing;
using namespace mercator;

namespace {

struct Input {
  std::string name;
  SurfaceMesh mesh;
};

// faces, H remesh->input, H input->remesh, min angle, valence-6 share (interior), valence-6
// share of the vertices off the base mesh and the boundary
std::vector<double> quality_values(const SurfaceMesh& input, const SurfaceMesh& remesh,
                                   int base_vertices) {
  const RemeshQuality q = measure_remesh_quality(input, remesh);
  int off_base = 0, six = 0;
  for (Vertex v : remesh.vertices()) {
    if (static_cast<int>(v.idx()) < base_vertices || remesh.is_border(v)) continue;
    ++off_base;
    six += remesh.degree(v) == 6;
  }
  return {static_cast<double>(remesh.number_of_faces()),
          q.hausdorff_remesh_to_input,
          q.hausdorff_input_to_remesh,
          q.min_angle_degrees,
          q.valence6_share,
          off_base ? double(six) / off_base : 0.0};
}

// CPU seconds (user + system, all threads) of this process so far.
double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// total, param/atlas, base, refine, solve, lift, relax + quality (6) + CPU seconds
constexpr std::size_t kOurs = 14;

std::vector<double> ours(const SurfaceMesh& input, long long faces) {
  SubdivisionRemeshOptions o;
  o.target_faces = faces;
  const double cpu0 = cpu_seconds();
  const SubdivisionRemesh r = remesh_subdivision(input, o);
  const double cpu = cpu_seconds() - cpu0;
  std::vector<double> v = {r.seconds_total, r.seconds_param, r.seconds_base, r.seconds_refine,
                           r.seconds_solve, r.seconds_lift,  r.seconds_relax};
  const std::vector<double> q = quality_values(input, r.mesh, r.level_vertices[0]);
  v.insert(v.end(), q.begin(), q.end());
  v.push_back(cpu);
  return v;
}

// The regular quad remesh (thesis 3.3) of a disc, base grid 1 x 1, 2^J x 2^J quads with J such
// that the triangulated grid has about `faces` triangles: total, param, solve, lift seconds,
// quads, H r->i, H i->r (of the grid split into two triangles per quad), CPU seconds.
constexpr std::size_t kQuad = 8;

std::vector<double> quad(const SurfaceMesh& input, long long faces, RemeshWeights weights) {
  QuadRemeshOptions o;
  o.weights = weights;
  o.levels =
      std::clamp(static_cast<int>(std::lround(std::log(faces / 2.0) / std::log(4.0))), 0, 12);
  const double cpu0 = cpu_seconds();
  const QuadRemesh r = remesh_quad(input, o);
  const double cpu = cpu_seconds() - cpu0;
  SurfaceMesh t;
  for (const Vec3& p : r.points) t.add_vertex(Point3(p.x(), p.y(), p.z()));
  for (int i = 0; i < r.m; ++i)
    for (int j = 0; j < r.n; ++j) {
      const auto at = [&](int a, int b) { return Vertex(a * (r.n + 1) + b); };
      t.add_face(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      t.add_face(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  const RemeshQuality q = measure_remesh_quality(input, t);
  return {r.seconds_total,
          r.seconds_param,
          r.seconds_solve,
          r.seconds_lift,
          double(r.m) * r.n,
          q.hausdorff_remesh_to_input,
          q.hausdorff_input_to_remesh,
          cpu};
}

constexpr std::size_t kCgal = 8;  // seconds + quality (6) + CPU seconds

// Edge length of equilateral triangles that tile the area with `faces` faces.
double edge_length_for(const SurfaceMesh& mesh, double faces) {
  return std::sqrt(4.0 * PMP::area(mesh) / (std::sqrt(3.0) * faces));
}

std::vector<double> cgal(const SurfaceMesh& input, double edge) {
  SurfaceMesh mesh = input;
  const double cpu0 = cpu_seconds();
  const auto start = std::chrono::steady_clock::now();
  PMP::isotropic_remeshing(faces(mesh), edge, mesh, CGAL::parameters::number_of_iterations(3));
  mesh.collect_garbage();
  std::vector<double> v = {bench::seconds_since(start)};
  const double cpu = cpu_seconds() - cpu0;
  const std::vector<double> q = quality_values(input, mesh, 0);
  v.insert(v.end(), q.begin(), q.begin() + 5);
  v.push_back(q[4]);
  v.push_back(cpu);
  return v;
}

std::vector<double> medians(int repetitions, std::size_t count,
                            const std::function<std::vector<double>()>& work, double& peak_mb) {
  std::vector<std::vector<double>> runs;
  std::vector<double> peaks;
  for (int i = 0; i < repetitions; ++i) {
    const bench::ChildResult r = bench::run_values_in_child(count, work);
    runs.push_back(r.values);
    peaks.push_back(r.peak_rss_mb);
  }
  std::vector<double> m;
  for (std::size_t k = 0; k < count; ++k) {
    std::vector<double> column;
    for (const auto& r : runs) column.push_back(r[k]);
    m.push_back(bench::median(column));
  }
  peak_mb = bench::median(peaks);
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path data = argc > 1 ? argv[1] : "../shared/data/meshes";
  const int repetitions = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  const long long faces = argc > 3 ? std::atoll(argv[3]) : 100000;
  const std::string only = argc > 4 ? argv[4] : "";  // rows whose mesh name contains this
  std::vector<Input> inputs;
  {
    Input lion{"lion-head loop1 (disc)", read_mesh(data / "lion-head.off").mesh};
    (void)loop_subdivide(lion.mesh, {1});
    inputs.push_back(std::move(lion));
    inputs.push_back({"lion-head (disc)", read_mesh(data / "lion-head.off").mesh});
    inputs.push_back({"nefertiti (disc)", read_mesh(data / "nefertiti.off").mesh});
    inputs.push_back({"camel (closed, genus 0)", read_mesh(data / "camel.off").mesh});
    inputs.push_back({"elephant (genus 3)", read_mesh(data / "elephant.off").mesh});
  }
  std::printf(
      "Machine: %s. Medians of %d runs, each in its own process; seconds in-process, I/O and "
      "quality excluded. Target %lld faces. H: Hausdorff distance relative to the bounding-box "
      "diagonal (remesh->input / input->remesh); v6: valence-6 share of the interior vertices "
      "(all / off the base mesh).\n\n",
      bench::machine_description().c_str(), repetitions, faces);
  std::printf(
      "| mesh | faces in | method | faces | CPU s | total s | param/atlas s | base s | refine s | "
      "solve s | lift s | relax s | peak MB | H r->i | H i->r | min angle | v6 all | v6 off base "
      "|\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::fflush(stdout);  // before the forks, which would repeat a buffered header
  for (const Input& in : inputs) {
    if (in.name.find(only) == std::string::npos) continue;
    const std::size_t nf = in.mesh.number_of_faces();
    try {
      double mb = 0.0;
      const std::vector<double> m = medians(
          repetitions, kOurs, [&] { return ours(in.mesh, faces); }, mb);
      std::printf(
          "| %s | %zu | mercator remesh | %.0f | %.3f | %.3f | %.3f | %.4f | %.3f | %.3f | %.3f | "
          "%.3f | %.0f | %.4f | %.4f | %.1f | %.4f | %.4f |\n",
          in.name.c_str(), nf, m[7], m[13], m[0], m[1], m[2], m[3], m[4], m[5], m[6], mb, m[8],
          m[9], m[10], m[11], m[12]);
      std::fflush(stdout);
      if (in.name.find("loop1") != std::string::npos)
        for (RemeshWeights w : {RemeshWeights::uniform, RemeshWeights::area}) {
          const std::vector<double> qd = medians(
              repetitions, kQuad, [&] { return quad(in.mesh, faces, w); }, mb);
          std::printf(
              "| %s | %zu | mercator remesh --type quad --weights %s | %.0f quads | %.3f | %.3f | "
              "%.3f | | | %.3f | %.3f | | %.0f | %.4f | %.4f | | | |\n",
              in.name.c_str(), nf, to_string(w).c_str(), qd[4], qd[7], qd[0], qd[1], qd[2], qd[3],
              mb, qd[5], qd[6]);
          std::fflush(stdout);
        }
      const double edge = edge_length_for(in.mesh, m[7]);
      const std::vector<double> c = medians(
          repetitions, kCgal, [&] { return cgal(in.mesh, edge); }, mb);
      std::printf(
          "| %s | %zu | CGAL isotropic_remeshing | %.0f | %.3f | %.3f | | | | | | | %.0f | %.4f | "
          "%.4f | %.1f | %.4f | - |\n",
          in.name.c_str(), nf, c[1], c[7], c[0], mb, c[2], c[3], c[4], c[5]);
    } catch (const std::exception& e) {
      std::printf("| %s | failed: %s |\n", in.name.c_str(), e.what());
    }
    std::fflush(stdout);
  }
  return 0;
}
