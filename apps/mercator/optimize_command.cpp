// mercator optimize MESH -o OUT: greedy edge swaps that lower a discrete smoothness functional
// (thesis 2.3.2); vertices, their order and the boundary stay as they are.
#include "cli_common.hpp"
#include "commands.hpp"
#include "outputs.hpp"

#include <mercator/error.hpp>
#include <mercator/optimize/edge_swap.hpp>

#include <chrono>
#include <iostream>
#include <memory>

namespace mercator::cli {
namespace {

struct OptimizeArgs {
  std::string mesh;
  std::string output;
  std::string functional = "F2";
  long long max_swaps = 0;  // signed, so that a negative count is rejected, not wrapped
  std::string report;
  bool json = false;
};

int run_optimize(const OptimizeArgs& a) {
  check_output_extension(a.output, {".obj", ".off", ".ply", ".stl"}, "output mesh");
  if (!a.report.empty()) check_output_extension(a.report, {".json"}, "report");
  EdgeSwapOptions options;
  try {
    options.functional = functional_from_string(a.functional);
  } catch (const InputError& e) {
    throw ExitError{kBadInput, std::string("--functional: ") + e.what()};
  }
  if (a.max_swaps < 0)
    throw ExitError{kBadInput, "--max-swaps: " + std::to_string(a.max_swaps) +
                                   " is negative; give a swap count (0: until no swap lowers the "
                                   "functional)"};
  options.max_swaps = static_cast<std::size_t>(a.max_swaps);
  const auto io_start = std::chrono::steady_clock::now();
  ReadMeshResult read = load_mesh(a.mesh);
  const double seconds_read = seconds_since(io_start);
  const TopologySummary topology = summarize_topology(read.mesh);

  ProgressBar progress("optimize " + to_string(options.functional));
  options.progress = [&progress](double fraction) { progress.update(fraction); };
  EdgeSwapResult r;
  try {
    r = optimize_edge_swaps(read.mesh, options);
  } catch (const InputError& e) {
    throw ExitError{kBadInput, a.mesh + ": " + e.what()};
  }
  progress.finish();
  for (const std::string& w : r.warnings) warn(w);

  const auto write_start = std::chrono::steady_clock::now();
  WriteMeshOptions write_options;
  if (!read.uv.empty()) write_options.uv = &read.uv;  // vertices are unchanged: UVs stay valid
  writing([&] { write_mesh(a.output, read.mesh, write_options); });

  nlohmann::json report;
  report["input"] = input_json(read.mesh, topology);
  report["input"]["file"] = a.mesh;
  report["functional"] = to_string(options.functional);
  report["functional_before"] = r.functional_before;
  report["functional_after"] = r.functional_after;
  report["swaps"] = r.swaps;
  report["evaluations"] = r.evaluations;
  report["max_swaps"] = a.max_swaps;
  report["warnings"] = r.warnings;
  report["output"] = a.output;
  report["seconds"] = {{"total", r.seconds}, {"io", seconds_read + seconds_since(write_start)}};
  if (!a.report.empty()) write_json(a.report, report);
  if (a.json) {
    std::cout << report.dump(2) << '\n';
  } else {
    std::cout << "optimize " << report["functional"].get<std::string>() << ": "
              << r.functional_before << " -> " << r.functional_after << " by " << r.swaps
              << " swaps (" << r.evaluations << " swap evaluations) in " << r.seconds << " s\n";
  }
  return kSuccess;
}

}  // namespace

Command add_optimize_command(CLI::App& parent) {
  auto a = std::make_shared<OptimizeArgs>();
  CLI::App* app = parent.add_subcommand(
      "optimize",
      "Swap edges of a triangle mesh while a discrete curvature functional drops (thesis 2.3)");
  app->add_option("MESH", a->mesh, "triangle mesh (.off .obj .ply .stl)")->required();
  app->add_option("-o,--output", a->output, "optimized mesh: .obj .off .ply .stl")->required();
  app->add_option("--functional", a->functional,
                  "F1 = ||H||_2^2 | F2 = ||H||_1 | F3 = ||kappa||_1 (thesis 2.3.2)")
      ->capture_default_str();
  app->add_option("--max-swaps", a->max_swaps,
                  "stop after this many swaps; 0: until none lowers it")
      ->capture_default_str();
  app->add_option("--report", a->report, "JSON report file");
  app->add_flag("--json", a->json, "print the JSON report on stdout");
  return {app, [a] { return run_optimize(*a); }};
}

}  // namespace mercator::cli
