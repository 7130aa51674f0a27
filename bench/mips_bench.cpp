// MIPS optimizers (local, hierarchical, each with and without Anderson acceleration; hierarchical
// + Newton on the finest level; global) vs
// CGAL 5.5 ARAP_parameterizer_3 on the same meshes in one run: time to converge, time to reach
// 0.1% above the best energy found, final E_M, flipped triangles (CGAL's counted by our metrics).
// Every run is a forked child (its own peak memory, a time cap that kills it); all start from
// the same mesh in memory (I/O excluded) and the MIPS runs from the same shape-preserving map
// with circle boundary. That map is computed in a child of its own too: the parent never starts
// TBB, whose worker threads a forked child would not have (its parallel loops then run on one
// thread: lion-head-loop2's hierarchical + Newton took 22 s instead of 14 s that way).
// Usage: bench_mips [data-dir] [out-dir] [max-level] [local-max-seconds] [arap-max-seconds]
//   max-level 2 adds lion-head Loop-subdivided twice (133k vertices; written to out-dir once);
//   flat local (tolerance 1e-9) stops after local-max-seconds (default 120) and is skipped on
//   that mesh (its Gauss-Seidel-like sweeps need far more than 30,000 sweeps there), where the
//   thesis's hierarchical (local sweeps on every level) gets the same budget; CGAL ARAP is
//   killed after arap-max-seconds (default 600). Writes out-dir/mips-convergence-<mesh>.png:
//   E_M / best - 1 against seconds for each run of ours.
#include "bench_util.hpp"

#include <mercator/io/mesh_io.hpp>
#include <mercator/metrics/distortion.hpp>
#include <mercator/param/linear.hpp>
#include <mercator/param/mips.hpp>
#include <mercator/remesh/subdivision.hpp>
#include <mercator/render/plot.hpp>

#include <CGAL/Surface_mesh_parameterization/ARAP_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>

namespace fs = std::filesystem;
namespace SMP = CGAL::Surface_mesh_parameterization;
using namespace mercator;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
//! Flat local runs on with this tolerance (the default 1e-6 stops it 0.6% above the minimum on
//! lion-head, where it still gains 1e-8 per sweep after 5,000 sweeps), so that its time to
//! 0.1% of the best is measured within local-max-seconds.
constexpr double kLocalTolerance = 1e-9;

struct Run {
  std::string name;
  bool ok = false;            // the child reported back (not killed by its time cap)
  bool stopped = false;       // the MIPS run hit its time budget before converging
  double seconds = kNaN;      // wall, in-process
  double cpu_seconds = kNaN;  // user + system of the child (all its threads)
  double energy = kNaN;
  double flips = kNaN;
  double sweeps = kNaN;
  double peak_mb = kNaN;
  std::vector<std::pair<double, double>> trace;  // (seconds since start, finest-level E_M)
};

double cpu_seconds_self() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

//! Runs work() in a child killed after cap_seconds; work fills a Run, sent back through a pipe
//! as doubles: ok, stopped, seconds, cpu, energy, flips, sweeps, then (t, E) pairs.
Run in_child(const std::string& name, double cap_seconds, const std::function<void(Run&)>& work) {
  Run run;
  run.name = name;
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    close(fds[0]);
    alarm(static_cast<unsigned>(std::ceil(cap_seconds)));
    std::vector<double> out;
    try {
      Run r;
      r.name = name;
      const double cpu0 = cpu_seconds_self();
      work(r);
      r.cpu_seconds = cpu_seconds_self() - cpu0;
      out = {1.0, r.stopped ? 1.0 : 0.0, r.seconds, r.cpu_seconds, r.energy, r.flips, r.sweeps};
      for (const auto& [t, e] : r.trace) {
        out.push_back(t);
        out.push_back(e);
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench child %s failed: %s\n", name.c_str(), e.what());
    }
    const char* p = reinterpret_cast<const char*>(out.data());
    std::size_t left = out.size() * sizeof(double);
    while (left > 0) {
      const ssize_t n = write(fds[1], p, left);
      if (n <= 0) _exit(2);
      p += n;
      left -= static_cast<std::size_t>(n);
    }
    _exit(0);
  }
  close(fds[1]);
  std::vector<double> in;
  double buf[512];
  for (;;) {
    const ssize_t n = read(fds[0], buf, sizeof buf);
    if (n <= 0) break;
    in.insert(in.end(), buf, buf + n / static_cast<ssize_t>(sizeof(double)));
  }
  close(fds[0]);
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  run.peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
  if (in.size() >= 7 && in[0] == 1.0) {
    run.ok = true;
    run.stopped = in[1] != 0.0;
    run.seconds = in[2];
    run.cpu_seconds = in[3];
    run.energy = in[4];
    run.flips = in[5];
    run.sweeps = in[6];
    for (std::size_t i = 7; i + 1 < in.size(); i += 2) run.trace.push_back({in[i], in[i + 1]});
  } else {
    run.name += WIFSIGNALED(status) && WTERMSIG(status) == SIGALRM
                    ? " (killed at " + std::to_string(int(cap_seconds)) + " s)"
                    : " (failed)";
  }
  return run;
}

// anderson_depth 0: the thesis's plain sweeps ("plain" in the table); tolerance < 0: the default.
Run run_mips(const SurfaceMesh& mesh, const std::vector<Vec2>& init, MipsOptimizer o,
             bool finest_newton, double max_seconds, int anderson_depth = 10,
             double tolerance = -1.0) {
  const std::string name = to_string(o) + (finest_newton ? " + Newton" : "") +
                           (o != MipsOptimizer::global && anderson_depth == 0 ? " plain" : "");
  return in_child(name, max_seconds + 120.0, [&](Run& run) {
    MipsOptions options;
    options.optimizer = o;
    options.finest_newton = finest_newton;
    options.anderson_depth = anderson_depth;
    options.max_sweeps = 1000000;  // the time budget stops flat local, not a sweep count
    if (tolerance >= 0.0) options.tolerance = tolerance;
    const auto start = std::chrono::steady_clock::now();
    bool stop = false;
    int sweeps = 0;
    options.progress = [&](const MipsProgress& p) {
      if (p.finest) run.trace.push_back({bench::seconds_since(start), p.energy});
      sweeps = p.total_sweeps;
      if (bench::seconds_since(start) > max_seconds) stop = true;
    };
    MipsSolver solver(mesh, init, options);
    while (!stop && solver.step()) {
    }
    run.seconds = bench::seconds_since(start);
    run.sweeps = sweeps;
    run.stopped = !solver.finished();
    // Stopped by the budget: the map as it is (finish() would run on to the end); on a coarse
    // level of the hierarchy there is no map of the whole mesh yet.
    if (run.stopped && solver.level() + 1 < solver.levels()) return;
    const std::vector<Vec2> uv = run.stopped ? solver.uv() : solver.finish().uv;
    const DistortionMetrics m = measure_distortion(mesh, uv);
    run.energy = m.mips_energy;
    run.flips = static_cast<double>(m.flipped_triangles);
  });
}

Run run_arap(const SurfaceMesh& input, double cap_seconds) {
  return in_child("CGAL ARAP", cap_seconds, [&](Run& run) {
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
    run.seconds = bench::seconds_since(start);
    if (err != SMP::OK) std::fprintf(stderr, "CGAL ARAP: error %d\n", int(err));
    std::vector<Vec2> uv(mesh.number_of_vertices());
    for (Vertex v : mesh.vertices()) uv[v.idx()] = {uvmap[v].x(), uvmap[v].y()};
    const DistortionMetrics m = measure_distortion(mesh, uv);
    run.energy = m.mips_energy;  // valid faces only; flipped ones are excluded from E_M
    run.flips = static_cast<double>(m.flipped_triangles);
  });
}

//! The shape-preserving map with circle boundary, computed in a child process (see the top).
std::vector<Vec2> initial_map(const SurfaceMesh& mesh) {
  const std::size_t n = mesh.number_of_vertices();
  const std::vector<double> xy = bench::run_values_in_child(2 * n, [&] {
                                   const std::vector<Vec2> uv = parameterize_linear(mesh).uv;
                                   std::vector<double> out;
                                   out.reserve(2 * n);
                                   for (const Vec2& p : uv) out.insert(out.end(), {p.x(), p.y()});
                                   return out;
                                 }).values;
  std::vector<Vec2> uv(n);
  for (std::size_t v = 0; v < n; ++v) uv[v] = {xy[2 * v], xy[2 * v + 1]};
  return uv;
}

double time_to_reach(const Run& r, double target) {
  for (const auto& [t, e] : r.trace)
    if (e <= target) return t;
  return kNaN;
}

std::string number(double x, const char* format) {
  if (std::isnan(x)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, format, x);
  return b;
}

//! out/mips-convergence-<mesh>.png: E_M / best - 1 of the finest level against seconds, one line
//! per run of ours (log-log).
void plot_convergence(const fs::path& out, const std::string& mesh, const std::vector<Run>& runs,
                      double best) {
  PlotOptions plot;
  std::string file = mesh;
  for (char& c : file)
    if (c == ' ') c = '-';
  plot.path = out / ("mips-convergence-" + file + ".png");
  plot.title = "MIPS on " + mesh + ": distance to the lowest energy found";
  plot.x_label = "seconds";
  plot.y_label = "E_M / best - 1";
  plot.log_x = plot.log_y = true;
  for (const Run& r : runs) {
    if (r.trace.empty()) continue;
    PlotSeries line;
    line.name = r.name;
    for (const auto& [t, e] : r.trace) {
      line.xs.push_back(t);
      line.ys.push_back(e / best - 1.0);
    }
    plot.series.push_back(std::move(line));
  }
  const PlotResult drawn = plot_lines(plot);
  for (const std::string& w : drawn.warnings) std::fprintf(stderr, "plot: %s\n", w.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path data = argc > 1 ? fs::path(argv[1]) : fs::path("../shared/data/meshes");
  const fs::path out = argc > 2 ? fs::path(argv[2]) : fs::path("bench-out");
  const int max_level = argc > 3 ? std::atoi(argv[3]) : 2;
  const double local_budget = argc > 4 ? std::atof(argv[4]) : 120.0;
  const double arap_cap = argc > 5 ? std::atof(argv[5]) : 600.0;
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
      "| mesh | faces | optimizer | seconds (CPU) | s to 0.1%% of best | sweeps / its | E_M | "
      "E_M / best | flipped | peak MB |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& [name, mesh] : cases) {
    const std::vector<Vec2> init = initial_map(mesh);
    const bool big = mesh.number_of_faces() > 100000;
    std::vector<Run> runs;
    runs.push_back(run_mips(mesh, init, MipsOptimizer::hierarchical, true, 600.0));
    runs.push_back(run_mips(mesh, init, MipsOptimizer::global, false, 600.0));
    for (int depth : {10, 0})
      runs.push_back(run_mips(mesh, init, MipsOptimizer::hierarchical, false,
                              big ? local_budget : 600.0, depth));
    if (!big)
      for (int depth : {10, 0})
        runs.push_back(run_mips(mesh, init, MipsOptimizer::local, false, local_budget, depth,
                                kLocalTolerance));
    double best = std::numeric_limits<double>::infinity();
    for (const Run& r : runs)
      if (r.ok && r.flips == 0.0) best = std::min(best, r.energy);
    plot_convergence(out, name, runs, best);
    runs.push_back(run_arap(mesh, arap_cap));
    const double faces = double(mesh.number_of_faces());
    for (const Run& r : runs) {
      std::string label = r.name + (r.stopped ? " (stopped)" : "");
      std::printf(
          "| %s | %.0f | %s | %s (%s) | %s | %s | %s | %s | %s | %s |\n", name.c_str(), faces,
          label.c_str(), number(r.seconds, "%.3f").c_str(), number(r.cpu_seconds, "%.2f").c_str(),
          number(time_to_reach(r, 1.001 * best), "%.3f").c_str(), number(r.sweeps, "%.0f").c_str(),
          number(r.energy, "%.2f").c_str(), number(r.energy / best, "%.5f").c_str(),
          number(r.flips, "%.0f").c_str(), number(r.peak_mb, "%.0f").c_str());
    }
    if (big) std::printf("| %s | %.0f | local | skipped | | | | | | |\n", name.c_str(), faces);
    std::fflush(stdout);
  }
  std::printf("\none run each (in-process, mesh in memory, forked children); %s\n",
              bench::machine_description().c_str());
  return 0;
}
