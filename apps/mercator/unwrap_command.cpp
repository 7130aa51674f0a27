// mercator unwrap MESH -o OUT.obj: texture atlas that keeps the mesh (issue 22): charts of input
// faces, free-boundary MIPS per chart (thesis 1.3), packed at one texel density.
#include "cli_common.hpp"
#include "commands.hpp"
#include "outputs.hpp"

#include <mercator/error.hpp>
#include <mercator/metrics/uv_atlas.hpp>
#include <mercator/param/mips.hpp>
#include <mercator/render/texture.hpp>
#include <mercator/render/uv_layout.hpp>
#include <mercator/unwrap/unwrap.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

namespace mercator::cli {
namespace {

struct UnwrapArgs {
  std::string mesh;
  std::string output;
  int resolution = UnwrapOptions{}.resolution;
  double padding = UnwrapOptions{}.padding_texels;
  double max_distortion = UnwrapOptions{}.max_distortion;
  double max_area_distortion = UnwrapOptions{}.max_area_distortion;
  double normal_angle = UnwrapOptions{}.max_normal_angle;
  double crease_angle = UnwrapOptions{}.crease_angle;
  std::string charts = "auto";
  std::string seams;
  std::string layout;
  std::string report;
  std::string texture = "checker";
  bool json = false;
  long long seed = 1;  // signed, so that "-1" is refused instead of wrapping to 2^64 - 1
};

int parse_charts(const std::string& text) {
  if (text == "auto") return 0;
  try {
    std::size_t used = 0;
    const long n = std::stol(text, &used);
    if (used == text.size() && n >= 1 && n <= 10000000) return static_cast<int>(n);
  } catch (const std::exception&) {
  }
  throw ExitError{kBadInput,
                  "--charts " + text + ": give auto or a positive number (default auto)"};
}

//! Inputs, outputs (by extension, with the OBJ's companions) and options, before any work.
void check_arguments(const UnwrapArgs& a, OutputSet& files) {
  files.add_input(a.mesh, "MESH");
  if (!a.seams.empty()) files.add_input(a.seams, "--seams");
  files.add(a.output, "-o", {".obj"}, "unwrapped mesh (per-corner texture coordinates)");
  if (a.texture != "checker" && a.texture != "none")
    throw ExitError{kBadInput,
                    "--texture " + a.texture + ": give checker or none (default checker)"};
  if (a.texture == "checker") add_texture_companions(files, a.output);
  files.add(a.layout, "--layout", {".png", ".svg", ".pdf"}, "layout");
  files.add(a.report, "--report", {".json"}, "report");
  if (a.resolution < 16 || a.resolution > 16384)
    throw ExitError{kBadInput, "--resolution must be in [16, 16384], got " +
                                   std::to_string(a.resolution) + " (default 1024)"};
  if (!(a.padding >= 0.0 && a.padding <= a.resolution / 8.0))
    throw ExitError{kBadInput, "--padding must be in [0, resolution / 8] texels, got " +
                                   std::to_string(a.padding) + " (default 2)"};
  if (!(a.max_distortion > 2.0) || !std::isfinite(a.max_distortion))
    throw ExitError{kBadInput, "--max-distortion must be above 2 (E_M of an isometric face), got " +
                                   std::to_string(a.max_distortion) + " (default 2.02)"};
  if (!(a.max_area_distortion == 0.0 || a.max_area_distortion >= 1.0))
    throw ExitError{kBadInput, "--max-area-distortion must be 0 (off) or at least 1, got " +
                                   std::to_string(a.max_area_distortion) + " (default 4)"};
  if (!(a.normal_angle > 0.0 && a.normal_angle <= 180.0))
    throw ExitError{kBadInput, "--normal-angle must be in (0, 180] degrees, got " +
                                   std::to_string(a.normal_angle)};
  if (!(a.crease_angle > 0.0 && a.crease_angle <= 180.0))
    throw ExitError{kBadInput, "--crease-angle must be in (0, 180] degrees, got " +
                                   std::to_string(a.crease_angle)};
  if (a.seed < 0)
    throw ExitError{kBadInput, "--seed " + std::to_string(a.seed) +
                                   ": give a non-negative integer (default 1)"};
  (void)parse_charts(a.charts);
}

//! The output must have the input's vertices and faces: a manifold, consistently oriented mesh
//! that needed no repair.
void check_input(const std::string& name, const ReadMeshResult& read) {
  require_manifold(name, read,
                   "unwrap keeps the mesh as it is, so repair it first (split or delete the "
                   "non-manifold parts)");
  const RepairReport& r = read.repairs;
  if (r.duplicated_vertices > 0 || r.reoriented_faces > 0 || r.removed_faces > 0)
    throw ExitError{kBadInput, name + ": the mesh needs repairs (" + read.repairs.warnings.front() +
                                   "); unwrap keeps the mesh as it is, so fix the file first"};
}

//! "a b" vertex-id pairs, one edge per line; '#' starts a comment.
std::vector<std::array<int, 2>> read_seams(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ExitError{kBadInput, "--seams " + path + ": cannot open the file"};
  std::vector<std::array<int, 2>> seams;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    line = line.substr(0, line.find('#'));
    std::istringstream fields(line);
    long a = 0, b = 0;
    std::string rest;
    if (!(fields >> a)) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;  // blank line
      throw ExitError{kBadInput, "--seams " + path + " line " + std::to_string(number) +
                                     ": give two vertex ids per line (\"12 40\")"};
    }
    if (!(fields >> b) || (fields >> rest) || a < 0 || b < 0 || a > 2147483647L || b > 2147483647L)
      throw ExitError{kBadInput, "--seams " + path + " line " + std::to_string(number) +
                                     ": give two non-negative vertex ids per line (\"12 40\")"};
    seams.push_back({static_cast<int>(a), static_cast<int>(b)});
  }
  return seams;
}

std::vector<double> face_energies(const SurfaceMesh& mesh, const Unwrap& u) {
  std::vector<double> values;
  values.reserve(mesh.number_of_faces());
  int f = 0;
  for (const Face face : mesh.faces()) {
    const Halfedge h = mesh.halfedge(face);
    const Point3 &p = mesh.point(mesh.source(h)), &q = mesh.point(mesh.target(h)),
                 &r = mesh.point(mesh.target(mesh.next(h)));
    const auto& t = u.corner_uv[f++];
    values.push_back(mips_triangle_energy(Vec3(p.x(), p.y(), p.z()), Vec3(q.x(), q.y(), q.z()),
                                          Vec3(r.x(), r.y(), r.z()), t[0], t[1], t[2]));
  }
  return values;
}

void write_unwrap_layout(const std::filesystem::path& path, const SurfaceMesh& mesh,
                         const Unwrap& u) {
  std::vector<Vec2> uv;
  const SurfaceMesh cut = cut_along_charts(mesh, u, &uv);
  LayoutOptions options;
  options.path = path;
  options.per_face_values = face_energies(mesh, u);
  options.value_label = "MIPS energy per face (2 = isometric up to scale)";
  options.title = "unwrap: " + std::to_string(u.charts) + " charts, " +
                  std::to_string(static_cast<int>(std::lround(100 * u.coverage))) + "% covered";
  writing([&] { (void)draw_uv_layout(cut, uv, options); });
}

nlohmann::json metrics_json(const UvAtlasMetrics& m) {
  return {{"flipped_triangles", m.flipped_triangles},
          {"folded_faces", m.folded_faces},
          {"overlapping_charts", m.overlapping_charts},
          {"mirrored_charts", m.mirrored_charts},
          {"mips_energy_mean", m.mips_energy_mean},
          {"mips_energy_p99", m.mips_energy_p99},
          {"mips_energy_max", m.mips_energy_max},
          {"area_distortion_p99", m.area_distortion_p99},
          {"texel_density_spread", m.texel_density_spread},
          {"faces_outside_unit_square", m.faces_outside_unit_square}};
}

int run_unwrap(const UnwrapArgs& a) {
  OutputSet files;
  check_arguments(a, files);
  const auto io_start = std::chrono::steady_clock::now();
  const ReadMeshResult read =
      load_mesh(a.mesh, [&](const ReadMeshResult& r) { check_input(a.mesh, r); });
  UnwrapOptions options;
  if (!a.seams.empty()) options.seams = read_seams(a.seams);
  const double seconds_read = seconds_since(io_start);

  options.resolution = a.resolution;
  options.padding_texels = a.padding;
  options.max_distortion = a.max_distortion;
  options.max_area_distortion = a.max_area_distortion;
  options.max_normal_angle = a.normal_angle;
  options.crease_angle = a.crease_angle;
  options.charts = parse_charts(a.charts);
  options.seed = static_cast<std::uint64_t>(a.seed);
  ProgressBar progress("unwrap");
  options.progress = [&progress](const std::string& stage, double fraction) {
    if (stage == "charts") progress.update(0.05 * fraction, stage);
    if (stage == "flatten") progress.update(0.05 + 0.75 * fraction, stage);
    if (stage == "pack") progress.update(0.8 + 0.2 * fraction, stage);
  };
  const auto start = std::chrono::steady_clock::now();
  Unwrap u;
  try {
    u = unwrap(read.mesh, options);
  } catch (const InputError& e) {
    throw ExitError{kBadInput, (a.seams.empty() ? a.mesh : "--seams " + a.seams) + ": " +
                                   for_cli_user(e.what(), {{"padding_texels", "--padding"},
                                                           {"resolution", "--resolution"}})};
  } catch (const TopologyError& e) {
    throw ExitError{kBadInput, a.mesh + ": " + for_cli_user(e.what())};
  }
  const double seconds_total = seconds_since(start);
  progress.finish();

  const auto measure_start = std::chrono::steady_clock::now();
  UvAtlasOptions measure_options;
  measure_options.resolution = a.resolution;
  const UvAtlasMetrics m = measure_uv_atlas(read.mesh, u.corner_uv, measure_options);
  const double seconds_measure = seconds_since(measure_start);
  std::vector<std::string> warnings = u.warnings;
  if (m.flipped_triangles > 0 || m.folded_faces > 0 || m.overlapping_charts > 0)
    warnings.push_back("the atlas has " + std::to_string(m.flipped_triangles) + " flipped, " +
                       std::to_string(m.folded_faces) + " folded faces and " +
                       std::to_string(m.overlapping_charts) +
                       " overlapping chart pairs (a bug: please report it with the mesh)");
  for (const std::string& w : warnings) warn(w);
  warnings.insert(warnings.begin(), read.warnings.begin(), read.warnings.end());

  nlohmann::json report;
  report["input"] = input_json(read.mesh, summarize_topology(read.mesh));
  report["input"]["file"] = a.mesh;
  report["charts"] = u.charts;
  report["charts_requested"] = a.charts;
  report["coverage"] = u.coverage;
  report["coverage_pixels"] = m.coverage;
  report["seam_length_ratio"] = m.seam_length_ratio;
  report["seam_edges"] = u.seam_edges;
  report["crease_edges"] = u.crease_edges;
  report["texel_density"] = u.texel_density;
  report["resolution"] = a.resolution;
  report["padding_texels"] = a.padding;
  report["max_distortion"] = a.max_distortion;
  report["max_area_distortion"] = a.max_area_distortion;
  report["splits"] = {{"not_disc", u.splits_not_disc}, {"flatten", u.splits_flatten}};
  report["merges"] = u.merges;
  report["metrics"] = metrics_json(m);
  report["seed"] = a.seed;
  report["texture"] = a.texture;
  report["warnings"] = warnings;
  report["output"] = a.output;

  const auto write_start = std::chrono::steady_clock::now();
  files.commit([&] {
    WriteMeshOptions mesh_options;
    mesh_options.corner_uv = &u.corner_uv;
    const std::filesystem::path out(a.output);
    if (a.texture == "checker") {
      CheckerOptions checker;
      checker.size_px = a.resolution;
      write_checkerboard_texture(checker_texture_path(out), checker);
      mesh_options.texture_image = checker_texture_path(out).filename().string();
    }
    write_mesh(out, read.mesh, mesh_options);
    if (!a.layout.empty()) write_unwrap_layout(a.layout, read.mesh, u);
    report["seconds"] = {
        {"total", seconds_total},       {"charts", u.seconds_charts},
        {"flatten", u.seconds_flatten}, {"pack", u.seconds_pack},
        {"measure", seconds_measure},   {"io", seconds_read + seconds_since(write_start)}};
    if (!a.report.empty()) write_json(a.report, report);
  });

  if (a.json) {
    std::cout << report.dump(2) << '\n';
  } else {
    std::printf("%s: %d charts, coverage %.1f%%, E_M mean %.4f / p99 %.4f, in %.3f s\n",
                a.output.c_str(), u.charts, 100 * u.coverage, m.mips_energy_mean, m.mips_energy_p99,
                seconds_total);
    std::printf("  flipped %d, folded %d, overlapping charts %d, texel density spread %.2g\n",
                m.flipped_triangles, m.folded_faces, m.overlapping_charts, m.texel_density_spread);
  }
  return kSuccess;
}

}  // namespace

Command add_unwrap_command(CLI::App& parent) {
  auto a = std::make_shared<UnwrapArgs>();
  CLI::App* app = parent.add_subcommand(
      "unwrap",
      "Texture atlas of any mesh that keeps its vertices and faces: charts of input faces, "
      "free-boundary MIPS per chart, packed at one texel density");
  app->add_option("MESH", a->mesh, "manifold triangle mesh (any genus, boundaries, components)")
      ->required();
  app->add_option("-o,--output", a->output,
                  "the input mesh with per-corner texture coordinates (.obj, with .mtl and a "
                  "checkerboard PNG unless --texture none)")
      ->required();
  app->add_option("--resolution", a->resolution, "texels per side the atlas is packed for")
      ->capture_default_str();
  app->add_option("--padding", a->padding, "gap between charts and to the edges, texels")
      ->capture_default_str();
  app->add_option("--max-distortion", a->max_distortion,
                  "split a chart whose area-weighted mean E_M per face is above this")
      ->capture_default_str();
  app->add_option("--max-area-distortion", a->max_area_distortion,
                  "split a chart whose texel density varies more than this factor (99th "
                  "percentile of its faces; 0: off)")
      ->capture_default_str();
  app->add_option("--charts", a->charts, "auto, or the number of seeds to grow charts from")
      ->capture_default_str();
  app->add_option("--normal-angle", a->normal_angle,
                  "auto charts: largest angle (degrees) of a face normal to its chart's mean")
      ->capture_default_str();
  app->add_option("--crease-angle", a->crease_angle,
                  "dihedral angle (degrees) from which an edge is a crease no chart crosses")
      ->capture_default_str();
  app->add_option("--seams", a->seams, "file of edges to cut: two vertex ids per line");
  app->add_option("--layout", a->layout, "picture of the atlas: .png | .svg | .pdf");
  app->add_option("--texture", a->texture, "checker (OUT.mtl + OUT-checker.png) or none")
      ->capture_default_str();
  app->add_option("--seed", a->seed, "seed of the MIPS vertex order")->capture_default_str();
  app->add_option("--report", a->report, "JSON report file");
  app->add_flag("--json", a->json, "print the JSON report on stdout");
  return {app, [a] { return run_unwrap(*a); }};
}

}  // namespace mercator::cli
