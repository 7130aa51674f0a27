// `mercator optimize` through the real binary: the report's fields against the written mesh,
// every functional, bad input and options rejected with one line and no output file.
#include "cli/cli_runner.hpp"

#include <mercator/io/mesh_io.hpp>
#include <mercator/optimize/edge_swap.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

namespace mercator::testing {
namespace {

namespace fs = std::filesystem;

TEST(CliOptimize, WritesTheSwappedMeshAndAReportThatMatchesIt) {
  const fs::path dir = scratch_dir("optimize-ok");
  const fs::path out = dir / "opt.off", report = dir / "r.json";
  const fs::path mesh = mesh_path("three_peaks.off");
  const CliRun r =
      run_cli({"optimize", mesh.string(), "-o", out.string(), "--report", report.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(report));
  for (const char* k : {"vertices", "faces", "boundary_loops", "genus", "components"})
    EXPECT_TRUE(j["input"].contains(k)) << k;
  EXPECT_EQ(j["functional"], "F2");  // the default
  for (const char* k : {"functional_before", "functional_after", "swaps", "evaluations"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_TRUE(j["seconds"].contains("total"));
  const SurfaceMesh in = read_mesh(mesh).mesh, back = read_mesh(out).mesh;
  EXPECT_EQ(back.number_of_vertices(), in.number_of_vertices());
  EXPECT_EQ(back.number_of_faces(), in.number_of_faces());
  const double before = smoothness_functional(in, SmoothnessFunctional::mean_curvature_l1);
  const double after = smoothness_functional(back, SmoothnessFunctional::mean_curvature_l1);
  EXPECT_NEAR(j["functional_before"].get<double>(), before, 1e-9 * before);
  EXPECT_NEAR(j["functional_after"].get<double>(), after, 1e-9 * before);
  EXPECT_GT(j["swaps"].get<int>(), 0);
  EXPECT_LT(after, before);
}

TEST(CliOptimize, EveryFunctionalLowersItself) {
  const fs::path dir = scratch_dir("optimize-f");
  for (const std::string f : {"F1", "F2", "F3"}) {
    const CliRun r = run_cli({"optimize", mesh_path("nefertiti.off").string(), "-o",
                              (dir / ("o" + f + ".ply")).string(), "--functional", f, "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["functional"], f);
    EXPECT_LE(j["functional_after"].get<double>(), j["functional_before"].get<double>());
  }
}

TEST(CliOptimize, BadInputAndOptionsExitTwoWithOneLineAndNoFile) {
  const fs::path dir = scratch_dir("optimize-bad");
  const fs::path empty = dir / "empty.off", nan = dir / "nan.off", unknown = dir / "m.xyz2";
  std::ofstream(empty) << "";
  std::ofstream(nan) << "OFF\n3 1 0\n0 0 0\nnan 1 0\n0 1 0\n3 0 1 2\n";
  std::ofstream(unknown) << "1 2 3\n";
  const std::string mesh = mesh_path("nefertiti.off").string();
  const fs::path outdir = dir / "out";
  fs::create_directories(outdir);
  const std::string out = (outdir / "o.off").string();
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"optimize", (dir / "missing.off").string(), "-o", out},
           {"optimize", empty.string(), "-o", out},
           {"optimize", nan.string(), "-o", out},
           {"optimize", unknown.string(), "-o", out},
           {"optimize", mesh, "-o", out, "--functional", "F4"},
           {"optimize", mesh, "-o", out, "--max-swaps", "-3"},
           {"optimize", mesh, "-o", (outdir / "o.xyz").string()},
           {"optimize", mesh, "-o", out, "--report", (outdir / "r.txt").string()},
           {"optimize", mesh}}) {
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args.back() << ": " << r.err;
    EXPECT_EQ(r.err_lines().size(), 1u) << r.err;
    EXPECT_EQ(r.err.rfind("mercator: error: ", 0), 0u) << r.err;
    EXPECT_TRUE(fs::is_empty(outdir)) << args.back();
  }
}

TEST(CliOptimize, OutputIntoAMissingFolderIsAnIOError) {
  const fs::path dir = scratch_dir("optimize-io");
  const CliRun r = run_cli({"optimize", mesh_path("nefertiti.off").string(), "-o",
                            (dir / "missing" / "o.off").string()});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_FALSE(fs::exists(dir / "missing"));
}

}  // namespace
}  // namespace mercator::testing
