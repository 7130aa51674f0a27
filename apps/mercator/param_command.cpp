// mercator param MESH -o OUT.obj: linear parameterizations of disc meshes (thesis 1.2).
#include "cli_common.hpp"
#include "commands.hpp"
#include "outputs.hpp"

#include <mercator/error.hpp>
#include <mercator/metrics/distortion.hpp>
#include <mercator/param/linear.hpp>

#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>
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
  double tolerance = 1e-10;
  int max_iterations = 100000;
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
      throw ExitError{kBadInput, "--corners: '" + item + "' is not a vertex id; give four ids, "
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
  o.weights = weights_from_string(a.method);
  o.boundary = boundary_map_from_string(a.boundary);
  o.corner_rule = corner_rule_from_string(a.corner_rule);
  if (!a.corners.empty()) o.corners = parse_corners(a.corners);
  o.solver.kind = solver_kind_from_string(a.solver);
  o.solver.omega = a.omega;
  o.solver.tolerance = a.tolerance;
  o.solver.max_iterations = a.max_iterations;
  if (!a.convergence.empty()) {
    if (o.solver.kind == SolverKind::direct)
      throw ExitError{kBadInput, "--convergence needs an iterative --solver (jacobi, gauss-seidel, "
                                 "sor, cg, pcg, bicg, bicgstab)"};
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
    options.solver.progress = [&progress, tol = a.tolerance](int it, double residual) {
      if (it % 16 == 0) progress.update(convergence_fraction(residual, tol), "it " + std::to_string(it));
    };
  }
  const auto start = std::chrono::steady_clock::now();
  Parameterization param;
  try {
    param = parameterize_linear(read.mesh, options);
  } catch (const TopologyError& e) {
    throw ExitError{kBadInput, a.mesh + ": " + e.what()};
  }
  const double seconds_total = seconds_since(start);
  progress.finish();
  for (const std::string& w : param.warnings) warn(w);

  const DistortionMetrics metrics = measure_distortion(read.mesh, param.uv);
  warn_if_not_bijective(metrics);
  if (!param.stats.converged)
    warn(a.solver + " did not converge in " + std::to_string(param.stats.iterations) +
         " iterations (residual " + std::to_string(param.stats.residual) +
         "); raise --max-iterations or use --solver direct");

  const auto write_start = std::chrono::steady_clock::now();
  write_uv_mesh(a.output, read.mesh, param.uv, !a.no_texture);
  if (!a.layout.empty())
    write_layout(a.layout, read.mesh, param.uv, metrics, a.method + " / " + a.boundary);
  if (!a.convergence.empty()) write_convergence(a.convergence, param.stats, a.solver);

  nlohmann::json report;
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
                       {"assembly", param.seconds_assembly},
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
                  "uniform | centripetal | chord | harmonic | shape-preserving | mean-value")
      ->capture_default_str();
  app->add_option("--boundary", a->boundary,
                  "circle | circle-uniform | square | rectangle | project")
      ->capture_default_str();
  app->add_option("--corners", a->corners, "square/rectangle: four boundary vertex ids a,b,c,d");
  app->add_option("--corner-rule", a->corner_rule, "angle | distance (corner choice)")
      ->capture_default_str();
  app->add_option("--solver", a->solver,
                  "direct | jacobi | gauss-seidel | sor | cg | pcg | bicg | bicgstab")
      ->capture_default_str();
  app->add_option("--omega", a->omega, "SOR relaxation parameter in (0, 2)")->capture_default_str();
  app->add_option("--tolerance", a->tolerance, "iterative solvers: relative residual to reach")
      ->capture_default_str();
  app->add_option("--max-iterations", a->max_iterations, "iterative solvers: iteration limit")
      ->capture_default_str();
  app->add_option("--convergence", a->convergence,
                  "iterative solvers: residual and error e(k)/e(0) per iteration (CSV + PNG plot)");
  app->add_option("--layout", a->layout, "picture of the UV layout: .png | .svg | .pdf");
  app->add_option("--report", a->report, "JSON report file");
  app->add_flag("--json", a->json, "print the JSON report on stdout");
  app->add_flag("--no-texture", a->no_texture, "OBJ: do not write the .mtl and checkerboard PNG");
  return {app, [a] { return run_param(*a); }};
}

}  // namespace mercator::cli
