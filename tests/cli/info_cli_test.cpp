// `mercator info`, the global options, and every bad-input case of the CLI contract (DESIGN.md):
// exit code 2, one line on stderr naming the file and the problem, no output file.
#include "cli/cli_runner.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

namespace mercator::testing {
namespace {

namespace fs = std::filesystem;

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

TEST(CliGlobal, HelpListsSubcommandsAndExitsZero) {
  const CliRun r = run_cli({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("info"), std::string::npos);
  EXPECT_NE(r.out.find("Exit codes"), std::string::npos);
}

TEST(CliGlobal, VersionPrintsTheProjectVersion) {
  const CliRun r = run_cli({"--version"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find(std::string("mercator ") + MERCATOR_VERSION), std::string::npos);
}

TEST(CliGlobal, HelpSubcommandShowsThatSubcommandsOptions) {
  const CliRun r = run_cli({"help", "info"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--json"), std::string::npos);
  const CliRun bad = run_cli({"help", "no-such-command"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.err_lines().size(), 1u);
}

TEST(CliGlobal, UnknownSubcommandOrOptionIsAUsageError) {
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"frobnicate"}, {"info", "--no-such-flag", "x.off"}, {"info"}, {}}) {
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args.size();
    ASSERT_FALSE(r.err_lines().empty());
    EXPECT_EQ(r.err_lines().back().rfind("mercator: error: ", 0), 0u) << r.err;
  }
}

TEST(CliInfo, DiscMeshReportsItsTopologyAsJson) {
  const CliRun r = run_cli({"info", mesh_path("lion-head.off").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["vertices"], 8356);
  EXPECT_EQ(j["faces"], 16674);
  EXPECT_EQ(j["boundary_loops"], 1);
  EXPECT_EQ(j["genus"], 0);
  EXPECT_EQ(j["components"], 1);
  EXPECT_TRUE(j["is_disc"].get<bool>());
  // Euler's formula V - E + F = chi with chi = 2 - 2g - b for one component.
  EXPECT_EQ(j["vertices"].get<int>() - j["edges"].get<int>() + j["faces"].get<int>(),
            j["euler_characteristic"].get<int>());
  EXPECT_EQ(j["euler_characteristic"], 1);
  EXPECT_EQ(j["validation"]["non_manifold_edges"]["count"], 0);
  const auto& box = j["bounding_box"];
  for (int i = 0; i < 3; ++i) EXPECT_LT(box["min"][i].get<double>(), box["max"][i].get<double>());
  EXPECT_LE(j["edge_length"]["min"].get<double>(), j["edge_length"]["mean"].get<double>());
}

TEST(CliInfo, HumanReadableOutputNamesTheGenus) {
  const CliRun r = run_cli({"info", mesh_path("elephant.off").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("genus"), std::string::npos);
  EXPECT_NE(r.out.find(" 3\n"), std::string::npos);
}

TEST(CliInfo, ReportFileEqualsJsonOutput) {
  const fs::path dir = scratch_dir("info-report");
  const fs::path report = dir / "r.json";
  const CliRun r =
      run_cli({"info", mesh_path("nefertiti.off").string(), "--json", "--report", report.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(report)), nlohmann::json::parse(r.out));
}

TEST(CliInfo, ReportIntoMissingFolderIsAnIOErrorAndWritesNothing) {
  const fs::path dir = scratch_dir("info-missing");
  const fs::path report = dir / "no" / "such" / "r.json";
  const CliRun r =
      run_cli({"info", mesh_path("nefertiti.off").string(), "--report", report.string()});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_FALSE(fs::exists(report));
}

struct BadInput {
  std::string name;     // file name to create (empty: use `path` as is)
  std::string content;  // file content
  bool directory = false;
};

class CliBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(CliBadInput, ExitsTwoWithOneLineNamingTheFileAndWritesNoReport) {
  const BadInput& bad = GetParam();
  const fs::path dir = scratch_dir("bad-" + bad.name);
  const fs::path input = dir / bad.name;
  if (bad.directory)
    fs::create_directories(input);
  else if (bad.name != "missing.off")
    write_text(input, bad.content);
  const fs::path report = dir / "report.json";
  const CliRun r = run_cli({"info", input.string(), "--report", report.string()});
  EXPECT_EQ(r.exit_code, 2) << bad.name << ": " << r.err;
  const auto lines = r.err_lines();
  ASSERT_EQ(lines.size(), 1u) << bad.name << ": " << r.err;
  EXPECT_EQ(lines[0].rfind("mercator: error: ", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find(bad.name), std::string::npos)
      << "message must name the file: " << lines[0];
  EXPECT_FALSE(fs::exists(report));
}

std::string garbage(std::size_t n) {
  std::string s(n, '\0');
  unsigned x = 12345u;
  for (char& c : s) {
    x = x * 1103515245u + 12345u;
    c = static_cast<char>(x >> 16);
  }
  return s;
}

const std::string kTetFaces = "3 0 1 2\n3 0 2 3\n3 0 3 1\n3 1 3 2\n";

INSTANTIATE_TEST_SUITE_P(
    Cases, CliBadInput,
    ::testing::Values(
        BadInput{"missing.off", ""}, BadInput{"folder.off", "", true}, BadInput{"empty.off", ""},
        BadInput{"mesh.xyzw", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"},
        BadInput{"truncated.off", "OFF\n8 1 0\n0 0 0\n1 0 0\n0 1 0\n"},
        BadInput{"out-of-range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"},
        BadInput{"negative.off", "OFF\n-3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"},
        BadInput{"nan.off", "OFF\n4 4 0\n0 0 0\n1 0 0\nnan 1 0\n0 0 1\n" + kTetFaces},
        BadInput{"inf.off", "OFF\n4 4 0\n0 0 0\n1 0 inf\n0 1 0\n0 0 1\n" + kTetFaces},
        BadInput{"garbage.off", garbage(4096)}, BadInput{"garbage.ply", garbage(4096)},
        BadInput{"garbage.stl", garbage(4093)}, BadInput{"garbage.obj", garbage(4096)},
        BadInput{"no-faces.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n"},
        BadInput{"no-faces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"}),
    [](const auto& param_info) {
      std::string n = param_info.param.name;
      for (char& c : n)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      return n;
    });

TEST(CliInfo, NonManifoldEdgeIsRepairedWithAWarning) {
  const fs::path dir = scratch_dir("nm-edge");
  const fs::path input = dir / "fin.off";
  // Three triangles share the edge 0-1.
  write_text(input, "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n");
  const CliRun r = run_cli({"info", input.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning"), std::string::npos);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["validation"]["non_manifold_edges"]["count"], 1);
  EXPECT_GT(j["repairs"]["duplicated_vertices"].get<int>(), 0);
  EXPECT_EQ(j["faces"], 3);  // nothing dropped
}

TEST(CliInfo, BowtieVertexIsRepairedWithAWarning) {
  const fs::path dir = scratch_dir("bowtie");
  const fs::path input = dir / "bowtie.off";
  // Two triangles touching only at vertex 0.
  write_text(input, "OFF\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n-1 0 0\n-1 -1 0\n3 0 1 2\n3 0 3 4\n");
  const CliRun r = run_cli({"info", input.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning"), std::string::npos);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["validation"]["non_manifold_vertices"]["count"], 1);
  EXPECT_EQ(j["vertices"], 6);  // the bowtie vertex was duplicated
  EXPECT_EQ(j["faces"], 2);
  EXPECT_EQ(j["components"], 2);
}

}  // namespace
}  // namespace mercator::testing
