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
std::vector<std::string> write_histograms(const std::filesystem::path& dir,
                                          const DistortionMetrics& metrics) {
  const QualityHistograms q = distortion_histograms(metrics);
  const auto size_png = dir / "relative-size.png", shape_png = dir / "shape-deformation.png";
  try {
    plot_one(size_png, q.relative_size, "Relative triangle size (uv share / 3D share)",
             "relative size (1 = area preserved)");
    plot_one(shape_png, q.shape_deformation, "Shape deformation (MIPS energy per face)",
             "E_M per face (2 = similar triangle)");
  } catch (const IOError& e) {
    throw ExitError{kIOFailure, e.what()};
  }
  return {size_png.string(), shape_png.string()};
}

int run_metrics(const MetricsArgs& a) {
  if (!a.report.empty()) check_output_extension(a.report, {".json"}, "report");
  if (!a.layout.empty()) check_output_extension(a.layout, {".png", ".svg", ".pdf"}, "layout");
  if (!a.histograms.empty() && !std::filesystem::is_directory(a.histograms))
    throw ExitError{kBadInput, "--histograms " + a.histograms +
                                   ": not a folder; create it first or name an existing one"};
  const ReadMeshResult read = load_mesh(a.mesh);
  if (read.uv.empty())
    throw ExitError{kBadInput, a.mesh +
                                   ": has no texture coordinates (OBJ vt or PLY u v); "
                                   "make some with `mercator param`"};
  const DistortionMetrics metrics = measure_distortion(read.mesh, read.uv);
  warn_if_not_bijective(metrics);
  nlohmann::json report;
  report["input"] = input_json(read.mesh, summarize_topology(read.mesh));
  report["input"]["file"] = a.mesh;
  report["metrics"] = metrics_json(metrics);
  if (!a.histograms.empty()) report["pictures"] = write_histograms(a.histograms, metrics);
  if (!a.layout.empty()) write_layout(a.layout, read.mesh, read.uv, metrics, a.mesh);
  if (!a.report.empty()) write_json(a.report, report);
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
