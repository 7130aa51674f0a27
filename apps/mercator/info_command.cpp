// mercator info MESH [--json]: topology, statistics and every validation problem of a mesh file.
#include "cli_common.hpp"
#include "commands.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

namespace mercator::cli {
namespace {

struct InfoArgs {
  std::string mesh;
  bool json = false;
  std::string report;
};

using IssueList = std::vector<std::pair<std::string, const ValidationIssue*>>;

IssueList validation_issues(const ValidationReport& v) {
  return {{"non_manifold_edges", &v.non_manifold_edges},
          {"non_manifold_vertices", &v.non_manifold_vertices},
          {"degenerate_faces", &v.degenerate_faces},
          {"duplicate_vertices", &v.duplicate_vertices},
          {"isolated_vertices", &v.isolated_vertices},
          {"non_finite_coordinates", &v.non_finite_coordinates},
          {"inconsistent_orientation", &v.inconsistent_orientation},
          {"out_of_range_indices", &v.out_of_range_indices}};
}

nlohmann::json validation_json(const ValidationReport& v) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [name, issue] : validation_issues(v))
    out[name] = {{"count", issue->count}, {"first_ids", issue->first_ids}};
  return out;
}

nlohmann::json repairs_json(const RepairReport& r) {
  return {{"merged_vertices", r.merged_vertices},
          {"duplicated_vertices", r.duplicated_vertices},
          {"reoriented_faces", r.reoriented_faces},
          {"removed_faces", r.removed_faces},
          {"removed_isolated_vertices", r.removed_isolated_vertices},
          {"warnings", r.warnings}};
}

nlohmann::json info_json(const std::string& path, const ReadMeshResult& read,
                         const TopologySummary& topology) {
  nlohmann::json out = input_json(read.mesh, topology);
  out["file"] = path;
  const BoundingBox box = bounding_box(read.mesh);
  out["bounding_box"] = {{"min", {box.min.x(), box.min.y(), box.min.z()}},
                         {"max", {box.max.x(), box.max.y(), box.max.z()}},
                         {"diagonal", box.diagonal()}};
  const EdgeLengthStats e = edge_length_stats(read.mesh);
  out["edge_length"] = {
      {"min", e.min}, {"max", e.max}, {"mean", e.mean}, {"median", e.median}, {"stddev", e.stddev}};
  out["has_uv"] = !read.uv.empty();
  out["validation"] = validation_json(read.validation);
  out["repairs"] = repairs_json(read.repairs);
  return out;
}

std::string join_ids(const std::vector<std::size_t>& ids, std::size_t total) {
  std::string s;
  for (std::size_t id : ids) s += (s.empty() ? "" : ", ") + std::to_string(id);
  if (total > ids.size()) s += ", ...";
  return s;
}

void print_info(const nlohmann::json& j, const ReadMeshResult& read) {
  auto line = [](const char* key, const std::string& value) {
    std::printf("  %-16s %s\n", key, value.c_str());
  };
  auto num = [](double x) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", x);
    return std::string(buf);
  };
  std::printf("%s\n", j["file"].get<std::string>().c_str());
  line("vertices", j["vertices"].dump());
  line("edges", j["edges"].dump());
  line("faces", j["faces"].dump());
  line("components", j["components"].dump());
  std::string loops = j["boundary_loops"].dump();
  if (!j["boundary_loop_lengths"].empty()) {
    loops += " (lengths";
    for (const auto& l : j["boundary_loop_lengths"]) loops += " " + num(l.get<double>());
    loops += ")";
  }
  line("boundary loops", loops);
  line("euler char.", j["euler_characteristic"].dump());
  line("genus", j["genus"].dump());
  line("disc", j["is_disc"].get<bool>() ? "yes" : "no");
  const auto& b = j["bounding_box"];
  line("bounding box", "[" + num(b["min"][0]) + ", " + num(b["min"][1]) + ", " + num(b["min"][2]) +
                           "] - [" + num(b["max"][0]) + ", " + num(b["max"][1]) + ", " +
                           num(b["max"][2]) + "], diagonal " + num(b["diagonal"]));
  const auto& e = j["edge_length"];
  line("edge lengths", "min " + num(e["min"]) + ", mean " + num(e["mean"]) + ", median " +
                           num(e["median"]) + ", max " + num(e["max"]) + ", stddev " +
                           num(e["stddev"]));
  line("uv", j["has_uv"].get<bool>() ? "yes" : "no");
  bool any = false;
  for (const auto& [name, issue] : validation_issues(read.validation)) {
    if (issue->count == 0) continue;
    if (!any) std::printf("  problems:\n");
    any = true;
    std::printf("    %-26s %zu (first: %s)\n", name.c_str(), issue->count,
                join_ids(issue->first_ids, issue->count).c_str());
  }
  if (!any) line("problems", "none");
  if (read.repairs.warnings.empty()) {
    line("repairs", "none");
  } else {
    std::printf("  repairs:\n");
    for (const std::string& w : read.repairs.warnings) std::printf("    %s\n", w.c_str());
  }
}

int run_info(const InfoArgs& args) {
  OutputSet files;
  files.add_input(args.mesh, "MESH");
  files.add(args.report, "--report", {".json"}, "report");
  const ReadMeshResult read = load_mesh(args.mesh);
  const TopologySummary topology = summarize_topology(read.mesh);
  const nlohmann::json j = info_json(args.mesh, read, topology);
  if (args.json)
    std::cout << j.dump(2) << '\n';
  else
    print_info(j, read);
  if (!args.report.empty()) files.commit([&] { write_json(args.report, j); });
  return kSuccess;
}

}  // namespace

Command add_info_command(CLI::App& parent) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* app = parent.add_subcommand("info", "Topology, statistics and problems of a mesh");
  app->add_option("MESH", args->mesh, "mesh file (.off .obj .ply .stl)")->required();
  app->add_flag("--json", args->json, "print the report as JSON on stdout");
  app->add_option("--report", args->report, "also write the JSON report to this file");
  return {app, [args] { return run_info(*args); }};
}

}  // namespace mercator::cli
