// mercator fit INPUT -o OUT.(step|igs|obj|json): a smooth bicubic B-spline surface fitted to a
// disc-like mesh or to x y z [u v] points (thesis ch. 4).
#include "cad_module.hpp"
#include "cli_common.hpp"
#include "commands.hpp"
#include "outputs.hpp"

#include <mercator/error.hpp>
#include <mercator/param/linear.hpp>
#include <mercator/param/mips.hpp>
#include <mercator/points/triangulate.hpp>
#include <mercator/remesh/quad.hpp>
#include <mercator/render/plot.hpp>
#include <mercator/spline/cad_export.hpp>
#include <mercator/spline/fit.hpp>
#include <mercator/spline/hierarchical.hpp>
#include <mercator/spline/indirect.hpp>
#include <mercator/spline/surface_output.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <tuple>

namespace mercator::cli {
namespace {

struct FitArgs {
  std::string input;
  std::string output;
  std::string grid;
  std::string param = "shape-preserving";
  std::string equalize = "on";
  std::string smoothing = "auto";
  std::string functional = "thin-plate";
  std::optional<double> tolerance;
  std::string norm = "auto";
  int correction = 0;
  int hierarchical = 0;
  std::string indirect;
  bool trim = false;
  std::string report;
  std::string plots;
  int tessellate = 200;
  std::string colour = "gaussian";
  bool json = false;
  std::function<bool(const char*)> given;
};

[[noreturn]] void bad(const std::string& message) {
  throw ExitError{kBadInput, message};
}

//! "MxN" with integers M, N.
std::pair<int, int> parse_pair(const std::string& text, const std::string& option, int least) {
  const auto x = text.find_first_of("xX");
  int m = 0, n = 0;
  try {
    std::size_t used_m = 0, used_n = 0;
    if (x == std::string::npos) throw std::invalid_argument(text);
    m = std::stoi(text.substr(0, x), &used_m);
    n = std::stoi(text.substr(x + 1), &used_n);
    if (used_m != x || used_n != text.size() - x - 1) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    bad(option + " '" + text + "': give MxN, e.g. " + option + " 10x10");
  }
  if (m < least || n < least)
    bad(option + " " + text + ": both sizes must be at least " + std::to_string(least));
  return {m, n};
}

double parse_number(const std::string& text, const std::string& option) {
  try {
    std::size_t used = 0;
    const double x = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(x)) throw std::invalid_argument(text);
    return x;
  } catch (const std::exception&) {
    bad(option + ": '" + text + "' is not a finite number");
  }
}

std::vector<double> parse_list(const std::string& text, const std::string& option) {
  std::vector<double> values;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) values.push_back(parse_number(item, option));
  return values;
}

SmoothingFunctional parse_functional(const std::string& text) {
  if (text == "thin-plate") return SmoothingFunctional::thin_plate();
  const auto colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  const std::vector<double> c = colon == std::string::npos
                                    ? std::vector<double>{}
                                    : parse_list(text.substr(colon + 1), "--functional");
  if (kind == "order2" && c.size() == 6)
    return SmoothingFunctional::order2(c[0], c[1], c[2], c[3], c[4], c[5]);
  if (kind == "order3" && c.size() == 4) return SmoothingFunctional::order3(c[0], c[1], c[2], c[3]);
  bad("--functional '" + text +
      "': give thin-plate, order2:a11,a12,a22,b11,b12,b22 or order3:alpha,beta,gamma,delta "
      "(e.g. order3:20,5,5,500)");
}

FitOptions fit_options(const FitArgs& a) {
  FitOptions o;
  if (a.indirect.empty()) std::tie(o.size_u, o.size_v) = parse_pair(a.grid, "--grid", 4);
  if (a.smoothing != "auto") {
    o.smoothing = parse_number(a.smoothing, "--smoothing");
    if (*o.smoothing < 0) bad("--smoothing " + a.smoothing + ": give auto or a weight >= 0");
  }
  o.functional = parse_functional(a.functional);
  if (a.tolerance && !(*a.tolerance >= 0))
    bad("--tolerance: give a maximum error >= 0 in data units (0: interpolation)");
  o.tolerance = a.tolerance;
  if (a.norm == "auto") {
    o.norm = FitNorm::automatic;
  } else if (a.norm == "l2") {
    o.norm = FitNorm::l2;
  } else if (a.norm == "linf") {
    o.norm = FitNorm::linf;
  } else if (a.norm.rfind("irls", 0) == 0) {
    o.norm = FitNorm::irls;
    if (a.norm.size() > 4) {
      const double k = a.norm[4] == ':' ? parse_number(a.norm.substr(5), "--norm irls:K") : -1;
      if (!(k >= 1 && k == std::floor(k) && k <= 100000))
        bad("--norm " + a.norm + ": give irls:K with K a whole number of iterations >= 1");
      o.irls_iterations = static_cast<int>(k);
    }
  } else {
    bad("--norm '" + a.norm + "': give auto, l2, linf or irls:K (e.g. irls:4)");
  }
  if (a.correction < 0) bad("--correction " + std::to_string(a.correction) + ": give N >= 0");
  o.corrections = a.correction;
  return o;
}

void check_options(const FitArgs& a) {
  if (a.grid.empty() && a.indirect.empty())
    bad("--grid MxN is required (the control points of the bicubic B-spline, e.g. --grid 10x10)");
  if (!a.grid.empty() && !a.indirect.empty())
    bad("--grid and --indirect exclude each other: --indirect's quad grid decides the control "
        "points");
  if (a.hierarchical < 0 || a.hierarchical > 8)
    bad("--hierarchical " + std::to_string(a.hierarchical) +
        ": give 1..8 refinement levels (0: a single lattice)");
  if (a.hierarchical > 0 && !a.indirect.empty())
    bad("--hierarchical and --indirect exclude each other; give --grid MxN for the base lattice");
  if (a.hierarchical > 0 && a.norm != "l2" && a.norm != "auto")
    bad("--hierarchical fits least squares overlays (thesis 4.3.4); drop --norm " + a.norm);
  if (a.hierarchical > 0 && a.tolerance && *a.tolerance == 0)
    bad("--hierarchical with --tolerance 0: give a tolerance > 0 (or none: half the max error "
        "per level)");
  if (a.tessellate < 2 || a.tessellate > 4000)
    bad("--tessellate " + std::to_string(a.tessellate) + ": give a resolution in 2..4000");
  if (a.equalize != "on" && a.equalize != "off")
    bad("--equalize '" + a.equalize + "': give on or off");
  if (a.colour != "gaussian" && a.colour != "mean")
    bad("--colour '" + a.colour + "': give gaussian or mean");
  static const std::vector<std::string> params = {"uniform",          "centripetal", "chord",
                                                  "harmonic",         "mean-value",  "mips",
                                                  "shape-preserving", "xy"};
  if (std::find(params.begin(), params.end(), a.param) == params.end())
    bad("--param '" + a.param +
        "': give shape-preserving, mean-value, harmonic, chord, centripetal, uniform, mips or xy");
}

//! The data: points, their parameters, and the mesh when the input was one.
struct FitInput {
  std::vector<Vec3> points;
  std::vector<Vec2> params;
  std::optional<SurfaceMesh> mesh;
  nlohmann::json json;
  std::vector<std::string> warnings;
};

bool is_text_points(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".xyz" || ext == ".txt";
}

//! x y z or x y z u v per line ('#' comments, blank lines skipped).
FitInput read_text_points(const FitArgs& a) {
  std::ifstream in(a.input);
  if (!in) bad(a.input + ": cannot be opened; check the path");
  FitInput data;
  std::size_t columns = 0;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::stringstream fields(line);
    std::vector<double> v;
    for (std::string f; fields >> f;) {
      try {
        std::size_t used = 0;
        v.push_back(std::stod(f, &used));
        if (used != f.size()) throw std::invalid_argument(f);
      } catch (const std::exception&) {
        bad(a.input + ":" + std::to_string(number) + ": '" + f + "' is not a number");
      }
    }
    if (v.empty()) continue;
    if (columns == 0) columns = v.size();
    if ((v.size() != 3 && v.size() != 5) || v.size() != columns)
      bad(a.input + ":" + std::to_string(number) + ": " + std::to_string(v.size()) +
          " columns; every line needs x y z or every line x y z u v");
    for (double x : v)
      if (!std::isfinite(x))
        bad(a.input + ":" + std::to_string(number) + ": NaN or infinite value; remove the line");
    data.points.emplace_back(v[0], v[1], v[2]);
    if (columns == 5 && a.param != "xy") data.params.emplace_back(v[3], v[4]);
    if (a.param == "xy") data.params.emplace_back(v[0], v[1]);
  }
  if (data.points.empty()) bad(a.input + ": no points; give lines of x y z or x y z u v");
  data.json = {{"file", a.input}, {"points", data.points.size()}, {"columns", columns}};
  return data;
}

//! The points and parameters of a disc mesh (its vertices; --param over the mesh, thesis 1.2).
void parameterize_mesh(const FitArgs& a, SurfaceMesh mesh, FitInput& data) {
  for (Vertex v : mesh.vertices()) {
    const Point3& p = mesh.point(v);
    data.points.emplace_back(p.x(), p.y(), p.z());
  }
  if (a.param == "xy") {
    for (const Vec3& p : data.points) data.params.emplace_back(p.x(), p.y());
  } else {
    LinearParamOptions lo;
    lo.weights = weights_from_string(a.param == "mips" ? "shape-preserving" : a.param);
    Parameterization param;
    try {
      param = parameterize_linear(mesh, lo);
    } catch (const TopologyError& e) {
      bad(a.input + ": " + e.what() + "; or give --param xy for a height field");
    }
    data.params = std::move(param.uv);
    if (a.param == "mips") data.params = optimize_mips(mesh, data.params, {}).uv;
    if (a.equalize == "on") data.params = equalize_parameters(data.params);
  }
  data.mesh = std::move(mesh);
}

FitInput read_mesh_input(const FitArgs& a) {
  ReadMeshResult read = load_mesh(a.input);
  FitInput data;
  data.warnings = read.warnings;
  const TopologySummary topology = summarize_topology(read.mesh);
  data.json = input_json(read.mesh, topology);
  data.json["file"] = a.input;
  parameterize_mesh(a, std::move(read.mesh), data);
  return data;
}

//! x y z points without parameters: triangulated as `mercator triangulate` does (a disc, thesis
//! 2.2.2; a closed cloud is refused), then parameterized like a mesh INPUT, so that --param and
//! the equalization apply to clouds too.
FitInput triangulate_cloud(const FitArgs& a, const FitInput& cloud) {
  TriangulateOptions o;
  o.refuse_closed = true;
  PointTriangulation t;
  try {
    t = triangulate_points(cloud.points, o);
  } catch (const TopologyError& e) {
    bad(a.input + ": " + e.what() + ", and a B-spline patch needs a disc; give the points of " +
        "a disc-like part, x y z u v columns or --param xy");
  }
  FitInput data;
  data.warnings = std::move(t.warnings);
  data.json = cloud.json;
  data.json["triangulated"] = {{"faces", t.mesh.number_of_faces()},
                               {"points_merged", t.merged_points},
                               {"boundary_points", t.boundary_points},
                               {"height_field", t.height_field}};
  parameterize_mesh(a, std::move(t.mesh), data);
  return data;
}

//! The boundary loop's parameters: the trimming curve of --trim.
std::vector<Vec2> trim_loop(const FitInput& data, const std::vector<Vec2>& params) {
  const std::vector<BoundaryLoop> loops = boundary_loops(*data.mesh);
  std::vector<Vec2> loop;
  for (Vertex v : loops.at(0).vertices) loop.push_back(params[v.idx()]);
  return loop;
}

const char* norm_name(FitNorm n) {
  switch (n) {
    case FitNorm::automatic:
      return "auto";
    case FitNorm::l2:
      return "l2";
    case FitNorm::linf:
      return "linf";
    default:
      return "irls";
  }
}

nlohmann::json errors_json(const FitErrors& e) {
  return {{"max", e.max},
          {"rms", e.rms},
          {"max_relative", e.max_relative},
          {"rms_relative", e.rms_relative}};
}

void register_outputs(const FitArgs& a, OutputSet& files) {
  files.add_input(a.input, "INPUT");
  files.add(a.output, "-o", {".step", ".stp", ".igs", ".iges", ".obj", ".json"}, "surface");
  files.add(a.report, "--report", {".json"}, "report");
  if (!a.plots.empty()) {
    files.add_folder(a.plots, "--plots");
    if (a.norm.rfind("irls", 0) == 0 || a.norm == "auto") {
      files.add_companion(std::filesystem::path(a.plots) / "irls.csv", "--plots");
      files.add_companion(std::filesystem::path(a.plots) / "irls.png", "--plots");
    }
    if (a.smoothing == "auto" && a.tolerance)
      files.add_companion(std::filesystem::path(a.plots) / "smoothing.csv", "--plots");
  }
}

bool is_step(const FitArgs& a) {
  const std::string ext = lower_extension(a.output);
  return ext == ".step" || ext == ".stp";
}

bool is_iges(const FitArgs& a) {
  const std::string ext = lower_extension(a.output);
  return ext == ".igs" || ext == ".iges";
}

void write_surface(const FitArgs& a, const BSplineSurface& s, const CadExportOptions& cad) {
  const std::string ext = lower_extension(a.output);
  if (is_step(a) || is_iges(a)) write_cad_file(a.output, s, cad, is_step(a));
  if (ext == ".obj")
    write_tessellation_obj(a.output, s, a.tessellate,
                           a.colour == "mean" ? CurvatureColour::mean : CurvatureColour::gaussian);
  if (ext == ".json") write_surface_json(a.output, s);
}

//! Fig. 4.19: max error and zero weights per IRLS iteration, CSV + plot.
void write_irls_plots(const std::filesystem::path& dir, const FitResult& r) {
  std::ofstream csv(dir / "irls.csv");
  csv << "iteration,max_error,rms_error,zero_weights\n";
  PlotSeries max_error{"max error", {}, {}};
  for (std::size_t i = 0; i < r.irls.size(); ++i) {
    csv << i << ',' << r.irls[i].max_error << ',' << r.irls[i].rms_error << ','
        << r.irls[i].zero_weights << '\n';
    max_error.xs.push_back(static_cast<double>(i));
    max_error.ys.push_back(r.irls[i].max_error);
  }
  if (!csv) throw IOError((dir / "irls.csv").string() + ": cannot be written");
  PlotOptions plot;
  plot.path = dir / "irls.png";
  plot.title = "IRLS (thesis 4.3.6): max error per iteration";
  plot.x_label = "iteration";
  plot.y_label = "max error";
  plot.series = {max_error};
  (void)plot_lines(plot);
}

void write_smoothing_csv(const std::filesystem::path& dir, const FitResult& r) {
  std::ofstream csv(dir / "smoothing.csv");
  csv << "mu,max_error,rms_error\n";
  for (const SmoothingTrial& t : r.smoothing_tried)
    csv << t.mu << ',' << t.max_error << ',' << t.rms_error << '\n';
  if (!csv) throw IOError((dir / "smoothing.csv").string() + ": cannot be written");
}

//! --indirect BUxBV,LEVELS: quad remesh, then interpolation at the knots (thesis 4.4).
BSplineSurface run_indirect(const FitArgs& a, const FitInput& data, nlohmann::json& report) {
  if (!data.mesh)
    bad("--indirect needs a mesh or x y z points (it remeshes the surface with a regular quad "
        "grid); x y z u v / --param xy points have no surface");
  const auto comma = a.indirect.find(',');
  if (comma == std::string::npos)
    bad("--indirect '" + a.indirect + "': give BUxBV,LEVELS, e.g. 1x1,5");
  const auto [bu, bv] = parse_pair(a.indirect.substr(0, comma), "--indirect", 1);
  const double levels = parse_number(a.indirect.substr(comma + 1), "--indirect LEVELS");
  if (!(levels >= 0 && levels <= 12 && levels == std::floor(levels)))
    bad("--indirect LEVELS: give a whole number in 0..12");
  QuadRemeshOptions qo;
  qo.base_u = bu;
  qo.base_v = bv;
  qo.levels = static_cast<int>(levels);
  const QuadRemesh quad = remesh_quad(*data.mesh, qo);
  for (const std::string& w : quad.warnings) warn(w);
  report["indirect"] = {{"quad_grid", {quad.m, quad.n}}, {"base", {bu, bv}}, {"levels", qo.levels}};
  return interpolate_grid(quad.m, quad.n, quad.points);
}

//! --hierarchical LEVELS (thesis 4.3.4): the report lists every level and its patches and the
//! globally refined fit for comparison; the outputs get F_L as one B-spline on the finest knots.
FitResult run_hierarchical(const FitArgs& a, const FitInput& data, const FitOptions& options,
                           nlohmann::json& report, int& control_points) {
  HierarchicalFitOptions ho;
  ho.base = options;
  ho.levels = a.hierarchical;
  ho.compare_global = true;
  HierarchicalFit h = fit_hierarchical(data.points, data.params, ho);
  nlohmann::json levels = nlohmann::json::array();
  for (const HierarchyLevel& l : h.levels) {
    nlohmann::json patches = nlohmann::json::array();
    for (const OverlayPatch& p : l.patches)
      patches.push_back(
          {{"first", {p.first_u, p.first_v}},
           {"grid", {p.size_u, p.size_v}},
           {"domain",
            {p.surface.u_min(), p.surface.u_max(), p.surface.v_min(), p.surface.v_max()}}});
    levels.push_back({{"lattice", {l.grid_u, l.grid_v}},
                      {"mu", l.mu},
                      {"threshold", l.threshold},
                      {"flagged_points", l.flagged_points},
                      {"control_points", l.control_points},
                      {"patches", patches},
                      {"errors", errors_json(l.errors)},
                      {"seconds", l.seconds}});
  }
  report["hierarchy"] = {{"levels", levels},
                         {"control_points", h.control_points},
                         {"seconds", h.seconds},
                         {"export", "one B-spline on the finest knots (exact knot insertion)"}};
  if (h.global)
    report["hierarchy"]["global"] = {{"grid", {h.global->grid_u, h.global->grid_v}},
                                     {"control_points", h.global->grid_u * h.global->grid_v},
                                     {"errors", errors_json(h.global->errors)},
                                     {"seconds", h.global->seconds}};
  control_points = h.control_points;
  FitResult r = std::move(h.base);
  r.surface = std::move(h.surface);
  r.errors = h.errors;
  r.tolerance_met = h.tolerance_met;
  r.warnings = std::move(h.warnings);
  r.seconds = h.seconds;
  return r;
}

int run_fit(const FitArgs& a) {
  check_options(a);
  FitOptions options = fit_options(a);
  OutputSet files;
  register_outputs(a, files);
  if (is_step(a) || is_iges(a)) load_cad_module();  // before the work: a missing module exits 2
  const auto io_start = std::chrono::steady_clock::now();
  FitInput data = is_text_points(a.input) ? read_text_points(a) : read_mesh_input(a);
  if (!data.mesh && data.params.empty()) data = triangulate_cloud(a, data);
  if (a.trim && !data.mesh)
    bad("--trim needs a mesh or x y z points: the trimming curve is the boundary's parameter "
        "image, and x y z u v / --param xy points have no boundary");
  const double seconds_read = seconds_since(io_start);
  for (const std::string& w : data.warnings) warn(w);

  nlohmann::json report;
  report["input"] = data.json;
  report["param"] = a.param;
  report["equalized"] = data.mesh && a.param != "xy" && a.equalize == "on";
  ProgressBar progress("fit");
  options.progress = [&progress](const std::string& stage, double f) { progress.update(f, stage); };
  const auto start = std::chrono::steady_clock::now();
  FitResult r;
  int control_points = 0;
  if (!a.indirect.empty()) {
    r.surface = run_indirect(a, data, report);
  } else if (a.hierarchical > 0) {
    r = run_hierarchical(a, data, options, report, control_points);
  } else {
    r = fit_surface(data.points, data.params, options);
  }
  progress.finish();
  for (const std::string& w : r.warnings) warn(w);
  const BSplineSurface& s = r.surface;
  const CurvatureStats k = curvature_stats(s, 1000);
  const double seconds_total = seconds_since(start);

  report["grid"] = {s.size_u, s.size_v};
  report["control_points"] = control_points > 0 ? control_points : s.size_u * s.size_v;
  report["functional"] = a.functional;
  report["norm"] = a.norm;
  report["corrections"] = a.correction;
  if (a.indirect.empty()) {
    report["errors"] = errors_json(r.errors);
    nlohmann::json tried = nlohmann::json::array();
    for (const SmoothingTrial& t : r.smoothing_tried)
      tried.push_back({{"mu", t.mu}, {"max", t.max_error}, {"rms", t.rms_error}});
    report["smoothing"] = {{"mu_star", r.mu_star},
                           {"mu", r.mu},
                           {"automatic", !options.smoothing.has_value()},
                           {"tried", tried}};
    report["interpolated"] = r.interpolated;
    report["tolerance"] = a.tolerance ? nlohmann::json(*a.tolerance) : nlohmann::json(nullptr);
    report["tolerance_met"] = r.tolerance_met;
    nlohmann::json irls = nlohmann::json::array();
    for (const IrlsIteration& it : r.irls)
      irls.push_back(
          {{"max", it.max_error}, {"rms", it.rms_error}, {"zero_weights", it.zero_weights}});
    report["irls"] = irls;
    report["chosen"] = {{"norm", norm_name(r.norm_used)},
                        {"mu", r.mu},
                        {"irls_iteration", r.irls_kept},
                        {"irls_iterations", r.irls.empty() ? 0 : r.irls.size() - 1}};
    if (options.norm == FitNorm::linf)
      report["chebyshev"] = {
          {"rounds", r.chebyshev.rounds},
          {"points_used", r.chebyshev.points_used},
          {"problem", r.mu > 0 ? "QP (smooth)" : "LP"},
          {"solver", r.chebyshev.interior_point ? "interior point" : "simplex (active set)"}};
    nlohmann::json corrections = nlohmann::json::array();
    for (const FitErrors& e : r.corrections) corrections.push_back(errors_json(e));
    report["correction_errors"] = corrections;
  }
  report["curvature"] = {
      {"samples", {1000, 1000}},
      {"gaussian", {{"min", k.gaussian_min}, {"max", k.gaussian_max}, {"mean", k.gaussian_mean}}},
      {"mean", {{"min", k.mean_min}, {"max", k.mean_max}, {"mean", k.mean_mean}}}};
  report["warnings"] = r.warnings;
  report["output"] = a.output;

  CadExportOptions cad;
  if (a.trim) cad.trim_loop = trim_loop(data, r.parameters.empty() ? data.params : r.parameters);
  const auto write_start = std::chrono::steady_clock::now();
  files.commit([&] {
    write_surface(a, s, cad);
    if (!a.plots.empty() && !r.irls.empty()) write_irls_plots(a.plots, r);
    if (!a.plots.empty() && !r.smoothing_tried.empty()) write_smoothing_csv(a.plots, r);
    report["seconds"] = {{"total", seconds_total},
                         {"fit", r.seconds},
                         {"io", seconds_read + seconds_since(write_start)}};
    if (!a.report.empty()) write_json(a.report, report);
  });
  if (a.json) {
    std::cout << report.dump(2) << '\n';
  } else if (a.indirect.empty()) {
    std::cerr << "fit: " << s.size_u << "x" << s.size_v << " lattice, "
              << report["control_points"].get<int>() << " control points, max error "
              << r.errors.max << " (" << 100 * r.errors.max_relative << "% of the diagonal), rms "
              << r.errors.rms << ", " << norm_name(r.norm_used) << " at mu " << r.mu;
    if (r.norm_used == FitNorm::irls) std::cerr << " (IRLS iteration " << r.irls_kept << ")";
    std::cerr << ", " << seconds_total << " s\n";
  }
  return kSuccess;
}

}  // namespace

Command add_fit_command(CLI::App& parent) {
  auto a = std::make_shared<FitArgs>();
  CLI::App* app = parent.add_subcommand(
      "fit", "Fit a smooth bicubic B-spline surface to a disc-like mesh or points (thesis ch. 4)");
  app->add_option("INPUT", a->input,
                  "disc-like mesh (.obj .off .ply .stl) or points (.xyz .txt: x y z or x y z u v)")
      ->required();
  app->add_option("-o,--output", a->output,
                  "surface: .step/.stp (AP214), .igs/.iges (entity 128), .obj (tessellated, "
                  "coloured by curvature), .json (knots and control points)")
      ->required();
  app->add_option("--grid", a->grid, "MxN control points of the uniform bicubic B-spline");
  app->add_option("--param", a->param,
                  "mesh parameterization: shape-preserving | mean-value | harmonic | chord | "
                  "centripetal | uniform | mips, or xy (height field: u = x, v = y)")
      ->capture_default_str();
  app->add_option("--equalize", a->equalize,
                  "mesh input: on maps u and v each through its empirical distribution so the "
                  "points spread evenly over the knot spans; off keeps the parameterization")
      ->capture_default_str();
  app->add_option(
         "--smoothing", a->smoothing,
         "auto (mu* = ||B^T B||_F / ||A||_F, decreased until --tolerance holds) or MU >= 0")
      ->capture_default_str();
  app->add_option("--functional", a->functional,
                  "thin-plate | order2:a11,a12,a22,b11,b12,b22 | order3:alpha,beta,gamma,delta")
      ->capture_default_str();
  app->add_option("--tolerance", a->tolerance,
                  "maximum error wanted, in data units; 0: smooth interpolation");
  app->add_option("--norm", a->norm,
                  "auto (l2 at mu, then 16 Lawson steps: the iterate of least max error) | l2 | "
                  "linf (Chebyshev LP) | irls:K (Lawson, K iterations, default 16)")
      ->capture_default_str();
  app->add_option("--correction", a->correction, "parameter correction rounds (thesis 4.3.1)")
      ->capture_default_str();
  app->add_option("--hierarchical", a->hierarchical,
                  "LEVELS of overlay patches on halved knot spacings where the error exceeds "
                  "--tolerance (thesis 4.3.4); 0: one lattice")
      ->capture_default_str();
  app->add_option("--indirect", a->indirect,
                  "BUxBV,LEVELS: quad remesh (base grid, dyadic levels), then interpolation at the "
                  "knots (thesis 4.4) instead of --grid");
  app->add_flag("--trim", a->trim, "STEP/IGES: trim to the parameter image of the mesh boundary");
  app->add_option("--tessellate", a->tessellate, ".obj output: samples per direction")
      ->capture_default_str();
  app->add_option("--colour", a->colour, ".obj output: gaussian | mean curvature colours")
      ->capture_default_str();
  app->add_option("--plots", a->plots, "folder for irls.csv/.png and smoothing.csv");
  app->add_option("--report", a->report, "JSON report file");
  app->add_flag("--json", a->json, "print the JSON report on stdout");
  a->given = [app](const char* option) { return app->count(option) > 0; };
  return {app, [a] { return run_fit(*a); }};
}

}  // namespace mercator::cli
