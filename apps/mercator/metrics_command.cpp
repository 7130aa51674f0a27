// mercator metrics MESH_WITH_UV: distortion of an existing UV map, with histogram pictures.
#include "cli_common.hpp"
#include "commands.hpp"
#include "outputs.hpp"

#include <mercator/error.hpp>
#include <mercator/metrics/distortion.hpp>
#include <mercator/metrics/histogram.hpp>
#include <mercator/render/plot.hpp>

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
  const ReadMeshResult read = load_mesh(a.mesh);
  if (read.uv.empty())
    throw ExitError{kBadInput, a.mesh +
                                   ": has no texture coordinates (OBJ vt or PLY u v); "
                                   "make some with `mercator param`"};
  const DistortionMetrics metrics = measure_distortion(read.mesh, read.uv);
  std::vector<std::string> warnings = read.warnings;  // repairs (printed by load_mesh)
  if (const std::string w = bijectivity_warning(metrics); !w.empty()) {
    warn(w);
    warnings.push_back(w);
  }
  nlohmann::json report;
  report["input"] = input_json(read.mesh, summarize_topology(read.mesh));
  report["input"]["file"] = a.mesh;
  report["metrics"] = metrics_json(metrics);
  report["warnings"] = warnings;
  if (!a.histograms.empty())
    report["pictures"] = {size_png(a.histograms).string(), shape_png(a.histograms).string()};
  files.commit([&] {
    if (!a.histograms.empty()) write_histograms(a.histograms, metrics);
    if (!a.layout.empty()) write_layout(a.layout, read.mesh, read.uv, metrics, a.mesh);
    if (!a.report.empty()) write_json(a.report, report);
  });
  if (a.json) {
    std::cout << report.dump(2) << '\n';
  } else {
    const auto& m = report["metrics"];
    std::printf("%s\n", a.mesh.c_str());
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
  return {app, [a] { return run_metrics(*a); }};
}

}  // namespace mercator::cli
