// `mercator param` and `mercator metrics` through the real binary: outputs, report fields
// (DESIGN.md), non-bijective maps reported as such, wrong topology and bad options rejected
// without output.
#include "cli/cli_runner.hpp"

#include <mercator/io/mesh_io.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>

namespace mercator::testing {
namespace {

namespace fs = std::filesystem;

bool folder_is_empty(const fs::path& dir) {
  return fs::is_empty(dir);
}

TEST(CliParam, WritesTexturedObjAndAReportWithEveryDesignField) {
  const fs::path dir = scratch_dir("param-ok");
  const fs::path out = dir / "uv.obj", report = dir / "r.json", layout = dir / "layout.png";
  const CliRun r = run_cli({"param", mesh_path("nefertiti.off").string(), "-o", out.string(),
                            "--report", report.string(), "--layout", layout.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "uv.mtl"));
  EXPECT_TRUE(fs::exists(dir / "uv-checker.png"));
  EXPECT_GT(fs::file_size(layout), 1000u);
  EXPECT_NE(slurp(out).find("mtllib uv.mtl"), std::string::npos);

  const ReadMeshResult back = read_mesh(out);
  ASSERT_EQ(back.uv.size(), back.mesh.number_of_vertices());
  EXPECT_EQ(back.mesh.number_of_vertices(), 299u);
  double lo = 1.0, hi = 0.0;  // the circle fitted into [0,1]^2 (--uv-raw keeps it as computed)
  for (const Vec2& p : back.uv) lo = std::min(lo, p.minCoeff()), hi = std::max(hi, p.maxCoeff());
  EXPECT_EQ(lo, 0.0);
  EXPECT_NEAR(hi, 1.0, 1e-12);

  const auto j = nlohmann::json::parse(slurp(report));
  for (const char* k : {"vertices", "faces", "boundary_loops", "genus", "components"})
    EXPECT_TRUE(j["input"].contains(k)) << k;
  EXPECT_EQ(j["method"], "shape-preserving");
  EXPECT_EQ(j["boundary"], "circle");
  EXPECT_EQ(j["solver"], "direct");
  for (const char* k : {"total", "solve", "io"}) EXPECT_TRUE(j["seconds"].contains(k)) << k;
  for (const char* k : {"iterations", "residual", "converged"})
    EXPECT_TRUE(j["solver_stats"].contains(k)) << k;
  for (const char* k :
       {"flipped_triangles", "bijective", "mips_energy", "mips_energy_per_face", "dirichlet_energy",
        "stretch_l2", "stretch_linf", "angle_distortion", "area_distortion"})
    EXPECT_TRUE(j["metrics"].contains(k)) << k;
  EXPECT_TRUE(j["metrics"]["bijective"].get<bool>());  // Thm. 1.6: convex weights, circle
  EXPECT_EQ(j["metrics"]["flipped_triangles"], 0);
  EXPECT_TRUE(j["solver_stats"]["converged"].get<bool>());
}

TEST(CliParam, MetricsOfTheWrittenFileEqualTheParamReport) {
  const fs::path dir = scratch_dir("param-metrics");
  const fs::path out = dir / "uv.obj";
  const CliRun p = run_cli({"param", mesh_path("nefertiti.off").string(), "-o", out.string(),
                            "--method", "mean-value", "--boundary", "square", "--json"});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const CliRun m = run_cli({"metrics", out.string(), "--json", "--histograms", dir.string()});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const auto pj = nlohmann::json::parse(p.out)["metrics"];
  const auto mj = nlohmann::json::parse(m.out)["metrics"];
  EXPECT_EQ(pj["flipped_triangles"], mj["flipped_triangles"]);
  EXPECT_NEAR(pj["mips_energy"].get<double>(), mj["mips_energy"].get<double>(),
              1e-9 * pj["mips_energy"].get<double>());
  EXPECT_TRUE(fs::exists(dir / "relative-size.png"));
  EXPECT_TRUE(fs::exists(dir / "shape-deformation.png"));
}

TEST(CliParam, HarmonicFlipOfFigure111IsReportedNotBijective) {
  // Thesis Fig. 1.11: the harmonic map of this 5-vertex mesh flips one triangle.
  const fs::path dir = scratch_dir("param-flip");
  const fs::path mesh = dir / "fig111.off", out = dir / "uv.obj";
  std::ofstream(mesh) << "OFF\n5 4 0\n2 0 1\n-1 -1 0\n1 -1 0\n1 1 0\n-1 1 0\n"
                         "3 0 1 2\n3 0 2 3\n3 0 3 4\n3 0 4 1\n";
  const CliRun r = run_cli({"param", mesh.string(), "-o", out.string(), "--method", "harmonic",
                            "--boundary", "project", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("not bijective"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["metrics"]["bijective"].get<bool>());
  EXPECT_EQ(j["metrics"]["flipped_triangles"], 1);
  const CliRun sp = run_cli({"param", mesh.string(), "-o", out.string(), "--method",
                             "shape-preserving", "--boundary", "project", "--json"});
  ASSERT_EQ(sp.exit_code, 0) << sp.err;
  EXPECT_TRUE(nlohmann::json::parse(sp.out)["metrics"]["bijective"].get<bool>());
}

TEST(CliParam, IterativeSolverWritesConvergenceCsvAndPlot) {
  const fs::path dir = scratch_dir("param-conv");
  const fs::path csv = dir / "conv.csv";
  const CliRun r = run_cli({"param", mesh_path("nefertiti.off").string(), "-o",
                            (dir / "uv.ply").string(), "--method", "chord", "--solver", "pcg",
                            "--convergence", csv.string(), "--tolerance", "1e-12", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "iteration,residual,error");
  int rows = 0;
  double first_error = 0, last_error = 1;
  for (std::string line; std::getline(in, line); ++rows) {
    const double err = std::stod(line.substr(line.rfind(',') + 1));
    if (rows == 0) first_error = err;
    last_error = err;
  }
  EXPECT_GT(rows, 5);
  EXPECT_DOUBLE_EQ(first_error, 1.0);  // e(0)/e(0)
  EXPECT_LT(last_error, 1e-8);
  EXPECT_TRUE(fs::exists(dir / "conv.png"));
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["solver_stats"]["iterations"].get<int>() + 1, rows);
}

TEST(CliParam, ClosedMeshIsRejectedWithWhatItIsAndWhatToDo) {
  const fs::path dir = scratch_dir("param-closed");
  const CliRun r = run_cli({"param", mesh_path("sphere966.off").string(), "-o",
                            (dir / "uv.obj").string(), "--report", (dir / "r.json").string()});
  EXPECT_EQ(r.exit_code, 2);
  ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
  EXPECT_NE(r.err.find("not a disc"), std::string::npos);
  EXPECT_NE(r.err.find("0 boundary loops"), std::string::npos);
  EXPECT_NE(r.err.find("atlas"), std::string::npos);
  EXPECT_TRUE(folder_is_empty(dir));
}

TEST(CliParam, BadOptionsAreUsageErrorsAndWriteNothing) {
  const fs::path dir = scratch_dir("param-bad");
  const std::string mesh = mesh_path("nefertiti.off").string();
  const std::string out = (dir / "uv.obj").string();
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"param", mesh, "-o", out, "--method", "conformal-ish"},
           {"param", mesh, "-o", out, "--boundary", "triangle"},
           {"param", mesh, "-o", out, "--solver", "magic"},
           {"param", mesh, "-o", out, "--solver", "sor", "--omega", "2.5"},
           {"param", mesh, "-o", out, "--convergence", (dir / "c.csv").string()},
           {"param", mesh, "-o", out, "--boundary", "square", "--corners", "1,2,3"},
           {"param", mesh, "-o", out, "--boundary", "square", "--corners", "0,1,2,100000"},
           {"param", mesh, "-o", (dir / "uv.xyz").string()},
           {"param", mesh, "-o", out, "--layout", (dir / "l.bmp").string()},
           {"param", mesh}}) {
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args.back() << ": " << r.err;
    EXPECT_EQ(r.err_lines().size(), 1u) << r.err;
    EXPECT_TRUE(folder_is_empty(dir)) << args.back();
  }
}

TEST(CliParam, OutputIntoAMissingFolderIsAnIOError) {
  const fs::path dir = scratch_dir("param-io");
  const CliRun r = run_cli(
      {"param", mesh_path("nefertiti.off").string(), "-o", (dir / "missing" / "uv.obj").string()});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_FALSE(fs::exists(dir / "missing"));
}

TEST(CliMetrics, MeshWithoutUvIsBadInput) {
  const CliRun r = run_cli({"metrics", mesh_path("nefertiti.off").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no texture coordinates"), std::string::npos);
}

TEST(CliSubdivide, QuadruplesTheFaces) {
  const fs::path dir = scratch_dir("subdivide");
  const fs::path out = dir / "big.off";
  const CliRun r = run_cli(
      {"subdivide", mesh_path("nefertiti.off").string(), "-o", out.string(), "--levels", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_mesh(out).mesh.number_of_faces(), 16u * 562u);
}

}  // namespace
}  // namespace mercator::testing

namespace mercator::testing {
namespace {

TEST(CliParamMips, LowersTheEnergyWithoutFlipsAndTracesIt) {
  const std::filesystem::path dir = scratch_dir("param-mips");
  const std::filesystem::path trace = dir / "energy.csv";
  const CliRun r = run_cli({"param", mesh_path("nefertiti.off").string(), "-o",
                            (dir / "uv.obj").string(), "--method", "mips", "--energy-trace",
                            trace.string(), "--interior", "harmonic", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& m = j["mips"];
  EXPECT_LT(m["final_energy"].get<double>(), m["initial_energy"].get<double>());
  // The MIPS minimum lies below the harmonic interior on the same boundary (thesis Fig. 1.32).
  EXPECT_LE(m["final_energy"].get<double>(), m["harmonic_interior_energy"].get<double>());
  EXPECT_GT(m["levels"].get<int>(), 1);  // hierarchical by default
  EXPECT_EQ(m["anderson"].get<int>(), 10);
  EXPECT_GT(m["accelerated_sweeps"].get<int>(), 0);
  std::ifstream in(trace);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "sweep,energy");
  double previous = 1e300;
  int rows = 0;
  for (; std::getline(in, line); ++rows) {
    const double e = std::stod(line.substr(line.find(',') + 1));
    EXPECT_LE(e, previous * (1 + 1e-12)) << "E_M increased at row " << rows;
    previous = e;
  }
  EXPECT_GT(rows, 1);
  EXPECT_TRUE(std::filesystem::exists(dir / "energy.png"));
}

// three_peaks.off has negative cotangent weights: its harmonic interior on the MIPS boundary
// flips triangles. The report says so, and the warning names the option to drop.
TEST(CliParamMips, FlippingHarmonicInteriorIsReportedWithItsFix) {
  const std::filesystem::path dir = scratch_dir("param-mips-interior");
  const CliRun r =
      run_cli({"param", mesh_path("three_peaks.off").string(), "-o", (dir / "uv.obj").string(),
               "--method", "mips", "--interior", "harmonic", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["metrics"]["bijective"].get<bool>());
  EXPECT_GT(j["metrics"]["flipped_triangles"].get<int>(), 0);
  EXPECT_NE(r.err.find("not bijective"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("drop --interior harmonic"), std::string::npos) << r.err;
}

// The default is the fastest good method: Newton on the input mesh of the hierarchy, which ends
// no higher than the thesis's local sweeps there (--finest-sweeps).
TEST(CliParamMips, DefaultNewtonOnTheFinestLevelEndsNoHigherThanSweeps) {
  const std::filesystem::path dir = scratch_dir("param-mips-default");
  const std::string mesh = mesh_path("nefertiti.off").string();
  const CliRun by_default =
      run_cli({"param", mesh, "-o", (dir / "a.obj").string(), "--method", "mips", "--json"});
  const CliRun sweeps = run_cli({"param", mesh, "-o", (dir / "b.obj").string(), "--method", "mips",
                                 "--finest-sweeps", "--json"});
  ASSERT_EQ(by_default.exit_code, 0) << by_default.err;
  ASSERT_EQ(sweeps.exit_code, 0) << sweeps.err;
  const auto a = nlohmann::json::parse(by_default.out)["mips"];
  const auto b = nlohmann::json::parse(sweeps.out)["mips"];
  EXPECT_TRUE(a["finest_newton"].get<bool>());
  EXPECT_FALSE(b["finest_newton"].get<bool>());
  EXPECT_LE(a["final_energy"].get<double>(), b["final_energy"].get<double>() * (1 + 1e-6));
  const CliRun both = run_cli({"param", mesh, "-o", (dir / "c.obj").string(), "--method", "mips",
                               "--finest-newton", "--finest-sweeps"});
  EXPECT_EQ(both.exit_code, 2) << both.err;
  const CliRun local = run_cli({"param", mesh, "-o", (dir / "c.obj").string(), "--method", "mips",
                                "--optimizer", "local", "--finest-sweeps"});
  EXPECT_EQ(local.exit_code, 2) << local.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "c.obj"));
}

TEST(CliParamMips, MipsOnlyOptionsNeedMips) {
  const std::filesystem::path dir = scratch_dir("param-mips-bad");
  const std::string mesh = mesh_path("nefertiti.off").string();
  const std::string out = (dir / "uv.obj").string();
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"param", mesh, "-o", out, "--energy-trace", (dir / "e.csv").string()},
           {"param", mesh, "-o", out, "--method", "mips", "--interior", "chord"},
           {"param", mesh, "-o", out, "--method", "mips", "--optimizer", "annealing"},
           {"param", mesh, "-o", out, "--method", "mips", "--anderson", "-1"}}) {
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args.back() << ": " << r.err;
    EXPECT_TRUE(std::filesystem::is_empty(dir)) << args.back();
  }
}

}  // namespace
}  // namespace mercator::testing
