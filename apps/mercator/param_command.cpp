// mercator param MESH -o OUT.obj: linear parameterizations of disc meshes (thesis 1.2).
#include "cli_common.hpp"
#include "commands.hpp"
#include "outputs.hpp"

#include <mercator/error.hpp>
#include <mercator/metrics/distortion.hpp>
#include <mercator/param/linear.hpp>
#include <mercator/param/mips.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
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
  double omega = SolverOptions{}.omega;
  std::optional<double> tolerance;  // linear solvers: 1e-10; MIPS: 1e-6
  int max_iterations = SolverOptions{}.max_iterations;
  bool keep_unconverged = false;
  // --method mips (thesis 1.3)
  std::string optimizer = "hierarchical";
  std::string init = "shape-preserving";
  std::string interior;
  int max_sweeps = 1000;
  bool finest_newton = false;  // --finest-newton given (Newton is the default anyway)
  bool finest_sweeps = false;  // --finest-sweeps: the thesis's local sweeps on the input mesh
  int anderson = MipsOptions{}.anderson_depth;
  long long seed = 1;  // signed, so that "-1" is refused instead of wrapping to 2^64 - 1
  std::string energy_trace;
  std::string convergence;
  std::string layout;
  std::string report;
  bool json = false;
  bool no_texture = false;
  bool uv_raw = false;                     // --uv-raw: vt as computed, not fitted into [0,1]^2
  std::function<bool(const char*)> given;  // whether the user gave an option
};

//! Prints a warning and keeps it for the report's "warnings".
struct Warnings {
  std::vector<std::string> list;
  void operator()(const std::string& message) {
    warn(message);
    list.push_back(message);
  }
};

bool is_convex_combination(const std::string& method) {
  return method != "harmonic" && method != "mips";
}

bool is_polygon(const std::string& boundary) {
  return boundary == "square" || boundary == "rectangle";
}

LinearParamOptions linear_options(const ParamArgs& a) {
  LinearParamOptions o;
  o.weights = weights_from_string(a.method == "mips" ? a.init : a.method);
  o.boundary = boundary_map_from_string(a.boundary);
  o.corner_rule = corner_rule_from_string(a.corner_rule);
  if (!a.corners.empty()) o.corners = parse_vertex_ids(a.corners, "--corners", 4);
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

//! Output names (by extension), their companions, and every file's folder: before any work.
void register_outputs(const ParamArgs& a, OutputSet& files) {
  files.add_input(a.mesh, "MESH");
  files.add(a.output, "-o", {".obj", ".ply", ".off"}, "output mesh");
  if (!a.no_texture && lower_extension(a.output) == ".obj") add_texture_companions(files, a.output);
  files.add(a.layout, "--layout", {".png", ".svg", ".pdf"}, "layout");
  files.add(a.report, "--report", {".json"}, "report");
  for (const auto& [csv, option] :
       {std::pair{a.convergence, "--convergence"}, std::pair{a.energy_trace, "--energy-trace"}}) {
    files.add(csv, option, {".csv"}, option + 2);
    if (!csv.empty())
      files.add_companion(std::filesystem::path(csv).replace_extension(".png"),
                          std::string(option) + " (its plot)");
  }
}

[[noreturn]] void bad_option(const std::string& message) {
  throw ExitError{kBadInput, message};
}

//! Out-of-range values are refused (exit 2); options the chosen method ignores are warned about.
void check_options(const ParamArgs& a, Warnings& warnings) {
  const bool mips = a.method == "mips";
  const bool iterative = a.solver != "direct";
  if (!a.energy_trace.empty() && !mips) bad_option("--energy-trace needs --method mips");
  if (!a.interior.empty() && a.interior != "harmonic")
    bad_option("--interior: '" + a.interior +
               "' is unknown; the one choice is harmonic (thesis Fig. 1.32)");
  if ((a.finest_newton || a.finest_sweeps) && (!mips || a.optimizer != "hierarchical"))
    bad_option(std::string(a.finest_newton ? "--finest-newton" : "--finest-sweeps") +
               " needs --method mips --optimizer hierarchical");
  if (a.finest_newton && a.finest_sweeps)
    bad_option("--finest-newton and --finest-sweeps exclude each other; give one");
  if (!a.interior.empty() && !mips) bad_option("--interior needs --method mips");
  if (a.anderson < 0)
    bad_option("--anderson: " + std::to_string(a.anderson) +
               " is negative; give the number of sweeps to mix (0 turns the acceleration off)");
  if (a.max_iterations < 1)
    bad_option("--max-iterations " + std::to_string(a.max_iterations) +
               ": give at least 1 (default " + std::to_string(SolverOptions{}.max_iterations) +
               ")");
  if (a.max_sweeps < 1)
    bad_option("--max-sweeps " + std::to_string(a.max_sweeps) + ": give at least 1 (default " +
               std::to_string(MipsOptions{}.max_sweeps) + ")");
  if (a.seed < 0)
    bad_option("--seed " + std::to_string(a.seed) + ": give a non-negative integer (default 1)");
  if (a.tolerance && !(*a.tolerance > 0.0 && *a.tolerance < 1.0)) {
    char value[64];
    std::snprintf(value, sizeof value, "%g", *a.tolerance);
    bad_option(std::string("--tolerance ") + value + ": give a relative " +
               (mips ? "decrease" : "residual") + " in (0, 1), e.g. " + (mips ? "1e-6" : "1e-10"));
  }
  if (a.solver == "sor" && !(a.omega > 0.0 && a.omega < 2.0)) {
    char value[64];
    std::snprintf(value, sizeof value, "%g", a.omega);
    bad_option(std::string("--omega ") + value +
               ": SOR converges only for 0 < omega < 2 (Thm. 1.10); try 1.5");
  }
  // Options that the chosen method ignores.
  auto ignored = [&](const char* option, const std::string& why) {
    if (a.given(option)) warnings(std::string(option) + " is ignored: " + why);
  };
  if (a.solver != "sor") ignored("--omega", "it is the relaxation of --solver sor");
  if (!iterative && !mips)
    ignored("--max-iterations", "the direct solver does not iterate (use --solver sor, pcg, ...)");
  if (!is_polygon(a.boundary)) {
    ignored("--corner-rule", "only the square and rectangle boundaries have corners");
  }
  if (!mips)
    for (const char* option : {"--optimizer", "--init", "--anderson", "--max-sweeps", "--seed"})
      ignored(option, "it is an option of --method mips");
}

MipsOptions mips_options(const ParamArgs& a) {
  MipsOptions o;
  o.optimizer = mips_optimizer_from_string(a.optimizer);
  if (a.tolerance) o.tolerance = *a.tolerance;
  o.max_sweeps = a.max_sweeps;
  o.seed = static_cast<std::uint64_t>(a.seed);
  o.finest_newton = !a.finest_sweeps;
  o.anderson_depth = a.anderson;
  return o;
}

//! What a run writes, computed before anything is written.
struct ParamOutputs {
  std::vector<double> energy_trace;
};

//! MIPS (thesis 1.3) from the linear map `initial`, with a progress bar and the report's
//! "mips" object; with --interior harmonic the interior is re-solved (Fig. 1.32).
std::vector<Vec2> run_mips(const ParamArgs& a, const SurfaceMesh& mesh,
                           const std::vector<Vec2>& initial, nlohmann::json& report,
                           Warnings& warnings, ParamOutputs& outputs) {
  MipsOptions options = mips_options(a);
  ProgressBar progress("mips");
  options.progress = [&progress](const MipsProgress& p) {
    const double level = (p.level + std::min(1.0, p.sweep / 50.0)) / std::max(1, p.levels);
    char detail[128];
    std::snprintf(detail, sizeof detail, "level %d/%d sweep %d E_M/face %.6g", p.level + 1,
                  p.levels, p.sweep, p.faces ? p.energy / double(p.faces) : 0.0);
    progress.update(level, detail);
  };
  MipsResult r;
  try {
    r = optimize_mips(mesh, initial, options);
  } catch (const InputError& e) {
    // The options were checked above; what is left is the start map (internal names stay out).
    throw ExitError{kAlgorithmFailed, "MIPS cannot start from the --init " + a.init + " / " +
                                          a.boundary + " map (" + e.what() +
                                          "); use --boundary circle, which gives a bijective "
                                          "start for every --init but harmonic"};
  }
  progress.finish();
  for (const std::string& w : r.warnings) warnings(w);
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
                    {"finest_newton", a.optimizer == "hierarchical" && !a.finest_sweeps},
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
    warnings("MIPS stopped at --max-sweeps " + std::to_string(a.max_sweeps) +
             " before the relative decrease fell below the tolerance; raise --max-sweeps or "
             "--tolerance");
  outputs.energy_trace = r.energy_trace;
  if (a.interior.empty()) return std::move(r.uv);
  std::vector<Vec2> uv = harmonic_interior(mesh, r.uv);
  report["mips"]["harmonic_interior_energy"] = mips_energy(mesh, uv);
  return uv;
}

std::string format_g(double x) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.3g", x);
  return buffer;
}

//! The knob that helps this solver when it diverged or stopped early.
std::string solver_fix(const ParamArgs& a, bool diverged) {
  if (a.solver == "sor")
    return diverged ? "lower --omega (e.g. 1.5) or use --solver bicgstab or direct"
                    : "raise --max-iterations, lower --omega, or use --solver bicgstab or direct";
  if (a.solver == "direct") return "use another --method (e.g. shape-preserving)";
  if (a.solver == "jacobi" || a.solver == "gauss-seidel")
    return "raise --max-iterations or use --solver bicgstab or direct";
  return "raise --max-iterations or use --solver direct";
}

//! An iterative solve that did not converge (or gave no finite map) is a failed run (exit 1),
//! unless --keep-unconverged.
void check_convergence(const ParamArgs& a, const Parameterization& param, Warnings& warnings) {
  if (param.stats.converged) return;
  const bool diverged = !std::isfinite(param.stats.residual) || param.stats.residual >= 1.0;
  const std::string what = a.solver + (diverged ? " diverged" : " did not converge") + " in " +
                           std::to_string(param.stats.iterations) + " iterations (residual " +
                           format_g(param.stats.residual) + ", --tolerance " +
                           format_g(a.tolerance.value_or(SolverOptions{}.tolerance)) + ")";
  if (!a.keep_unconverged || !std::isfinite(param.stats.residual))
    throw ExitError{kAlgorithmFailed, what + "; " + solver_fix(a, diverged)};
  warnings(what + "; kept by --keep-unconverged; " + solver_fix(a, false));
}

//! The advice when the map is not bijective; never the method the user just ran.
std::string bijectivity_fix(const ParamArgs& a) {
  if (!a.interior.empty())
    return "drop --interior harmonic: its cotangent weights can be negative and flip triangles "
           "(thesis Fig. 1.11)";
  const bool convex_weights = is_convex_combination(a.method == "mips" ? a.init : a.method);
  const bool convex_boundary = a.boundary != "project";
  if (convex_weights && convex_boundary)
    return "Thm. 1.6 promises a bijection here: the mesh has degenerate or nearly degenerate "
           "triangles (see `mercator info`); try --boundary circle";
  if (!convex_weights)
    return std::string("use convex weights (--") + (a.method == "mips" ? "init" : "method") +
           " shape-preserving, mean-value or chord)" +
           (convex_boundary ? "" : " with a convex --boundary (circle, square)");
  return "use a convex --boundary (circle, square): the projected boundary is not convex";
}

int run_param(const ParamArgs& a) {
  Warnings warnings;
  check_options(a, warnings);
  OutputSet files;
  register_outputs(a, files);
  LinearParamOptions options;
  try {
    options = linear_options(a);
  } catch (const InputError& e) {
    throw ExitError{kBadInput, e.what()};
  }
  const auto io_start = std::chrono::steady_clock::now();
  ReadMeshResult read = load_mesh(a.mesh);
  const double seconds_read = seconds_since(io_start);
  warnings.list.insert(warnings.list.end(), read.warnings.begin(), read.warnings.end());
  nlohmann::json report;
  report["input"] = input_json(read.mesh, summarize_topology(read.mesh));  // before any split
  report["input"]["file"] = a.mesh;

  ProgressBar progress("param");
  if (options.solver.kind != SolverKind::direct) {
    options.solver.progress = [&progress, tol = options.solver.tolerance](int it, double residual) {
      if (it % 16 == 0)
        progress.update(convergence_fraction(residual, tol), "it " + std::to_string(it));
    };
  }
  const auto start = std::chrono::steady_clock::now();
  Parameterization param;
  ChordSplit split;
  try {
    // Square / rectangle: no chord on a straight side (Cor. 1.3), so Thm. 1.6 holds.
    split = split_straight_side_chords(read.mesh, options);
    if (!split.corners.empty()) options.corners = split.corners;
    param = parameterize_linear(read.mesh, options);
  } catch (const TopologyError& e) {
    throw ExitError{kBadInput, a.mesh + ": " + e.what()};
  } catch (const SolverError& e) {
    throw ExitError{kAlgorithmFailed, a.solver + " solver failed (" + std::string(e.what()) +
                                          "); " + solver_fix(a, true)};
  }
  progress.finish();
  if (split.split_edges > 0)
    warnings("split " + std::to_string(split.split_edges) +
             " edge(s) joining two boundary vertices on one side of the " + a.boundary +
             " (their triangles would have zero area, thesis Cor. 1.3): the output has " +
             std::to_string(split.split_edges) + " more vertices than the input");
  for (const std::string& w : param.warnings) warnings(w);
  check_convergence(a, param, warnings);
  ParamOutputs outputs;
  if (a.method == "mips") {
    const DistortionMetrics start_map = measure_distortion(read.mesh, param.uv);
    if (!start_map.bijective)
      throw ExitError{
          kAlgorithmFailed,
          "MIPS needs a bijective start, but the --init " + a.init + " / --boundary " + a.boundary +
              " map flips " + std::to_string(start_map.flipped_triangles) + " triangle(s); " +
              (is_convex_combination(a.init) ? std::string("use --boundary circle")
                                             : std::string("use --init shape-preserving"))};
    param.uv = run_mips(a, read.mesh, param.uv, report, warnings, outputs);
  }
  const double seconds_total = seconds_since(start);

  const DistortionMetrics metrics = measure_distortion(read.mesh, param.uv);
  if (const std::string w = bijectivity_warning(metrics, bijectivity_fix(a)); !w.empty())
    warnings(w);

  report["method"] = a.method;
  report["boundary"] = a.boundary;
  report["solver"] = a.solver;
  report["corners"] = param.corners;  // chosen by --corner-rule unless --corners gave them
  report["corner_rule"] = is_polygon(a.boundary)
                              ? nlohmann::json(a.corners.empty() ? a.corner_rule : "given")
                              : nlohmann::json(nullptr);
  report["split_edges"] = split.split_edges;
  report["solver_stats"] = solver_stats_json(param.stats);
  report["metrics"] = metrics_json(metrics);
  report["warnings"] = warnings.list;
  report["output"] = a.output;
  const UnitSquareFit fit = a.uv_raw ? UnitSquareFit{} : fit_unit_square(param.uv);
  report["uv_transform"] = {{"raw", a.uv_raw},
                            {"offset", {fit.offset.x(), fit.offset.y()}},
                            {"scale", fit.scale}};  // written vt = (uv - offset) * scale

  const auto write_start = std::chrono::steady_clock::now();
  files.commit([&] {
    write_uv_mesh(a.output, read.mesh, a.uv_raw ? param.uv : fit.apply(param.uv), !a.no_texture);
    if (!a.layout.empty())
      write_layout(a.layout, read.mesh, param.uv, metrics,
                   a.method == "mips" ? "mips (" + a.optimizer + "), free boundary, from " +
                                            a.init + " / " + a.boundary
                                      : a.method + " / " + a.boundary);
    if (!a.convergence.empty()) write_convergence(a.convergence, param.stats, a.solver);
    if (!a.energy_trace.empty())
      write_energy_trace(a.energy_trace, outputs.energy_trace, a.optimizer);
    report["seconds"] = {{"total", seconds_total},
                         {"setup", param.seconds_setup},
                         {"assembly", param.seconds_assembly},
                         {"solver", param.seconds_solver},
                         {"factorize", param.stats.seconds_factorize},
                         {"solve", param.stats.seconds_solve},
                         {"io", seconds_read + seconds_since(write_start)}};
    if (!a.report.empty()) write_json(a.report, report);
  });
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
  app->add_option("--omega", a->omega, "--solver sor: relaxation parameter in (0, 2)")
      ->capture_default_str();
  app->add_option("--tolerance", a->tolerance,
                  "iterative solvers: relative residual to reach (default 1e-10); mips: relative "
                  "decrease of E_M per sweep to stop at (default 1e-6)");
  app->add_option("--max-iterations", a->max_iterations,
                  "iterative solvers: iteration limit (>= 1)")
      ->capture_default_str();
  app->add_flag("--keep-unconverged", a->keep_unconverged,
                "iterative solvers: write the last iterate when the solve did not converge "
                "(exit 0 with a warning) instead of failing with exit 1");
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
                "mips hierarchical (the default): Newton iterations (as --optimizer global) on "
                "the input mesh; 3x faster than local sweeps at 267k faces, and lower");
  app->add_flag("--finest-sweeps", a->finest_sweeps,
                "mips hierarchical: the thesis's local sweeps on the input mesh instead of Newton");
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
  app->add_flag("--uv-raw", a->uv_raw,
                "write the UVs as computed instead of fitted into [0,1]^2 (one uniform scale, "
                "aspect kept)");
  a->given = [app](const char* option) { return app->count(option) > 0; };
  return {app, [a] { return run_param(*a); }};
}

}  // namespace mercator::cli
