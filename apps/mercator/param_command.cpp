// mercator param MESH -o OUT.obj: linear parameterizations of disc meshes (thesis 1.2).
#include "cli_common.hpp"
#include "commands.hpp"
#include "outputs.hpp"

#include <mercator/error.hpp>
#include <mercator/metrics/distortion.hpp>
#include <mercator/param/linear.hpp>
#include <mercator/param/mips.hpp>

#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

namespace mercator::cli {
namespace {

struct ParamArgs {
  std::string mesh;
  std::string output;
  std::string method = "shape-preserving";
  std::string boundary = "circle";
  std::string corners;
  std::string corner_rule = "angle";
  std::string solver = "direct";
  double omega = 1.9;
  std::optional<double> tolerance;  // linear solvers: 1e-10; MIPS: 1e-6
  int max_iterations = 100000;
  // --method mips (thesis 1.3)
  std::string optimizer = "hierarchical";
  std::string init = "shape-preserving";
  std::string interior;
  int max_sweeps = 1000;
  bool finest_newton = false;
  int anderson = MipsOptions{}.anderson_depth;
  std::uint64_t seed = 1;
  std::string energy_trace;
  std::string convergence;
  std::string layout;
  std::string report;
  bool json = false;
  bool no_texture = false;
};

std::vector<int> parse_corners(const std::string& text) {
  std::vector<int> ids;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    try {
      std::size_t used = 0;
      ids.push_back(std::stoi(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw ExitError{kBadInput, "--corners: '" + item +
                                     "' is not a vertex id; give four ids, "
                                     "e.g. --corners 0,10,20,30"};
    }
  }
  if (ids.size() != 4)
    throw ExitError{kBadInput, "--corners needs four comma-separated boundary vertex ids, got " +
                                   std::to_string(ids.size())};
  return ids;
}

LinearParamOptions linear_options(const ParamArgs& a) {
  LinearParamOptions o;
  o.weights = weights_from_string(a.method == "mips" ? a.init : a.method);
  o.boundary = boundary_map_from_string(a.boundary);
  o.corner_rule = corner_rule_from_string(a.corner_rule);
  if (!a.corners.empty()) o.corners = parse_corners(a.corners);
  o.solver.kind = solver_kind_from_string(a.solver);
  o.solver.omega = a.omega;
  if (a.tolerance && a.method != "mips") o.solver.tolerance = *a.tolerance;
  o.solver.max_iterations = a.max_iterations;
  if (!a.convergence.empty()) {
    if (o.solver.kind == SolverKind::direct)
      throw ExitError{kBadInput,
                      "--convergence needs an iterative --solver (jacobi, gauss-seidel, "
                      "sor, cg, pcg, bicg, bicgstab, amg)"};
    o.solver.record_trace = true;
    o.trace_error = true;
  }
  return o;
}

void check_outputs(const ParamArgs& a) {
  check_output_extension(a.output, {".obj", ".ply", ".off"}, "output mesh");
  if (!a.layout.empty()) check_output_extension(a.layout, {".png", ".svg", ".pdf"}, "layout");
  if (!a.report.empty()) check_output_extension(a.report, {".json"}, "report");
  if (!a.convergence.empty()) check_output_extension(a.convergence, {".csv"}, "convergence");
  if (!a.energy_trace.empty()) {
    check_output_extension(a.energy_trace, {".csv"}, "energy trace");
    if (a.method != "mips") throw ExitError{kBadInput, "--energy-trace needs --method mips"};
  }
  if (!a.interior.empty() && a.interior != "harmonic")
    throw ExitError{kBadInput, "--interior: '" + a.interior +
                                   "' is unknown; the one choice is "
                                   "harmonic (thesis Fig. 1.32)"};
  if (a.finest_newton && (a.method != "mips" || a.optimizer != "hierarchical"))
    throw ExitError{kBadInput, "--finest-newton needs --method mips --optimizer hierarchical"};
  if (!a.interior.empty() && a.method != "mips")
    throw ExitError{kBadInput, "--interior needs --method mips"};
  if (a.anderson < 0)
    throw ExitError{kBadInput, "--anderson: " + std::to_string(a.anderson) +
                                   " is negative; give the number of sweeps to mix (0 turns the "
                                   "acceleration off)"};
}

MipsOptions mips_options(const ParamArgs& a) {
  MipsOptions o;
  o.optimizer = mips_optimizer_from_string(a.optimizer);
  if (a.tolerance) o.tolerance = *a.tolerance;
  o.max_sweeps = a.max_sweeps;
  o.seed = a.seed;
  o.finest_newton = a.finest_newton;
  o.anderson_depth = a.anderson;
  return o;
}

//! MIPS (thesis 1.3) from the linear map `initial`, with a progress bar and the report's
//! "mips" object; with --interior harmonic the interior is re-solved (Fig. 1.32).
std::vector<Vec2> run_mips(const ParamArgs& a, const SurfaceMesh& mesh,
                           const std::vector<Vec2>& initial, nlohmann::json& report) {
  MipsOptions options = mips_options(a);
  ProgressBar progress("mips");
  options.progress = [&progress](const MipsProgress& p) {
    const double level = (p.level + std::min(1.0, p.sweep / 50.0)) / std::max(1, p.levels);
    char detail[128];
    std::snprintf(detail, sizeof detail, "level %d/%d sweep %d E_M/face %.6g", p.level + 1,
                  p.levels, p.sweep, p.faces ? p.energy / double(p.faces) : 0.0);
    progress.update(level, detail);
  };
  MipsResult r = optimize_mips(mesh, initial, options);
  progress.finish();
  for (const std::string& w : r.warnings) warn(w);
  nlohmann::json levels = nlohmann::json::array();
  for (const MipsLevelStats& l : r.level_stats)
    levels.push_back({{"vertices", l.vertices},
                      {"faces", l.faces},
                      {"sweeps", l.sweeps},
                      {"initial_energy", l.initial_energy},
                      {"final_energy", l.final_energy},
                      {"seconds", l.seconds}});
  report["mips"] = {{"optimizer", a.optimizer},
                    {"init", a.init},
                    {"seed", a.seed},
                    {"finest_newton", a.finest_newton},
                    {"anderson", a.anderson},
                    {"accelerated_sweeps", r.accelerated_sweeps},
                    {"initial_energy", r.initial_energy},
                    {"final_energy", r.final_energy},
                    {"sweeps", r.sweeps},
                    {"levels", r.levels},
                    {"level_stats", levels},
                    {"converged", r.converged},
                    {"rejected_collapses", r.rejected_collapses},
                    {"fallback_insertions", r.fallback_insertions},
                    {"seconds_hierarchy", r.seconds_hierarchy},
                    {"seconds", r.seconds_total},
                    {"energy_trace", r.energy_trace}};
  if (!r.converged)
    warn("MIPS stopped at --max-sweeps " + std::to_string(a.max_sweeps) +
         " before the relative decrease fell below the tolerance");
  if (!a.energy_trace.empty()) write_energy_trace(a.energy_trace, r.energy_trace, a.optimizer);
  if (a.interior.empty()) return std::move(r.uv);
  std::vector<Vec2> uv = harmonic_interior(mesh, r.uv);
  report["mips"]["harmonic_interior_energy"] = mips_energy(mesh, uv);
  return uv;
}

int run_param(const ParamArgs& a) {
  check_outputs(a);
  LinearParamOptions options;
  try {
    options = linear_options(a);
  } catch (const InputError& e) {
    throw ExitError{kBadInput, e.what()};
  }
  const auto io_start = std::chrono::steady_clock::now();
  const ReadMeshResult read = load_mesh(a.mesh);
  const double seconds_read = seconds_since(io_start);

  ProgressBar progress("param");
  if (options.solver.kind != SolverKind::direct) {
    options.solver.progress = [&progress, tol = options.solver.tolerance](int it, double residual) {
      if (it % 16 == 0)
        progress.update(convergence_fraction(residual, tol), "it " + std::to_string(it));
    };
  }
  const auto start = std::chrono::steady_clock::now();
  Parameterization param;
  try {
    param = parameterize_linear(read.mesh, options);
  } catch (const TopologyError& e) {
    throw ExitError{kBadInput, a.mesh + ": " + e.what()};
  }
  progress.finish();
  for (const std::string& w : param.warnings) warn(w);
  nlohmann::json report;
  if (a.method == "mips") {
    try {
      param.uv = run_mips(a, read.mesh, param.uv, report);
    } catch (const InputError& e) {
      throw ExitError{kBadInput, e.what()};
    }
  }
  const double seconds_total = seconds_since(start);

  const DistortionMetrics metrics = measure_distortion(read.mesh, param.uv);
  // The harmonic interior (Fig. 1.32) can flip where cotangent weights are negative (Fig. 1.11).
  warn_if_not_bijective(metrics, a.interior.empty()
                                     ? kConvexCombinationFix
                                     : "drop --interior harmonic: its cotangent weights can be "
                                       "negative and flip triangles (thesis Fig. 1.11)");
  if (!param.stats.converged)
    warn(a.solver + " did not converge in " + std::to_string(param.stats.iterations) +
         " iterations (residual " + std::to_string(param.stats.residual) +
         "); raise --max-iterations or use --solver direct");

  const auto write_start = std::chrono::steady_clock::now();
  write_uv_mesh(a.output, read.mesh, param.uv, !a.no_texture);
  if (!a.layout.empty())
    write_layout(a.layout, read.mesh, param.uv, metrics,
                 a.method == "mips" ? "mips (" + a.optimizer + "), free boundary, from " + a.init +
                                          " / " + a.boundary
                                    : a.method + " / " + a.boundary);
  if (!a.convergence.empty()) write_convergence(a.convergence, param.stats, a.solver);

  report["input"] = input_json(read.mesh, summarize_topology(read.mesh));
  report["input"]["file"] = a.mesh;
  report["method"] = a.method;
  report["boundary"] = a.boundary;
  report["solver"] = a.solver;
  report["solver_stats"] = solver_stats_json(param.stats);
  report["metrics"] = metrics_json(metrics);
  report["warnings"] = param.warnings;
  report["output"] = a.output;
  report["seconds"] = {{"total", seconds_total},
                       {"setup", param.seconds_setup},
                       {"assembly", param.seconds_assembly},
                       {"solver", param.seconds_solver},
                       {"factorize", param.stats.seconds_factorize},
                       {"solve", param.stats.seconds_solve},
                       {"io", seconds_read + seconds_since(write_start)}};
  if (!a.report.empty()) write_json(a.report, report);
  if (a.json)
    std::cout << report.dump(2) << '\n';
  else
    print_summary(report);
  return kSuccess;
}

}  // namespace

Command add_param_command(CLI::App& parent) {
  auto a = std::make_shared<ParamArgs>();
  CLI::App* app = parent.add_subcommand(
      "param", "Map a disc-like mesh into the plane with a linear method (thesis 1.2)");
  app->add_option("MESH", a->mesh, "disc-like triangle mesh")->required();
  app->add_option("-o,--output", a->output, "mesh with UVs: .obj (with .mtl + texture), .ply, .off")
      ->required();
  app->add_option("--method", a->method,
                  "uniform | centripetal | chord | harmonic | shape-preserving | mean-value | mips")
      ->capture_default_str();
  app->add_option("--boundary", a->boundary,
                  "circle | circle-uniform | square | rectangle | project")
      ->capture_default_str();
  app->add_option("--corners", a->corners, "square/rectangle: four boundary vertex ids a,b,c,d");
  app->add_option("--corner-rule", a->corner_rule, "angle | distance (corner choice)")
      ->capture_default_str();
  app->add_option("--solver", a->solver,
                  "direct | jacobi | gauss-seidel | sor | cg | pcg | bicg | bicgstab | amg")
      ->capture_default_str();
  app->add_option("--omega", a->omega, "SOR relaxation parameter in (0, 2)")->capture_default_str();
  app->add_option("--tolerance", a->tolerance,
                  "iterative solvers: relative residual to reach (default 1e-10); mips: relative "
                  "decrease of E_M per sweep to stop at (default 1e-6)");
  app->add_option("--max-iterations", a->max_iterations, "iterative solvers: iteration limit")
      ->capture_default_str();
  app->add_option("--optimizer", a->optimizer, "mips: local | hierarchical | global")
      ->capture_default_str();
  app->add_option("--init", a->init,
                  "mips: the linear method of the starting map (with --boundary)")
      ->capture_default_str();
  app->add_option(
      "--interior", a->interior,
      "mips: 'harmonic' keeps the MIPS boundary and re-solves the interior (Fig. 1.32)");
  app->add_option("--max-sweeps", a->max_sweeps, "mips: at most this many sweeps / iterations")
      ->capture_default_str();
  app->add_flag("--finest-newton", a->finest_newton,
                "mips hierarchical: Newton iterations (as --optimizer global) instead of local "
                "sweeps on the input mesh; much faster on large meshes");
  app->add_option("--anderson", a->anderson,
                  "mips local / hierarchical: Anderson acceleration over this many sweeps; 0 "
                  "gives the thesis's plain sweeps")
      ->capture_default_str();
  app->add_option("--seed", a->seed, "mips: seed of the vertex order and collapses")
      ->capture_default_str();
  app->add_option("--energy-trace", a->energy_trace, "mips: E_M per sweep (CSV + PNG plot)");
  app->add_option("--convergence", a->convergence,
                  "iterative solvers: residual and error e(k)/e(0) per iteration (CSV + PNG plot)");
  app->add_option("--layout", a->layout, "picture of the UV layout: .png | .svg | .pdf");
  app->add_option("--report", a->report, "JSON report file");
  app->add_flag("--json", a->json, "print the JSON report on stdout");
  app->add_flag("--no-texture", a->no_texture, "OBJ: do not write the .mtl and checkerboard PNG");
  return {app, [a] { return run_param(*a); }};
}

}  // namespace mercator::cli
