// MIPS optimizers (local, hierarchical, global) vs CGAL 5.5 ARAP_parameterizer_3 on the same
// meshes in one run: time to converge, time to reach 0.1% above the best energy found, final
// E_M, flipped triangles. All start from / compare with the same mesh in memory (I/O excluded).
// Usage: bench_mips [data-dir] [out-dir] [max-level] [local-max-seconds]
#include "bench_util.hpp"

#include <mercator/io/mesh_io.hpp>
#include <mercator/metrics/distortion.hpp>
#include <mercator/param/linear.hpp>
#include <mercator/param/mips.hpp>
#include <mercator/remesh/subdivision.hpp>

#include <CGAL/Surface_mesh_parameterization/ARAP_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>

#include <filesystem>
#include <iostream>
#include <limits>

namespace fs = std::filesystem;
namespace SMP = CGAL::Surface_mesh_parameterization;
using namespace mercator;

namespace {

struct Run {
  std::string name;
  double seconds = 0.0;
  double energy = 0.0;
  std::size_t flips = 0;
  std::vector<std::pair<double, double>> trace;  // (seconds since start, finest-level E_M)
};

Run run_mips(const SurfaceMesh& mesh, const std::vector<Vec2>& init, MipsOptimizer o,
             double max_seconds) {
  MipsOptions options;
  options.optimizer = o;
  Run run{to_string(o)};
  const auto start = std::chrono::steady_clock::now();
  bool stop = false;
  options.progress = [&](const MipsProgress& p) {
    if (p.finest) run.trace.push_back({bench::seconds_since(start), p.energy});
    if (bench::seconds_since(start) > max_seconds) stop = true;
  };
  MipsSolver solver(mesh, init, options);
  while (!stop && solver.step()) {
  }
  MipsResult r = solver.finish();
  run.seconds = bench::seconds_since(start);
  const DistortionMetrics m = measure_distortion(mesh, r.uv);
  run.energy = m.mips_energy;
  run.flips = m.flipped_triangles;
  if (stop) run.name += " (stopped)";
  return run;
}

Run run_arap(const SurfaceMesh& input) {
  SurfaceMesh mesh = input;
  auto uvmap = mesh.add_property_map<Vertex, Kernel::Point_2>("v:uv").first;
  Halfedge border;
  for (Halfedge h : mesh.halfedges())
    if (mesh.is_border(h)) {
      border = h;
      break;
    }
  const auto start = std::chrono::steady_clock::now();
  const SMP::Error_code err =
      SMP::parameterize(mesh, SMP::ARAP_parameterizer_3<SurfaceMesh>(), border, uvmap);
  Run run{"CGAL ARAP"};
  run.seconds = bench::seconds_since(start);
  if (err != SMP::OK) run.name += " (error " + std::to_string(int(err)) + ")";
  std::vector<Vec2> uv(mesh.number_of_vertices());
  for (Vertex v : mesh.vertices()) uv[v.idx()] = {uvmap[v].x(), uvmap[v].y()};
  const DistortionMetrics m = measure_distortion(mesh, uv);
  run.energy = m.mips_energy;  // valid faces only; flipped ones are excluded from E_M
  run.flips = m.flipped_triangles;
  return run;
}

double time_to_reach(const Run& r, double target) {
  for (const auto& [t, e] : r.trace)
    if (e <= target) return t;
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path data = argc > 1 ? fs::path(argv[1]) : fs::path("../shared/data/meshes");
  const fs::path out = argc > 2 ? fs::path(argv[2]) : fs::path("bench-out");
  const int max_level = argc > 3 ? std::atoi(argv[3]) : 2;
  const double local_budget = argc > 4 ? std::atof(argv[4]) : 120.0;
  std::vector<std::pair<std::string, SurfaceMesh>> cases;
  cases.push_back({"nefertiti", read_mesh(data / "nefertiti.off").mesh});
  cases.push_back({"lion-head", read_mesh(data / "lion-head.off").mesh});
  if (max_level >= 2) {
    const fs::path big = out / "lion-head-loop2.off";
    if (!fs::exists(big)) {
      SurfaceMesh m = read_mesh(data / "lion-head.off").mesh;
      (void)loop_subdivide(m, {.levels = 2});
      fs::create_directories(out);
      write_mesh(big, m);
    }
    cases.push_back({"lion-head loop2", read_mesh(big).mesh});
  }
  std::printf(
      "| mesh | faces | optimizer | seconds | s to 0.1%% of best | E_M | E_M / faces | flipped |\n"
      "|---|---|---|---|---|---|---|---|\n");
  for (const auto& [name, mesh] : cases) {
    const std::vector<Vec2> init = parameterize_linear(mesh).uv;  // shape-preserving, circle
    std::vector<Run> runs;
    for (MipsOptimizer o :
         {MipsOptimizer::hierarchical, MipsOptimizer::global, MipsOptimizer::local})
      runs.push_back(run_mips(mesh, init, o, o == MipsOptimizer::local ? local_budget : 600.0));
    double best = std::numeric_limits<double>::infinity();
    for (const Run& r : runs) best = std::min(best, r.energy);
    runs.push_back(run_arap(mesh));
    const double faces = double(mesh.number_of_faces());
    for (const Run& r : runs)
      std::printf("| %s | %.0f | %s | %.3f | %.3f | %.2f | %.6f | %zu |\n", name.c_str(), faces,
                  r.name.c_str(), r.seconds, time_to_reach(r, 1.001 * best), r.energy,
                  r.energy / faces, r.flips);
    std::fflush(stdout);
  }
  std::printf("\none run each (in-process, mesh in memory); %s\n",
              bench::machine_description().c_str());
  return 0;
}
