// mercator metrics MESH_WITH_UV: distortion of an existing UV map (per vertex, or per face corner
// for texture atlases with seams), with histogram pictures.
#include "cli_common.hpp"
#include "commands.hpp"
#include "outputs.hpp"

#include <mercator/error.hpp>
#include <mercator/metrics/distortion.hpp>
#include <mercator/metrics/histogram.hpp>
#include <mercator/metrics/uv_atlas.hpp>
#include <mercator/render/plot.hpp>
#include <mercator/render/uv_layout.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>

namespace mercator::cli {
namespace {

struct MetricsArgs {
  std::string mesh;
  bool json = false;
  std::string report;
  std::string histograms;  // folder
  std::string layout;
  int resolution = 1024;
};

void plot_one(const std::filesystem::path& path, const Histogram& h, const std::string& title,
              const std::string& x_label) {
  HistogramPlotOptions plot;
  plot.path = path;
  plot.title = title;
  plot.x_label = x_label;
  plot.bin_edges = h.edges;
  plot.counts.assign(h.counts.begin(), h.counts.end());
  plot.log_x = h.log_scale;
  (void)plot_histogram(plot);
}

//! Thesis Fig. 3.14 style pictures: relative triangle size and shape deformation.
std::filesystem::path size_png(const std::filesystem::path& dir) {
  return dir / "relative-size.png";
}
std::filesystem::path shape_png(const std::filesystem::path& dir) {
  return dir / "shape-deformation.png";
}

void write_histograms(const std::filesystem::path& dir, const DistortionMetrics& metrics) {
  const QualityHistograms q = distortion_histograms(metrics);
  writing([&] {
    plot_one(size_png(dir), q.relative_size, "Relative triangle size (uv share / 3D share)",
             "relative size (1 = area preserved)");
    plot_one(shape_png(dir), q.shape_deformation, "Shape deformation (MIPS energy per face)",
             "E_M per face (2 = similar triangle)");
  });
}

//! The seam-aware measures next to the per-vertex ones; flipped_triangles is the atlas's
//! (against each chart's orientation) only for per-corner UVs.
void merge_atlas_metrics(nlohmann::json& m, const UvAtlasMetrics& atlas) {
  if (!m.contains("flipped_triangles")) m["flipped_triangles"] = atlas.flipped_triangles;
  m["folded_faces"] = atlas.folded_faces;
  m["overlapping_charts"] = atlas.overlapping_charts;
  m["mirrored_charts"] = atlas.mirrored_charts;
  m["degenerate_uv_faces"] = atlas.degenerate_uv_faces;
  m["faces_outside_unit_square"] = atlas.faces_outside_unit_square;
  m["seam_edges"] = atlas.seam_edges;
  m["mips_energy_mean"] = atlas.mips_energy_mean;
  m["mips_energy_p99"] = atlas.mips_energy_p99;
  m["mips_energy_max"] = atlas.mips_energy_max;
  m["area_distortion_p99"] = atlas.area_distortion_p99;
  m["texel_density_spread"] = atlas.texel_density_spread;
}

//! Names what is wrong with an atlas for texturing; empty when nothing is. Per-vertex maps leave
//! flips and folds to the bijectivity warning.
std::string atlas_warning(const UvAtlasMetrics& m, bool per_corner) {
  std::string what;
  auto add = [&](int count, const std::string& text) {
    if (count > 0) what += (what.empty() ? "" : ", ") + std::to_string(count) + " " + text;
  };
  if (per_corner) {
    add(m.flipped_triangles, "flipped triangle(s)");
    add(m.folded_faces, "folded face(s)");
  }
  add(m.overlapping_charts, "overlapping chart pair(s)");
  add(m.mirrored_charts, "mirrored chart(s)");
  if (what.empty()) return {};
  return "the UV atlas has " + what + "; re-unwrap with `mercator unwrap`";
}

void write_atlas_layout(const std::filesystem::path& path, const SurfaceMesh& mesh,
                        const std::vector<std::array<Vec2, 3>>& corner_uv,
                        const UvAtlasMetrics& atlas, const std::string& title) {
  LayoutOptions options;
  options.path = path;
  options.per_face_values = atlas.per_face_mips;
  options.value_label = "MIPS energy per face (2 = isometric up to scale)";
  options.title = title;
  options.highlight_faces = atlas.flipped_face_ids;
  options.highlight_faces.insert(options.highlight_faces.end(), atlas.folded_face_ids.begin(),
                                 atlas.folded_face_ids.end());
  std::sort(options.highlight_faces.begin(), options.highlight_faces.end());
  options.highlight_faces.erase(
      std::unique(options.highlight_faces.begin(), options.highlight_faces.end()),
      options.highlight_faces.end());
  options.highlight_label = "flipped or folded faces";
  writing([&] { (void)draw_uv_layout(mesh, corner_uv, options); });
}

int run_metrics(const MetricsArgs& a) {
  OutputSet files;
  files.add_input(a.mesh, "MESH");
  files.add(a.report, "--report", {".json"}, "report");
  files.add(a.layout, "--layout", {".png", ".svg", ".pdf"}, "layout");
  if (!a.histograms.empty()) {
    files.add_folder(a.histograms, "--histograms");
    files.add_companion(size_png(a.histograms), "--histograms");
    files.add_companion(shape_png(a.histograms), "--histograms");
  }
  if (a.resolution < 1 || a.resolution > 16384)
    throw ExitError{kBadInput, "--resolution " + std::to_string(a.resolution) +
                                   " is out of range; use 1 .. 16384 pixels per side"};
  const ReadMeshResult read = load_mesh(a.mesh);
  if (read.uv.empty())
    throw ExitError{kBadInput, a.mesh +
                                   ": has no texture coordinates (OBJ vt or PLY u v); "
                                   "make some with `mercator param` or `mercator unwrap`"};
  const bool seams = !read.corner_uv.empty();
  const auto corner_uv = seams ? read.corner_uv : corner_uv_of(read.mesh, read.uv);
  UvAtlasOptions atlas_options;
  atlas_options.resolution = a.resolution;
  const UvAtlasMetrics atlas = measure_uv_atlas(read.mesh, corner_uv, atlas_options);
  std::vector<std::string> warnings = read.warnings;  // repairs (printed by load_mesh)
  auto add_warning = [&](const std::string& w) {
    if (w.empty()) return;
    warn(w);
    warnings.push_back(w);
  };
  nlohmann::json report;
  report["input"] = input_json(read.mesh, summarize_topology(read.mesh));
  report["input"]["file"] = a.mesh;
  report["uv"] = seams ? "per corner" : "per vertex";
  report["charts"] = atlas.charts;
  report["coverage"] = atlas.coverage;
  report["seam_length_ratio"] = atlas.seam_length_ratio;
  DistortionMetrics metrics;  // per vertex: the whole map; per corner: per-face arrays only
  if (seams) {
    report["metrics"] = nlohmann::json::object();
    metrics.faces = read.mesh.number_of_faces();
    metrics.per_face_mips = atlas.per_face_mips;
    metrics.per_face_area_ratio = atlas.per_face_area_ratio;
    metrics.flipped_faces = atlas.flipped_face_ids;
  } else {
    metrics = measure_distortion(read.mesh, read.uv);
    add_warning(bijectivity_warning(metrics));
    report["metrics"] = metrics_json(metrics);
  }
  add_warning(atlas_warning(atlas, seams));
  merge_atlas_metrics(report["metrics"], atlas);
  report["warnings"] = warnings;
  if (!a.histograms.empty())
    report["pictures"] = {size_png(a.histograms).string(), shape_png(a.histograms).string()};
  files.commit([&] {
    if (!a.histograms.empty()) write_histograms(a.histograms, metrics);
    if (!a.layout.empty() && seams)
      write_atlas_layout(a.layout, read.mesh, corner_uv, atlas, a.mesh);
    if (!a.layout.empty() && !seams) write_layout(a.layout, read.mesh, read.uv, metrics, a.mesh);
    if (!a.report.empty()) write_json(a.report, report);
  });
  if (a.json) {
    std::cout << report.dump(2) << '\n';
  } else {
    const auto& m = report["metrics"];
    std::printf("%s: %s UVs, %d charts, coverage %.4g, seam length ratio %.4g\n", a.mesh.c_str(),
                seams ? "per-corner" : "per-vertex", atlas.charts, atlas.coverage,
                atlas.seam_length_ratio);
    for (const auto& [key, value] : m.items())
      std::printf("  %-22s %s\n", key.c_str(), value.dump().c_str());
  }
  return kSuccess;
}

}  // namespace

Command add_metrics_command(CLI::App& parent) {
  auto a = std::make_shared<MetricsArgs>();
  CLI::App* app = parent.add_subcommand("metrics", "Distortion of an existing UV map");
  app->add_option("MESH", a->mesh, "mesh with UVs (.obj with vt, .ply with u v)")->required();
  app->add_flag("--json", a->json, "print the JSON report on stdout");
  app->add_option("--report", a->report, "JSON report file");
  app->add_option("--histograms", a->histograms,
                  "folder for relative-size.png and shape-deformation.png (thesis Fig. 3.14)");
  app->add_option("--layout", a->layout, "picture of the UV layout: .png | .svg | .pdf");
  app->add_option("--resolution", a->resolution,
                  "pixels per side of [0,1]^2 for the coverage (default 1024)");
  return {app, [a] { return run_metrics(*a); }};
}

}  // namespace mercator::cli
