// `mercator fit` through the real binary (thesis ch. 4): the surface file and the report agree
// with an independent evaluation of the written control points; meshes, x y z [u v] text, IRLS
// plots and STEP output; every bad input exits 2 with one line and writes nothing.
#include "cli/cli_runner.hpp"
#include "cli/surface_json.hpp"

#include <mercator/spline/bspline.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <random>

namespace mercator::testing {
namespace {

namespace fs = std::filesystem;

double franke(double x, double y) {  // thesis (4.10)
  return 0.75 * std::exp(-(std::pow(9 * x - 2, 2) + std::pow(9 * y - 2, 2)) / 4) +
         0.75 * std::exp(-std::pow(9 * x + 1, 2) / 49 - (9 * y + 1) / 10) +
         0.5 * std::exp(-(std::pow(9 * x - 7, 2) + std::pow(9 * y - 3, 2)) / 4) -
         0.2 * std::exp(-std::pow(9 * x - 4, 2) - std::pow(9 * y - 7, 2));
}

//! n Franke samples as "x y z" (or "x y z u v" with u = x, v = y) lines.
std::vector<Vec3> write_franke(const fs::path& path, int n, bool uv) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> d(0, 1);
  std::ofstream out(path);
  out.precision(17);
  std::vector<Vec3> points;
  for (int i = 0; i < n; ++i) {
    const double x = d(rng), y = d(rng);
    points.emplace_back(x, y, franke(x, y));
    out << x << ' ' << y << ' ' << franke(x, y);
    if (uv) out << ' ' << x << ' ' << y;
    out << '\n';
  }
  return points;
}

TEST(CliFit, HeightFieldToJsonAgreesWithTheReport) {
  const fs::path dir = scratch_dir("fit-json");
  const std::vector<Vec3> points = write_franke(dir / "franke.xyz", 300, false);
  const fs::path out = dir / "s.json", report = dir / "r.json";
  const CliRun r = run_cli({"fit", (dir / "franke.xyz").string(), "-o", out.string(), "--grid",
                            "9x8", "--param", "xy", "--report", report.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto surface = nlohmann::json::parse(slurp(out));
  EXPECT_EQ(surface["degree"], 3);
  EXPECT_EQ(surface["grid"], nlohmann::json({9, 8}));
  const BSplineSurface s = surface_from_json(surface);
  double max_error = 0;
  for (const Vec3& p : points)
    max_error = std::max(max_error, (evaluate(s, p.x(), p.y()) - p).norm());

  const auto j = nlohmann::json::parse(slurp(report));
  EXPECT_NEAR(j["errors"]["max"].get<double>(), max_error, 1e-9);
  for (const char* k : {"rms", "max_relative", "rms_relative"})
    EXPECT_TRUE(j["errors"].contains(k));
  EXPECT_EQ(j["control_points"], 72);
  EXPECT_TRUE(j["smoothing"]["automatic"].get<bool>());
  // No tolerance: mu* divided by 10 until the error levels off; the chosen mu is one tried.
  EXPECT_LE(j["smoothing"]["mu"].get<double>(), j["smoothing"]["mu_star"].get<double>());
  bool chosen_was_tried = false;
  for (const auto& t : j["smoothing"]["tried"]) chosen_was_tried |= t["mu"] == j["smoothing"]["mu"];
  EXPECT_TRUE(chosen_was_tried);
  EXPECT_EQ(j["input"]["points"], 300);
  for (const char* k : {"gaussian", "mean"})
    for (const char* q : {"min", "max", "mean"}) EXPECT_TRUE(j["curvature"][k].contains(q));
  EXPECT_TRUE(j["seconds"].contains("total"));
}

TEST(CliFit, DefaultReportsWhatItChoseAndBeatsLeastSquaresMaxError) {
  // no --norm: l2 at the automatic mu, then Lawson steps; the report names the norm, mu and
  // iterate kept, and --norm l2 --smoothing 0 (plain least squares) has a larger max error
  const fs::path dir = scratch_dir("fit-default");
  write_franke(dir / "franke.xyz", 400, false);
  const fs::path report = dir / "r.json", plain = dir / "p.json";
  CliRun r = run_cli({"fit", (dir / "franke.xyz").string(), "-o", (dir / "s.json").string(),
                      "--grid", "6x6", "--param", "xy", "--report", report.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(j["norm"], "auto");
  EXPECT_EQ(j["chosen"]["norm"], "irls");
  EXPECT_EQ(j["chosen"]["mu"], j["smoothing"]["mu"]);
  const int kept = j["chosen"]["irls_iteration"];
  ASSERT_GE(kept, 1);
  EXPECT_EQ(j["chosen"]["irls_iterations"].get<std::size_t>() + 1, j["irls"].size());
  EXPECT_DOUBLE_EQ(j["irls"][kept]["max"].get<double>(), j["errors"]["max"].get<double>());
  EXPECT_NE(r.err.find("irls at mu"), std::string::npos) << r.err;

  r = run_cli({"fit", (dir / "franke.xyz").string(), "-o", (dir / "l2.json").string(), "--grid",
               "6x6", "--param", "xy", "--norm", "l2", "--smoothing", "0", "--report",
               plain.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto p = nlohmann::json::parse(slurp(plain));
  EXPECT_EQ(p["chosen"]["norm"], "l2");
  EXPECT_EQ(p["chosen"]["mu"], 0.0);
  EXPECT_LT(j["errors"]["max"].get<double>(), p["errors"]["max"].get<double>());
}

TEST(CliFit, ToleranceDrivesTheSmoothingAndZeroInterpolates) {
  const fs::path dir = scratch_dir("fit-tol");
  write_franke(dir / "franke.txt", 60, true);  // x y z u v
  const fs::path report = dir / "r.json";
  CliRun r = run_cli({"fit", (dir / "franke.txt").string(), "-o", (dir / "s.json").string(),
                      "--grid", "10x10", "--tolerance", "0.02", "--report", report.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(slurp(report));
  EXPECT_TRUE(j["tolerance_met"].get<bool>());
  EXPECT_LE(j["errors"]["max"].get<double>(), 0.02);
  ASSERT_GE(j["smoothing"]["tried"].size(), 1u);
  EXPECT_EQ(j["smoothing"]["tried"].back()["mu"], j["smoothing"]["mu"]);

  r = run_cli({"fit", (dir / "franke.txt").string(), "-o", (dir / "i.json").string(), "--grid",
               "10x10", "--tolerance", "0", "--report", report.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(slurp(report));
  EXPECT_TRUE(j["interpolated"].get<bool>());
  EXPECT_LT(j["errors"]["max"].get<double>(), 1e-9);
}

TEST(CliFit, MeshWithIrlsWritesStepAndTheIterationPlot) {
  const fs::path dir = scratch_dir("fit-mesh");
  const fs::path out = dir / "s.step", report = dir / "r.json";
  const CliRun r =
      run_cli({"fit", mesh_path("nefertiti.off").string(), "-o", out.string(), "--grid", "8x8",
               "--norm", "irls:3", "--plots", dir.string(), "--report", report.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(slurp(out).rfind("ISO-10303-21", 0), 0u);
  const auto j = nlohmann::json::parse(slurp(report));
  ASSERT_EQ(j["irls"].size(), 4u);
  double least = INFINITY;
  for (const auto& it : j["irls"]) least = std::min(least, it["max"].get<double>());
  EXPECT_DOUBLE_EQ(j["errors"]["max"].get<double>(), least);  // the best iterate is kept
  EXPECT_LT(least, j["irls"][0]["max"].get<double>());        // below least squares
  EXPECT_EQ(j["input"]["vertices"], 299);
  EXPECT_TRUE(j["equalized"].get<bool>());  // the default for a mesh's parameterization
  const std::string csv = slurp(dir / "irls.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
  EXPECT_GT(fs::file_size(dir / "irls.png"), 1000u);
}

struct BadCase {
  std::vector<std::string> args;
  std::string says;  // a word the message must contain
};

TEST(CliFit, HierarchicalReportsLevelsAndTheGlobalFitAndWritesTheFinestSurface) {
  const fs::path dir = scratch_dir("fit-hierarchical");
  const std::vector<Vec3> points = write_franke(dir / "franke.xyz", 2000, false);
  const fs::path out = dir / "s.json", report = dir / "r.json";
  const CliRun r =
      run_cli({"fit", (dir / "franke.xyz").string(), "-o", out.string(), "--grid", "7x7", "--param",
               "xy", "--tolerance", "0.002", "--hierarchical", "2", "--report", report.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(report));
  const auto& levels = j["hierarchy"]["levels"];
  ASSERT_GE(levels.size(), 2u);
  EXPECT_EQ(levels[0]["lattice"], nlohmann::json({7, 7}));
  EXPECT_EQ(levels[1]["lattice"], nlohmann::json({11, 11}));  // spans halved: 2 (7 - 3) + 3
  int sum = 0;
  for (const auto& l : levels) sum += l["control_points"].get<int>();
  EXPECT_EQ(j["control_points"], sum);
  EXPECT_LT(levels.back()["errors"]["max"].get<double>(), levels[0]["errors"]["max"].get<double>());
  EXPECT_TRUE(j["hierarchy"]["global"].contains("seconds"));
  // the written B-spline is the finest lattice and has the report's error
  const BSplineSurface s = surface_from_json(nlohmann::json::parse(slurp(out)));
  EXPECT_EQ(s.size_u, levels.back()["lattice"][0].get<int>());
  double max_error = 0;
  for (const Vec3& p : points)
    max_error = std::max(max_error, (evaluate(s, p.x(), p.y()) - p).norm());
  EXPECT_NEAR(j["errors"]["max"].get<double>(), max_error, 1e-9);
}

//! The vertices of a plain `OFF` file (header, counts, then x y z lines) as "x y z" lines.
int write_off_vertices(const fs::path& off, const fs::path& xyz) {
  std::ifstream in(off);
  std::string header;
  int vertices = 0, faces = 0, edges = 0;
  in >> header >> vertices >> faces >> edges;
  std::ofstream out(xyz);
  out.precision(17);
  for (int i = 0; i < vertices; ++i) {
    double x = 0, y = 0, z = 0;
    in >> x >> y >> z;
    out << x << ' ' << y << ' ' << z << '\n';
  }
  return vertices;
}

// x y z points without parameters are triangulated (thesis 2.2.2) and fitted like a mesh: the
// triangulation is a disc over every point (Euler: F = 2V - B - 2), and the fit of three_peaks'
// vertices is about as close as the fit of three_peaks.off itself on the same grid.
TEST(CliFit, PointCloudIsTriangulatedAsADiscAndFitsLikeItsMesh) {
  const fs::path dir = scratch_dir("fit-cloud");
  const fs::path off = data_dir() / "meshes" / "three_peaks.off";
  const int points = write_off_vertices(off, dir / "peaks.xyz");
  const CliRun cloud =
      run_cli({"fit", (dir / "peaks.xyz").string(), "-o", (dir / "c.json").string(), "--grid",
               "8x8", "--report", (dir / "rc.json").string()});
  ASSERT_EQ(cloud.exit_code, 0) << cloud.err;
  const CliRun mesh = run_cli({"fit", off.string(), "-o", (dir / "m.json").string(), "--grid",
                               "8x8", "--report", (dir / "rm.json").string()});
  ASSERT_EQ(mesh.exit_code, 0) << mesh.err;
  const nlohmann::json rc = nlohmann::json::parse(slurp(dir / "rc.json"));
  const nlohmann::json rm = nlohmann::json::parse(slurp(dir / "rm.json"));
  const nlohmann::json& t = rc["input"]["triangulated"];
  ASSERT_TRUE(t.is_object()) << rc["input"].dump();
  EXPECT_EQ(t["points_merged"].get<int>(), 0);
  EXPECT_EQ(t["faces"].get<int>(), 2 * points - t["boundary_points"].get<int>() - 2);
  const double cloud_max = rc["errors"]["max"], mesh_max = rm["errors"]["max"];
  EXPECT_LT(cloud_max, 1.5 * mesh_max);
  EXPECT_LT(rc["errors"]["max_relative"].get<double>(), 0.2);
}

TEST(CliFit, BadInputExits2WithOneLineAndNoOutput) {
  const fs::path dir = scratch_dir("fit-bad");
  write_franke(dir / "ok.xyz", 40, false);
  std::ofstream(dir / "empty.xyz").close();
  std::ofstream(dir / "nan.xyz") << "0 0 0\n1 0 nan\n0 1 1\n";
  {
    std::ofstream few(dir / "few.xyz");
    for (int i = 0; i < 10; ++i) few << i << ' ' << i * i % 7 << " 1\n";
  }
  {
    std::ofstream line(dir / "line.xyz");
    for (int i = 0; i < 40; ++i) line << i << " 2 " << i % 3 << '\n';
  }
  std::ofstream(dir / "mixed.xyz") << "0 0 0\n1 0 0 1 1\n";
  {
    std::ofstream sphere(dir / "sphere.xyz");  // 400 Fibonacci points of the unit sphere
    sphere.precision(17);
    for (int i = 0; i < 400; ++i) {
      const double z = 1 - 2 * (i + 0.5) / 400, r = std::sqrt(1 - z * z), t = 2.39996323 * i;
      sphere << r * std::cos(t) << ' ' << r * std::sin(t) << ' ' << z << '\n';
    }
  }
  const std::string ok = (dir / "ok.xyz").string();
  const std::string out = (dir / "out.json").string();
  const std::vector<BadCase> cases = {
      {{"fit", (dir / "missing.xyz").string(), "-o", out, "--grid", "6x6", "--param", "xy"},
       "missing"},
      {{"fit", (dir / "empty.xyz").string(), "-o", out, "--grid", "6x6", "--param", "xy"},
       "no points"},
      {{"fit", (dir / "nan.xyz").string(), "-o", out, "--grid", "6x6", "--param", "xy"}, "NaN"},
      {{"fit", (dir / "few.xyz").string(), "-o", out, "--grid", "6x6", "--param", "xy"}, "16"},
      {{"fit", (dir / "line.xyz").string(), "-o", out, "--grid", "6x6", "--param", "xy"},
       "degenerate"},
      {{"fit", (dir / "mixed.xyz").string(), "-o", out, "--grid", "6x6", "--param", "xy"},
       "columns"},
      {{"fit", (dir / "sphere.xyz").string(), "-o", out, "--grid", "6x6"}, "closed surface"},
      {{"fit", ok, "-o", (dir / "out.stl").string(), "--grid", "6x6", "--param", "xy"}, ".stl"},
      {{"fit", ok, "-o", out, "--grid", "3x6", "--param", "xy"}, "--grid"},
      {{"fit", ok, "-o", out, "--grid", "six", "--param", "xy"}, "--grid"},
      {{"fit", ok, "-o", out, "--param", "xy"}, "--grid"},
      {{"fit", ok, "-o", out, "--grid", "6x6", "--param", "xy", "--norm", "l3"}, "--norm"},
      {{"fit", ok, "-o", out, "--grid", "6x6", "--param", "xy", "--norm", "irls:0"}, "irls"},
      {{"fit", ok, "-o", out, "--grid", "6x6", "--param", "xy", "--functional", "order3:1,2"},
       "--functional"},
      {{"fit", ok, "-o", out, "--grid", "6x6", "--param", "xy", "--smoothing", "-1"},
       "--smoothing"},
      {{"fit", ok, "-o", out, "--grid", "6x6", "--param", "xy", "--tolerance", "-1"},
       "--tolerance"},
      {{"fit", ok, "-o", out, "--grid", "6x6", "--param", "bogus"}, "--param"},
      {{"fit", ok, "-o", out, "--grid", "6x6", "--param", "xy", "--equalize", "maybe"},
       "--equalize"},
      {{"fit", ok, "-o", out, "--grid", "6x6", "--param", "xy", "--trim"}, "--trim"},
      {{"fit", ok, "-o", out, "--grid", "6x6", "--param", "xy", "--hierarchical", "9"},
       "--hierarchical"},
      {{"fit", ok, "-o", out, "--grid", "6x6", "--param", "xy", "--hierarchical", "2", "--norm",
        "linf"},
       "--hierarchical"},
      {{"fit", ok, "-o", out, "--grid", "6x6", "--param", "xy", "--hierarchical", "2",
        "--tolerance", "0"},
       "--hierarchical"},
      {{"fit", mesh_path("sphere966.off").string(), "-o", out, "--grid", "6x6"}, "sphere966"},
  };
  for (const BadCase& c : cases) {
    const CliRun r = run_cli(c.args);
    const std::string what = c.args[1] + " " + (c.args.size() > 6 ? c.args[6] : "");
    EXPECT_EQ(r.exit_code, 2) << what << "\n" << r.err;
    ASSERT_EQ(r.err_lines().size(), 1u) << what << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("mercator: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << what << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << what;
    EXPECT_FALSE(fs::exists(dir / "out.stl")) << what;
  }
}

}  // namespace
}  // namespace mercator::testing
