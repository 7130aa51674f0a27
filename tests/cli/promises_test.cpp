// Issue 18: the CLI keeps its promises on every input. Each test runs the real binary (under a
// time limit) and asserts the exit code, the one-line message, that a failed run leaves no new
// file and that the input is byte for byte unchanged.
#include "cli/cli_runner.hpp"

#include <mercator/io/mesh_io.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace mercator::testing {
namespace {

namespace fs = std::filesystem;

struct TimedRun : CliRun {
  double seconds = 0.0;
};

//! Runs `mercator args...` in `cwd`, killed after `limit_s` seconds (exit code 137 then).
TimedRun run_in(const fs::path& cwd, const std::vector<std::string>& args, int limit_s = 120) {
  const fs::path out = cwd / ".stdout", err = cwd / ".stderr";
  std::vector<std::string> words{"timeout", "-s", "KILL", std::to_string(limit_s),
                                 cli_path().string()};
  words.insert(words.end(), args.begin(), args.end());
  const std::string cmd = shell_line(cwd, words, out, err);
  const auto t0 = std::chrono::steady_clock::now();
  const int status = std::system(cmd.c_str());
  TimedRun run;
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = slurp(out);
  run.err = slurp(err);
  fs::remove(out);
  fs::remove(err);
  return run;
}

//! The files of a folder (names), without the runner's captures.
std::set<std::string> files_in(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name != ".stdout" && name != ".stderr") names.insert(name);
  }
  return names;
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

//! A planar n x n grid disc in the unit square (z = 0), as OFF.
std::string planar_grid(int n) {
  std::ostringstream off;
  off << "OFF\n" << (n + 1) * (n + 1) << ' ' << 2 * n * n << " 0\n";
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) off << double(i) / n << ' ' << double(j) / n << " 0\n";
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
      off << "3 " << a << ' ' << b << ' ' << c << "\n3 " << a << ' ' << c << ' ' << d << '\n';
    }
  return off.str();
}

//! A 4 x 4 grid (5 x 5 vertices, the unit square scaled to 4) with two ear triangles glued onto
//! every side: the apex of each ear is a boundary vertex of one face, and its base is an edge
//! between two boundary vertices on one side of the square. Four corners cannot sit on all
//! eight apexes, so some chord always lies on a straight side (thesis Cor. 1.3).
std::string eared_grid() {
  std::vector<std::array<double, 2>> v;
  std::vector<std::array<int, 3>> f;
  const int n = 4;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) v.push_back({double(i), double(j)});
  auto id = [](int i, int j) { return j * 5 + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      f.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      f.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  // Ears over the grid edges 0-1 and 2-3 of each side, apex 0.3 outside; face (a, apex, b) is
  // counter-clockwise.
  auto ear = [&](int a, int b, double x, double y) {
    v.push_back({x, y});
    f.push_back({a, static_cast<int>(v.size()) - 1, b});
  };
  for (int i : {0, 2}) {
    ear(id(i, 0), id(i + 1, 0), i + 0.5, -0.3);  // bottom
    ear(id(4, i), id(4, i + 1), 4.3, i + 0.5);   // right
    ear(id(i + 1, 4), id(i, 4), i + 0.5, 4.3);   // top
    ear(id(0, i + 1), id(0, i), -0.3, i + 0.5);  // left
  }
  std::ostringstream off;
  off << "OFF\n" << v.size() << ' ' << f.size() << " 0\n";
  for (const auto& p : v) off << p[0] << ' ' << p[1] << " 0\n";
  for (const auto& t : f) off << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  return off.str();
}

//! One line on stderr that starts with "mercator: error: ".
void expect_one_error_line(const CliRun& r) {
  const auto lines = r.err_lines();
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_EQ(lines[0].rfind("mercator: error: ", 0), 0u) << r.err;
}

// ---- 1: drawing nearly constant values ends (in bounded time)

TEST(CliPromises, LayoutOfAnIsometricMapIsDrawnInBoundedTime) {
  const fs::path dir = scratch_dir("promise-layout");
  write_text(dir / "grid.off", planar_grid(12));
  // project + shape-preserving reproduces the planar grid (Thm. 1.7): E_M = 2 up to rounding.
  const TimedRun r = run_in(dir,
                            {"param", "grid.off", "-o", "p.obj", "--boundary", "project",
                             "--layout", "layout.png", "--json"},
                            60);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_LT(r.seconds, 30.0);
  EXPECT_GT(fs::file_size(dir / "layout.png"), 1000u);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["metrics"]["mips_energy_per_face"].get<double>(), 2.0, 1e-9);
  // The metrics command draws the same layout from the written file.
  const TimedRun m = run_in(dir, {"metrics", "p.obj", "--layout", "m.svg"}, 60);
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_TRUE(fs::exists(dir / "m.svg"));
}

// ---- 2 + 3: square and rectangle maps of a disc with ears on its sides are bijective

TEST(CliPromises, SquareMapsOfADiscWithEarsOnItsSidesFlipNothing) {
  const fs::path dir = scratch_dir("promise-ears");
  write_text(dir / "ears.off", eared_grid());
  const std::string input = slurp(dir / "ears.off");
  for (const char* boundary : {"square", "rectangle"})
    for (const char* rule : {"angle", "distance"})
      for (const char* method :
           {"uniform", "centripetal", "chord", "shape-preserving", "mean-value"}) {
        const std::string what = std::string(method) + " / " + boundary + " / " + rule;
        const TimedRun r =
            run_in(dir, {"param", "ears.off", "-o", "uv.obj", "--method", method, "--boundary",
                         boundary, "--corner-rule", rule, "--report", "r.json"});
        ASSERT_EQ(r.exit_code, 0) << what << ": " << r.err;
        const auto j = nlohmann::json::parse(slurp(dir / "r.json"));
        EXPECT_EQ(j["metrics"]["flipped_triangles"], 0) << what;
        EXPECT_TRUE(j["metrics"]["bijective"].get<bool>()) << what;
        EXPECT_EQ(j["corners"].size(), 4u) << what;
        EXPECT_EQ(j["corner_rule"], rule) << what;
        EXPECT_GT(j["split_edges"].get<int>(), 0) << what;
        // The split is said on stderr and in the report.
        ASSERT_FALSE(j["warnings"].empty()) << what;
        EXPECT_NE(r.err.find("split"), std::string::npos) << what;
        // The written map: every triangle has positive area (an independent check).
        const ReadMeshResult back = read_mesh(dir / "uv.obj");
        ASSERT_EQ(back.uv.size(), back.mesh.number_of_vertices());
        EXPECT_EQ(back.mesh.number_of_vertices(),
                  j["input"]["vertices"].get<std::size_t>() + j["split_edges"].get<std::size_t>());
        for (const Face f : back.mesh.faces()) {
          const Halfedge h = back.mesh.halfedge(f);
          const Vec2 a = back.uv[back.mesh.source(h).idx()], b = back.uv[back.mesh.target(h).idx()],
                     c = back.uv[back.mesh.target(back.mesh.next(h)).idx()];
          const double area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
          EXPECT_GT(area, 1e-12) << what << ": face " << f.idx();
        }
      }
  EXPECT_EQ(slurp(dir / "ears.off"), input);
}

TEST(CliPromises, MipsStartsFromTheSquareMapOfADiscWithEars) {
  const fs::path dir = scratch_dir("promise-mips-square");
  write_text(dir / "ears.off", eared_grid());
  const TimedRun r = run_in(dir, {"param", "ears.off", "-o", "uv.obj", "--method", "mips",
                                  "--boundary", "square", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("optimize_mips"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["metrics"]["bijective"].get<bool>());
  EXPECT_LE(j["mips"]["final_energy"].get<double>(), j["mips"]["initial_energy"].get<double>());
}

TEST(CliPromises, MipsFromAFlippedStartIsAFailureWithACliFix) {
  // Thesis Fig. 1.11: the harmonic map of this mesh flips a triangle.
  const fs::path dir = scratch_dir("promise-mips-flipped");
  write_text(dir / "fig111.off",
             "OFF\n5 4 0\n2 0 1\n-1 -1 0\n1 -1 0\n1 1 0\n-1 1 0\n"
             "3 0 1 2\n3 0 2 3\n3 0 3 4\n3 0 4 1\n");
  const TimedRun r = run_in(dir, {"param", "fig111.off", "-o", "uv.obj", "--method", "mips",
                                  "--init", "harmonic", "--boundary", "project"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  expect_one_error_line(r);
  EXPECT_NE(r.err.find("--init"), std::string::npos) << r.err;
  for (const char* internal : {"optimize_mips", "parameterize_linear", "initial_uv"})
    EXPECT_EQ(r.err.find(internal), std::string::npos) << r.err;
  EXPECT_EQ(files_in(dir), std::set<std::string>{"fig111.off"});
}

// ---- 4: a diverged or unconverged solve is a failure, with the right knob

TEST(CliPromises, DivergedSorIsAFailureThatNamesOmegaAndWritesNothing) {
  const fs::path dir = scratch_dir("promise-sor");
  const TimedRun r =
      run_in(dir, {"param", mesh_path("nefertiti.off").string(), "-o", "uv.obj", "--method",
                   "mean-value", "--solver", "sor", "--omega", "1.99", "--max-iterations", "200",
                   "--report", "r.json", "--layout", "l.png"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  expect_one_error_line(r);
  EXPECT_NE(r.err.find("--omega"), std::string::npos) << r.err;
  EXPECT_TRUE(files_in(dir).empty()) << r.err;
}

TEST(CliPromises, UnconvergedGaussSeidelPrintsItsRealResidualAndCanBeKept) {
  const fs::path dir = scratch_dir("promise-gs");
  const std::vector<std::string> base = {"param",
                                         mesh_path("nefertiti.off").string(),
                                         "-o",
                                         "uv.ply",
                                         "--solver",
                                         "gauss-seidel",
                                         "--max-iterations",
                                         "3"};
  const TimedRun r = run_in(dir, base);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  expect_one_error_line(r);
  EXPECT_EQ(r.err.find("0.000000"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--max-iterations"), std::string::npos) << r.err;
  EXPECT_TRUE(files_in(dir).empty());

  std::vector<std::string> keep = base;
  keep.insert(keep.end(), {"--keep-unconverged", "--report", "r.json"});
  const TimedRun k = run_in(dir, keep);
  ASSERT_EQ(k.exit_code, 0) << k.err;
  const auto j = nlohmann::json::parse(slurp(dir / "r.json"));
  EXPECT_FALSE(j["solver_stats"]["converged"].get<bool>());
  const double residual = j["solver_stats"]["residual"].get<double>();
  ASSERT_GT(residual, 1e-6);
  bool named = false;
  for (const auto& w : j["warnings"])
    named = named || w.get<std::string>().find("did not converge") != std::string::npos;
  EXPECT_TRUE(named) << j["warnings"].dump();
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", residual);
  EXPECT_NE(k.err.find(text), std::string::npos) << k.err;
}

// ---- 5: no output over an input or over another output

TEST(CliPromises, OutputsThatAreTheInputOrEachOtherAreRefused) {
  const fs::path dir = scratch_dir("promise-clobber");
  fs::copy_file(mesh_path("nefertiti.off"), dir / "in.off");
  fs::copy_file(mesh_path("eight.off"), dir / "X.off");
  const std::string input = slurp(dir / "in.off"), closed = slurp(dir / "X.off");
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"param", "in.off", "-o", "in.off"},
           {"param", "in.off", "-o", "./in.off"},
           {"param", "./in.off", "-o", dir.string() + "/in.off"},
           {"subdivide", "in.off", "-o", "./in.off"},
           {"atlas", "X.off", "-o", "a.obj", "--base-out", "X.off"},
           {"atlas", "X.off", "-o", "a.obj", "--map", "r.json", "--report", "./r.json"},
           {"atlas", "X.off", "-o", "a.obj", "--layout", "a-checker.png"},
           {"param", "in.off", "-o", "uv.obj", "--layout", "uv-checker.png"},
           {"param", "in.off", "-o", "uv.obj", "--solver", "pcg", "--method", "chord",
            "--convergence", "c.csv", "--layout", "c.png"},
           {"metrics", "in.off", "--histograms", ".", "--layout", "./relative-size.png"}}) {
    const TimedRun r = run_in(dir, args);
    EXPECT_EQ(r.exit_code, 2) << args[0] << " " << args.back() << ": " << r.err;
    expect_one_error_line(r);
    EXPECT_EQ(files_in(dir), (std::set<std::string>{"in.off", "X.off"})) << args.back();
  }
  EXPECT_EQ(slurp(dir / "in.off"), input);
  EXPECT_EQ(slurp(dir / "X.off"), closed);
}

// ---- 6 + 10: every output location is checked before any work

TEST(CliPromises, AMissingOutputFolderFailsBeforeAnythingIsWritten) {
  const fs::path dir = scratch_dir("promise-partial");
  fs::create_directory(dir / "o");
  const std::string mesh = mesh_path("nefertiti.off").string();
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"param", mesh, "-o", "o/a.obj", "--report", "nodir/r.json"},
           {"param", mesh, "-o", "o/a.obj", "--layout", "nodir/l.png"},
           {"param", mesh, "-o", "o/a.obj", "--method", "mips", "--energy-trace", "nodir/e.csv"},
           {"atlas", mesh_path("eight.off").string(), "-o", "o/a.obj", "--map", "nodir/m.json"},
           {"subdivide", mesh, "-o", "nodir/s.off"},
           {"metrics", mesh, "--histograms", "nodir"}}) {
    const TimedRun r = run_in(dir, args);
    EXPECT_EQ(r.exit_code, 3) << args.back() << ": " << r.err;
    expect_one_error_line(r);
    EXPECT_TRUE(fs::is_empty(dir / "o")) << args.back();
    EXPECT_EQ(files_in(dir), std::set<std::string>{"o"}) << args.back();
  }
}

// ---- 7 + 8: out-of-range options refused with the option's name, ignored ones warned about

TEST(CliPromises, OutOfRangeOptionsAreRefusedNamingTheOption) {
  const fs::path dir = scratch_dir("promise-options");
  const std::string mesh = mesh_path("nefertiti.off").string();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--solver", "sor", "--max-iterations", "0"}, "--max-iterations"},
      {{"--solver", "sor", "--tolerance", "2"}, "--tolerance"},
      {{"--solver", "pcg", "--tolerance", "nan"}, "--tolerance"},
      {{"--method", "mips", "--tolerance", "nan"}, "--tolerance"},
      {{"--method", "mips", "--seed", "-1"}, "--seed"},
      {{"--method", "mips", "--max-sweeps", "-1"}, "--max-sweeps"},
      {{"--solver", "sor", "--omega", "3"}, "--omega"}};
  for (const auto& [options, option] : cases) {
    std::vector<std::string> args = {"param", mesh, "-o", "uv.obj"};
    args.insert(args.end(), options.begin(), options.end());
    const TimedRun r = run_in(dir, args);
    EXPECT_EQ(r.exit_code, 2) << option << ": " << r.err;
    expect_one_error_line(r);
    EXPECT_NE(r.err.find(option), std::string::npos) << r.err;
    for (const char* internal : {"optimize_mips", "solve_linear", "newton_iterations"})
      EXPECT_EQ(r.err.find(internal), std::string::npos) << r.err;
    EXPECT_TRUE(files_in(dir).empty()) << option;
  }
  const TimedRun atlas =
      run_in(dir, {"atlas", mesh_path("eight.off").string(), "-o", "a.obj", "--base-faces", "1"});
  EXPECT_EQ(atlas.exit_code, 2) << atlas.err;
  expect_one_error_line(atlas);
  EXPECT_NE(atlas.err.find("--base-faces"), std::string::npos) << atlas.err;
  for (const char* internal : {"simplify_to_base_mesh", "target_faces"})
    EXPECT_EQ(atlas.err.find(internal), std::string::npos) << atlas.err;
  const TimedRun seed =
      run_in(dir, {"atlas", mesh_path("eight.off").string(), "-o", "a.obj", "--seed", "-1"});
  EXPECT_EQ(seed.exit_code, 2) << seed.err;
  EXPECT_NE(seed.err.find("--seed"), std::string::npos) << seed.err;
  EXPECT_TRUE(files_in(dir).empty());
}

TEST(CliPromises, OptionsTheMethodIgnoresAreWarnedAboutInStderrAndReport) {
  const fs::path dir = scratch_dir("promise-ignored");
  const TimedRun r = run_in(dir, {"param", mesh_path("nefertiti.off").string(), "-o", "uv.obj",
                                  "--omega", "1.5", "--optimizer", "local", "--seed", "3",
                                  "--corner-rule", "distance", "--report", "r.json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(dir / "r.json"));
  for (const char* option : {"--omega", "--optimizer", "--seed", "--corner-rule"}) {
    EXPECT_NE(r.err.find(std::string(option) + " is ignored"), std::string::npos) << r.err;
    bool in_report = false;
    for (const auto& w : j["warnings"])
      in_report = in_report || w.get<std::string>().rfind(option, 0) == 0;
    EXPECT_TRUE(in_report) << option << ": " << j["warnings"].dump();
  }
}

// ---- 9: the report's warnings are the ones printed

TEST(CliPromises, ReportsCarryTheWarningsPrinted) {
  const fs::path dir = scratch_dir("promise-warnings");
  write_text(dir / "fig111.off",
             "OFF\n5 4 0\n2 0 1\n-1 -1 0\n1 -1 0\n1 1 0\n-1 1 0\n"
             "3 0 1 2\n3 0 2 3\n3 0 3 4\n3 0 4 1\n");
  const TimedRun p = run_in(dir, {"param", "fig111.off", "-o", "uv.obj", "--method", "harmonic",
                                  "--boundary", "project", "--report", "p.json"});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const auto pj = nlohmann::json::parse(slurp(dir / "p.json"));
  ASSERT_FALSE(pj["warnings"].empty());
  bool flips = false;
  for (const auto& w : pj["warnings"]) {
    const std::string text = w.get<std::string>();
    EXPECT_NE(p.err.find("mercator: warning: " + text), std::string::npos) << text;
    // The advice is not what was just run: harmonic -> convex weights.
    flips = flips || (text.find("not bijective") != std::string::npos &&
                      text.find("convex weights") != std::string::npos);
  }
  EXPECT_TRUE(flips) << pj["warnings"].dump();
  const TimedRun m = run_in(dir, {"metrics", "uv.obj", "--report", "m.json"});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const auto mj = nlohmann::json::parse(slurp(dir / "m.json"));
  ASSERT_EQ(mj["warnings"].size(), 1u) << mj.dump();
  EXPECT_NE(mj["warnings"][0].get<std::string>().find("not bijective"), std::string::npos);
}

// ---- 11: a point cloud's advice names only what exists

TEST(CliPromises, InfoOnAPointCloudNamesNoLibraryFunction) {
  const fs::path dir = scratch_dir("promise-cloud");
  write_text(dir / "cloud.off", "OFF\n4 0 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n");
  const TimedRun r = run_in(dir, {"info", "cloud.off"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_error_line(r);
  EXPECT_NE(r.err.find("point cloud"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("read_point_cloud"), std::string::npos) << r.err;
  // `mercator triangulate` is named only when it runs.
  const TimedRun t = run_in(dir, {"triangulate", "--help"});
  if (r.err.find("mercator triangulate") != std::string::npos) {
    EXPECT_EQ(t.out.find("not available"), std::string::npos) << t.out;
  }
}

// ---- 12: subdivide estimates its output before it runs

TEST(CliPromises, SubdivisionBeyondMemoryIsRefusedWithTheEstimate) {
  const fs::path dir = scratch_dir("promise-subdivide");
  const TimedRun r = run_in(
      dir, {"subdivide", mesh_path("bunny00.off").string(), "-o", "big.off", "--levels", "8"}, 60);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  expect_one_error_line(r);
  EXPECT_NE(r.err.find("GB"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--levels"), std::string::npos) << r.err;
  EXPECT_LT(r.seconds, 20.0);
  EXPECT_TRUE(files_in(dir).empty());
  const TimedRun bad = run_in(
      dir, {"subdivide", mesh_path("nefertiti.off").string(), "-o", "s.off", "--levels", "9"});
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_TRUE(files_in(dir).empty());
}

}  // namespace
}  // namespace mercator::testing
