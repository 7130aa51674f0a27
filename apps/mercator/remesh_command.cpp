// mercator remesh MESH -o OUT: remeshing with subdivision connectivity or a regular quad grid
// (thesis ch. 3).
#include "cli_common.hpp"
#include "commands.hpp"
#include "outputs.hpp"

#include <mercator/atlas/atlas.hpp>
#include <mercator/error.hpp>
#include <mercator/metrics/distortion.hpp>
#include <mercator/metrics/histogram.hpp>
#include <mercator/remesh/quad.hpp>
#include <mercator/remesh/quality.hpp>
#include <mercator/remesh/subdivision_remesh.hpp>
#include <mercator/render/plot.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

namespace mercator::cli {
namespace {

namespace fs = std::filesystem;

struct RemeshArgs {
  std::string mesh;
  std::string output;
  std::string type = "subdivision";
  std::optional<int> levels;  // default 4
  std::optional<long long> faces;
  std::string base = "auto";
  std::string base_grid = "1x1";
  std::string corners = "auto";
  std::optional<std::string> weights;  // default area
  std::string param = "shape-preserving";
  std::string boundary = "circle";
  std::string space = "spatial";
  std::optional<double> curvature;      // subdivision: curvature_adaptation (library default)
  std::optional<int> atlas_base_faces;  // auto: the library's choice
  std::uint64_t seed = 1;
  std::string hierarchy;
  std::string histograms;
  std::string layout;
  std::string report;
  bool json = false;
};

std::pair<int, int> parse_grid(const std::string& text) {
  int m = 0, n = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &m, &x, &n, &extra) != 3 || (x != 'x' && x != 'X') ||
      m < 1 || n < 1)
    throw ExitError{kBadInput, "--base-grid: '" + text + "' is not MxN with M, N >= 1, e.g. 5x3"};
  return {m, n};
}

// Area weights (3.2) even out the triangle and quad sizes (Hausdorff 6-7x smaller on lion-head).
std::string weights_name(const RemeshArgs& a) {
  return a.weights.value_or("area");
}

// The library's estimate refuses a remesh above this: its default (8 GB), or half of a smaller
// machine's memory.
double memory_budget(double library_default) {
  return std::min(library_default, 0.5 * physical_memory_bytes());
}

// --base FILE: a mesh file (by its extension) instead of a base name.
bool base_is_file(const RemeshArgs& a) {
  const std::string ext = lower_extension(a.base);
  return ext == ".off" || ext == ".obj" || ext == ".ply" || ext == ".stl";
}

RemeshParamOptions param_options(const RemeshArgs& a) {
  RemeshParamOptions p;
  p.mips = a.param == "mips";
  p.weights = weights_from_string(p.mips ? "shape-preserving" : a.param);
  return p;
}

void check_args(const RemeshArgs& a) {
  check_output_extension(a.output, {".obj", ".off", ".ply"}, "output mesh");
  if (!a.report.empty()) check_output_extension(a.report, {".json"}, "report");
  if (!a.layout.empty()) check_output_extension(a.layout, {".png", ".svg", ".pdf"}, "layout");
  if (a.type != "subdivision" && a.type != "quad")
    throw ExitError{kBadInput, "--type: '" + a.type + "' is unknown; use subdivision or quad"};
  if (a.levels && a.faces) throw ExitError{kBadInput, "give either --levels or --faces, not both"};
  if (a.faces && *a.faces < 1) throw ExitError{kBadInput, "--faces must be a positive face count"};
  if (a.levels && (*a.levels < 0 || *a.levels > 12))
    throw ExitError{kBadInput, "--levels must be in 0..12, got " + std::to_string(*a.levels)};
  if (base_is_file(a) && a.atlas_base_faces)
    throw ExitError{kBadInput, "--atlas-base-faces and a --base file exclude each other; give one"};
  if (a.type == "quad" && a.base != "auto")
    throw ExitError{kBadInput, "--base is for --type subdivision; quads take --base-grid MxN"};
  if (a.type == "subdivision" && a.base_grid != "1x1")
    throw ExitError{kBadInput, "--base-grid is for --type quad"};
  if (a.type == "subdivision" && a.corners != "auto")
    throw ExitError{kBadInput, "--corners is for --type quad"};
  try {
    (void)remesh_weights_from_string(weights_name(a));
    (void)remesh_space_from_string(a.space);
    if (!base_is_file(a)) (void)remesh_base_from_string(a.base);
    (void)boundary_map_from_string(a.boundary);
    if (a.param != "mips") (void)weights_from_string(a.param);
  } catch (const InputError& e) {
    throw ExitError{kBadInput, e.what()};
  }
  if (a.curvature && !(*a.curvature >= 0.0 && *a.curvature <= 1e6))
    throw ExitError{kBadInput,
                    "--curvature must be a number >= 0 (0: thesis 3.2; 3 shrinks "
                    "the triangles where the surface bends)"};
  if (a.type == "quad" && a.curvature)
    throw ExitError{kBadInput, "--curvature is for --type subdivision"};
  if (a.atlas_base_faces && *a.atlas_base_faces < 1)
    throw ExitError{kBadInput, "--atlas-base-faces must be positive (or left out: auto)"};
}

nlohmann::json quality_json(const RemeshQuality& q) {
  return {{"hausdorff_remesh_to_input", q.hausdorff_remesh_to_input},
          {"hausdorff_input_to_remesh", q.hausdorff_input_to_remesh},
          {"min_angle_degrees", q.min_angle_degrees},
          {"relative_size_spread", q.relative_size_spread},
          {"shape_mean", q.shape_mean},
          {"shape_spread", q.shape_spread},
          {"valence6_share", q.valence6_share}};
}

void write_histograms(const fs::path& dir, const SurfaceMesh& remesh) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw ExitError{kIOFailure,
                    "--histograms: cannot create " + dir.string() + ": " + ec.message()};
  const QualityHistograms h = mesh_quality_histograms(remesh, 40);
  auto draw = [&](const Histogram& hist, const std::string& file, const std::string& title,
                  const std::string& label) {
    HistogramPlotOptions p;
    p.path = dir / file;
    p.title = title;
    p.x_label = label;
    p.bin_edges = hist.edges;
    p.counts.assign(hist.counts.begin(), hist.counts.end());
    p.log_x = hist.log_scale;
    writing([&] { (void)plot_histogram(p); });
  };
  draw(h.relative_size, "relative_size.png", "relative triangle size (thesis Fig. 3.14 left)",
       "area / mean area");
  draw(h.shape_deformation, "shape_deformation.png",
       "shape deformation E_2 (thesis Fig. 3.14 right)", "E_2 (2 = equilateral)");
}

void write_hierarchy(const fs::path& dir, const SubdivisionRemesh& r, const std::string& ext) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw ExitError{kIOFailure, "--hierarchy: cannot create " + dir.string() + ": " + ec.message()};
  for (std::size_t k = 0; k < r.level_vertices.size(); ++k) {
    const SurfaceMesh level = r.level_mesh(static_cast<int>(k));
    writing([&] { write_mesh(dir / ("level" + std::to_string(k) + ext), level); });
  }
}

SurfaceMesh triangulated(const SurfaceMesh& quads) {
  SurfaceMesh t;
  for (Vertex v : quads.vertices()) t.add_vertex(quads.point(v));
  for (Face f : quads.faces()) {
    std::vector<Vertex> c;
    for (Vertex v : CGAL::vertices_around_face(quads.halfedge(f), quads)) c.push_back(v);
    t.add_face(c[0], c[1], c[2]);
    t.add_face(c[0], c[2], c[3]);
  }
  return t;
}

// The atlas path over the user's base mesh: its vertices are vertices of the input (as `mercator
// atlas --base`, e.g. one written by `mercator atlas --base-out`).
BaseMesh given_base(const RemeshArgs& a, const ReadMeshResult& read) {
  const ReadMeshResult file = load_mesh(a.base, [&](const ReadMeshResult& b) {
    require_connected_manifold("--base " + a.base, b, "a base mesh");
  });
  try {
    return base_mesh_from_mesh(read.mesh, file.mesh);
  } catch (const Error& e) {
    if (dynamic_cast<const InputError*>(&e) == nullptr &&
        dynamic_cast<const TopologyError*>(&e) == nullptr)
      throw;
    throw ExitError{kBadInput, "--base " + a.base + ": " + e.what()};
  }
}

int run_subdivision(const RemeshArgs& a, const ReadMeshResult& read, nlohmann::json& report,
                    ProgressBar& progress, double& seconds_io) {
  SubdivisionRemeshOptions o;
  o.levels = a.levels.value_or(4);
  if (a.faces) o.target_faces = *a.faces;
  if (!base_is_file(a)) o.base = remesh_base_from_string(a.base);
  o.weights = remesh_weights_from_string(weights_name(a));
  o.space = remesh_space_from_string(a.space);
  o.param = param_options(a);
  o.boundary = boundary_map_from_string(a.boundary);
  if (a.curvature) o.curvature_adaptation = *a.curvature;
  if (a.atlas_base_faces) o.atlas_base_faces = *a.atlas_base_faces;
  o.seed = a.seed;
  o.max_memory_bytes = memory_budget(o.max_memory_bytes);
  o.progress = [&progress](const std::string& stage, double f) { progress.update(f, stage); };
  const auto t_base = std::chrono::steady_clock::now();
  const std::optional<BaseMesh> base =
      base_is_file(a) ? std::optional<BaseMesh>(given_base(a, read)) : std::nullopt;
  seconds_io += seconds_since(t_base);
  const auto start = std::chrono::steady_clock::now();
  const SubdivisionRemesh r =
      base ? remesh_subdivision_over_base(read.mesh, *base, o) : remesh_subdivision(read.mesh, o);
  const double seconds = seconds_since(start);
  progress.finish();
  for (const std::string& w : r.warnings) warn(w);
  if (!a.layout.empty() && r.uv.empty())
    throw ExitError{kBadInput,
                    "--layout needs a disc remeshed in one parameter domain; this "
                    "remesh went through the atlas"};
  const auto t_quality = std::chrono::steady_clock::now();
  const RemeshQuality q = measure_remesh_quality(read.mesh, r.mesh);
  const double seconds_quality = seconds_since(t_quality);

  const auto t_write = std::chrono::steady_clock::now();
  writing([&] { write_mesh(a.output, r.mesh); });
  if (!a.hierarchy.empty()) write_hierarchy(a.hierarchy, r, lower_extension(a.output));
  if (!a.histograms.empty()) write_histograms(a.histograms, r.mesh);
  if (!a.layout.empty())
    write_layout(
        a.layout, r.mesh, r.uv, measure_distortion(r.mesh, r.uv),
        "planar remesh S^" + std::to_string(r.levels) + " (" + weights_name(a) + " weights)");
  seconds_io += seconds_since(t_write);

  nlohmann::json per_level = nlohmann::json::array();
  for (std::size_t k = 0; k < r.level_triangles.size(); ++k)
    per_level.push_back({{"level", k},
                         {"vertices", r.level_vertices[k]},
                         {"faces", r.level_triangles[k].size() / 3}});
  report["levels"] = r.levels;
  report["base"] = {{"kind", base_is_file(a) ? "file" : to_string(r.base)},
                    {"faces", r.level_triangles[0].size() / 3},
                    {"vertices", r.level_vertices[0]}};
  report["faces_per_level"] = per_level;
  report["weights"] = weights_name(a);
  report["space"] = a.space;
  report["param"] = r.base == RemeshBase::atlas ? "atlas" : a.param;
  report["curvature_adaptation"] = o.curvature_adaptation;
  report["iterations"] = r.iterations;
  report["converged"] = r.converged;
  report["snapped"] = r.snapped;
  report["quality"] = quality_json(q);
  report["warnings"] = r.warnings;
  nlohmann::json chosen = nlohmann::json::object();
  if (a.base == "auto") chosen["base"] = to_string(r.base);
  if (a.faces) chosen["levels"] = r.levels;
  if (r.base == RemeshBase::atlas && !a.atlas_base_faces)
    chosen["atlas_base_faces"] = r.atlas_base_target;
  report["chosen"] = chosen;
  report["seconds"] = {{"total", seconds},         {"param", r.seconds_param},
                       {"base", r.seconds_base},   {"refine", r.seconds_refine},
                       {"solve", r.seconds_solve}, {"lift", r.seconds_lift},
                       {"relax", r.seconds_relax}, {"quality", seconds_quality}};
  return kSuccess;
}

int run_quad(const RemeshArgs& a, const ReadMeshResult& read, nlohmann::json& report,
             ProgressBar& progress, double& seconds_io) {
  QuadRemeshOptions o;
  const auto [m0, n0] = parse_grid(a.base_grid);
  o.base_u = m0;
  o.base_v = n0;
  o.levels = a.levels.value_or(4);
  if (a.faces) {
    const double j = std::log(double(*a.faces) / (double(m0) * n0)) / std::log(4.0);
    o.levels = std::clamp(static_cast<int>(std::lround(j)), 0, 12);
  }
  if (a.corners != "auto") o.corners = parse_vertex_ids(a.corners, "--corners", 4);
  o.weights = remesh_weights_from_string(weights_name(a));
  o.space = remesh_space_from_string(a.space);
  o.param = param_options(a);
  o.max_memory_bytes = memory_budget(o.max_memory_bytes);
  o.progress = [&progress](const std::string& stage, double f) { progress.update(f, stage); };
  const auto start = std::chrono::steady_clock::now();
  const QuadRemesh q = [&] {
    try {
      return remesh_quad(read.mesh, o);
    } catch (const InputError& e) {  // the boundary map's advice is for param, not for quads
      throw ExitError{kBadInput,
                      a.mesh + ": " +
                          for_cli_user(e.what(), {{"; use circle",
                                                   "; a quad grid needs four corners: use "
                                                   "--type subdivision"}})};
    }
  }();
  const double seconds = seconds_since(start);
  progress.finish();
  for (const std::string& w : q.warnings) warn(w);
  const SurfaceMesh quads = q.mesh();
  const auto t_quality = std::chrono::steady_clock::now();
  const RemeshQuality quality = measure_remesh_quality(read.mesh, triangulated(quads));
  const double seconds_quality = seconds_since(t_quality);
  const auto t_write = std::chrono::steady_clock::now();
  writing([&] { write_mesh(a.output, quads); });
  seconds_io += seconds_since(t_write);
  report["levels"] = o.levels;
  report["m"] = q.m;
  report["n"] = q.n;
  report["base_grid"] = {m0, n0};
  report["corners"] = q.corners;
  report["weights"] = weights_name(a);
  report["space"] = a.space;
  report["param"] = a.param;
  report["iterations"] = q.iterations;
  report["converged"] = q.converged;
  report["quality"] = {{"hausdorff_remesh_to_input", quality.hausdorff_remesh_to_input},
                       {"hausdorff_input_to_remesh", quality.hausdorff_input_to_remesh}};
  report["warnings"] = q.warnings;
  nlohmann::json chosen = nlohmann::json::object();
  if (a.corners == "auto") chosen["corners"] = q.corners;
  if (a.faces) chosen["levels"] = o.levels;
  report["chosen"] = chosen;
  report["seconds"] = {{"total", seconds},
                       {"param", q.seconds_param},
                       {"solve", q.seconds_solve},
                       {"lift", q.seconds_lift},
                       {"quality", seconds_quality}};
  return kSuccess;
}

int run_remesh(const RemeshArgs& a) {
  check_args(a);
  if (a.type == "quad" && !a.hierarchy.empty())
    throw ExitError{kBadInput, "--hierarchy is for --type subdivision"};
  if (a.type == "quad" && (!a.histograms.empty() || !a.layout.empty()))
    throw ExitError{kBadInput, "--histograms and --layout are for --type subdivision"};
  const auto io_start = std::chrono::steady_clock::now();
  const ReadMeshResult read = load_mesh(a.mesh, [&](const ReadMeshResult& r) {
    require_connected_manifold(a.mesh, r, "the remesh");
  });
  double seconds_io = seconds_since(io_start);
  nlohmann::json report;
  ProgressBar progress("remesh");
  try {
    if (a.type == "quad")
      run_quad(a, read, report, progress, seconds_io);
    else
      run_subdivision(a, read, report, progress, seconds_io);
  } catch (const TopologyError& e) {
    throw ExitError{kBadInput, a.mesh + ": " + e.what()};
  }
  report["input"] = input_json(read.mesh, summarize_topology(read.mesh));
  report["input"]["file"] = a.mesh;
  report["type"] = a.type;
  report["output"] = a.output;
  report["seconds"]["io"] = seconds_io;
  if (!a.report.empty()) write_json(a.report, report);
  if (a.json) {
    std::cout << report.dump(2) << '\n';
  } else {
    std::printf("remesh (%s): %s, %.3f s, Hausdorff %.3g / %.3g of the diagonal\n", a.type.c_str(),
                a.output.c_str(), report["seconds"]["total"].get<double>(),
                report["quality"]["hausdorff_remesh_to_input"].get<double>(),
                report["quality"]["hausdorff_input_to_remesh"].get<double>());
  }
  return kSuccess;
}

}  // namespace

Command add_remesh_command(CLI::App& parent) {
  auto a = std::make_shared<RemeshArgs>();
  CLI::App* app = parent.add_subcommand(
      "remesh",
      "Remesh with subdivision connectivity or a regular quad grid on the surface (thesis ch. 3)");
  app->add_option("MESH", a->mesh, "triangle mesh (subdivision: any genus; quad: a disc)")
      ->required();
  app->add_option("-o,--output", a->output, "remesh: .obj | .off | .ply (quads as 4-gons)")
      ->required();
  app->add_option("--type", a->type, "subdivision | quad")->capture_default_str();
  app->add_option("--levels", a->levels, "J refinements (default 4): faces = |T0| 4^J");
  app->add_option("--faces", a->faces, "choose J for about this many faces (or quads)");
  app->add_option("--base", a->base,
                  "subdivision: auto | hexagon | triangle | delaunay | atlas | FILE (a base mesh "
                  "on vertices of MESH, for the atlas path; e.g. from `mercator atlas --base-out`)")
      ->capture_default_str();
  app->add_option("--base-grid", a->base_grid, "quad: base grid MxN")->capture_default_str();
  app->add_option("--corners", a->corners, "quad: auto (angle rule) or four boundary ids i,j,k,l")
      ->capture_default_str();
  app->add_option("--weights", a->weights, "uniform | area (thesis eq. 3.1 / 3.2); default area");
  app->add_option("--param", a->param,
                  "phi: uniform | centripetal | chord | harmonic | shape-preserving | mean-value "
                  "| mips")
      ->capture_default_str();
  app->add_option("--boundary", a->boundary,
                  "subdivision disc: circle | circle-uniform | square | rectangle | project")
      ->capture_default_str();
  app->add_option("--curvature", a->curvature,
                  "disc, area weights: scale (3.2)'s areas by 1 + B curvature / mean, so "
                  "triangles shrink where the surface bends (default " +
                      std::to_string(SubdivisionRemeshOptions{}.curvature_adaptation).substr(0, 3) +
                      "; 0: thesis 3.2)");
  app->add_option("--space", a->space, "planar | spatial (thesis 3.2.1 / 3.2.2)")
      ->capture_default_str();
  app->add_option("--atlas-base-faces", a->atlas_base_faces,
                  "closed / higher genus / holes: base mesh size (default auto: faces / 64, "
                  "at least 100, at most a third of the input's faces; 100 with --levels)");
  app->add_option("--seed", a->seed, "atlas: seed of the collapse order")->capture_default_str();
  app->add_option("--hierarchy", a->hierarchy, "write T^0 .. T^J as DIR/levelK.EXT");
  app->add_option("--histograms", a->histograms,
                  "write relative size and shape histograms (Fig. 3.14) into DIR");
  app->add_option("--layout", a->layout, "disc: picture of the planar remesh S^J");
  app->add_option("--report", a->report, "JSON report file");
  app->add_flag("--json", a->json, "print the JSON report on stdout");
  return {app, [a] { return run_remesh(*a); }};
}

}  // namespace mercator::cli
