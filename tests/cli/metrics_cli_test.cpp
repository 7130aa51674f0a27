// `mercator metrics` on per-corner (atlas) and per-vertex UVs through the real binary, checked
// against the OBJ parsed and measured here independently; `mercator param` writes vt fitted into
// [0,1]^2 with the aspect kept (--uv-raw keeps them as computed); bad input exits 2 with one
// line and no output file.
#include "cli/cli_runner.hpp"

#include <gtest/gtest.h>
#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace mercator::testing {
namespace {

namespace fs = std::filesystem;

// An OBJ parsed by hand: positions, texture coordinates, triangles as (v, vt) corners.
struct ObjText {
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector2d> vt;
  std::vector<std::array<std::pair<int, int>, 3>> faces;
};

ObjText parse_obj(const fs::path& path) {
  ObjText obj;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      double x, y, z;
      ls >> x >> y >> z;
      obj.v.emplace_back(x, y, z);
    } else if (tag == "vt") {
      double u, w;
      ls >> u >> w;
      obj.vt.emplace_back(u, w);
    } else if (tag == "f") {
      std::array<std::pair<int, int>, 3> f;
      for (auto& c : f) {
        std::string corner;
        ls >> corner;
        const auto slash = corner.find('/');
        c = {std::stoi(corner.substr(0, slash)) - 1,
             slash == std::string::npos ? -1 : std::stoi(corner.substr(slash + 1)) - 1};
      }
      obj.faces.push_back(f);
    }
  }
  return obj;
}

// Area-weighted mean of E_2 = ||J||_F^2 / |det J| and the faces with signed uv area <= 0.
struct Independent {
  double mips_mean = 0;
  int negative = 0;
};

Independent measure(const ObjText& obj) {
  double weighted = 0, area = 0;
  Independent r;
  for (const auto& f : obj.faces) {
    const Eigen::Vector3d p0 = obj.v[f[0].first], e1 = obj.v[f[1].first] - p0,
                          e2 = obj.v[f[2].first] - p0;
    const Eigen::Vector2d u0 = obj.vt[f[0].second], d1 = obj.vt[f[1].second] - u0,
                          d2 = obj.vt[f[2].second] - u0;
    const double a3 = 0.5 * e1.cross(e2).norm();
    const double det_uv = d1.x() * d2.y() - d1.y() * d2.x();
    if (det_uv <= 0) ++r.negative;
    // Frame of the 3D triangle: x along e1, y orthogonal in its plane.
    const Eigen::Vector3d ex = e1.normalized(), ey = (e2 - e2.dot(ex) * ex).normalized();
    Eigen::Matrix2d x, u;
    x << e1.dot(ex), e2.dot(ex), 0.0, e2.dot(ey);
    u << d1.x(), d2.x(), d1.y(), d2.y();
    const Eigen::Matrix2d j = u * x.inverse();
    weighted += a3 * j.squaredNorm() / std::abs(j.determinant());
    area += a3;
  }
  r.mips_mean = weighted / area;
  return r;
}

std::size_t lines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

TEST(CliMetrics, AtlasOutputIsMeasuredPerCornerWithoutFalseFlips) {
  const fs::path dir = scratch_dir("metrics-atlas");
  const fs::path out = dir / "atlas.obj", report = dir / "m.json", layout = dir / "m.png";
  const CliRun a =
      run_cli({"atlas", mesh_path("eight.off").string(), "-o", out.string(), "--json"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto aj = nlohmann::json::parse(a.out);
  const CliRun m = run_cli({"metrics", out.string(), "--report", report.string(), "--layout",
                            layout.string(), "--histograms", dir.string()});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_EQ(m.err, "");  // no warning: nothing flipped, folded, overlapping or mirrored
  EXPECT_GT(fs::file_size(layout), 1000u);
  EXPECT_TRUE(fs::exists(dir / "relative-size.png"));
  const auto j = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(j["uv"], "per corner");
  const auto& mm = j["metrics"];
  EXPECT_EQ(mm["flipped_triangles"], 0);  // one UV per vertex used to give thousands here
  EXPECT_EQ(mm["folded_faces"], 0);
  EXPECT_EQ(mm["overlapping_charts"], 0);
  EXPECT_EQ(mm["mirrored_charts"], 0);
  EXPECT_EQ(j["charts"], aj["patches"].size());  // one chart per base face (thesis 1.4)
  EXPECT_GT(j["seam_length_ratio"].get<double>(), 0.0);
  EXPECT_GT(j["coverage"].get<double>(), 0.1);
  EXPECT_LE(j["coverage"].get<double>(), 1.0);

  const ObjText obj = parse_obj(out);
  ASSERT_EQ(obj.faces.size(), j["input"]["faces"].get<std::size_t>());
  const Independent ref = measure(obj);
  EXPECT_EQ(ref.negative, 0);
  EXPECT_NEAR(mm["mips_energy_mean"].get<double>(), ref.mips_mean, 1e-9 * ref.mips_mean);
  EXPECT_GE(mm["mips_energy_p99"].get<double>(), 2.0);
  EXPECT_GE(mm["mips_energy_max"].get<double>(), mm["mips_energy_p99"].get<double>());
}

TEST(CliMetrics, HandMadeAtlasWithOverlapAndMirrorIsReported) {
  // Two separate squares (4 faces) in 3D; in uv the second chart is mirrored and overlaps the
  // first one.
  const fs::path dir = scratch_dir("metrics-bad-atlas");
  const fs::path obj = dir / "bad.obj", report = dir / "r.json";
  std::ofstream(obj) << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 3 0 0\nv 4 0 0\nv 4 1 0\nv 3 1 0\n"
                        "vt 0 0\nvt 0.5 0\nvt 0.5 0.5\nvt 0 0.5\n"
                        "vt 0.75 0\nvt 0.25 0\nvt 0.25 0.5\nvt 0.75 0.5\n"
                        "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\nf 5/5 6/6 7/7\nf 5/5 7/7 8/8\n";
  const CliRun m = run_cli({"metrics", obj.string(), "--report", report.string()});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const auto j = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(j["uv"], "per vertex");  // no vertex has two vt: one UV per vertex
  EXPECT_EQ(j["charts"], 2);
  EXPECT_EQ(j["metrics"]["mirrored_charts"], 1);
  EXPECT_EQ(j["metrics"]["overlapping_charts"], 1);
  EXPECT_EQ(j["metrics"]["folded_faces"], 0);
  // Union of [0, .5]^2 and [.25, .75] x [0, .5]: 0.375 of the square.
  EXPECT_NEAR(j["coverage"].get<double>(), 0.375, 2.0 / 1024);
  EXPECT_NE(m.err.find("1 overlapping chart pair(s)"), std::string::npos) << m.err;
  EXPECT_NE(m.err.find("1 mirrored chart(s)"), std::string::npos) << m.err;
}

TEST(CliMetrics, BadInputExitsTwoWithOneLineAndNoReport) {
  const fs::path dir = scratch_dir("metrics-bad");
  const fs::path report = dir / "r.json";
  std::ofstream(dir / "nan.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt nan 0\nvt 0 1\n"
                                    "f 1/1 2/2 3/3\n";
  std::ofstream(dir / "empty.obj") << "";
  std::ofstream(dir / "plain.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  std::ofstream(dir / "uv.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                                   "f 1/1 2/2 3/3\n";
  std::ofstream(dir / "mesh.xyz") << "0 0 0\n";
  const std::vector<std::vector<std::string>> runs = {
      {"metrics", (dir / "missing.obj").string()},
      {"metrics", (dir / "empty.obj").string()},
      {"metrics", (dir / "nan.obj").string()},
      {"metrics", (dir / "plain.obj").string()},
      {"metrics", (dir / "mesh.xyz").string()},
      {"metrics", (dir / "uv.obj").string(), "--resolution", "0"},
      {"metrics", (dir / "uv.obj").string(), "--resolution", "abc"},
      {"metrics", (dir / "uv.obj").string(), "--layout", (dir / "x.bmp").string()}};
  for (const auto& args : runs) {
    std::vector<std::string> with_report = args;
    with_report.insert(with_report.end(), {"--report", report.string()});
    const CliRun r = run_cli(with_report);
    EXPECT_EQ(r.exit_code, 2) << args[1] << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_EQ(r.err.rfind("mercator: error: ", 0), 0u) << r.err;
    EXPECT_FALSE(fs::exists(report)) << args[1];
  }
}

TEST(CliParamUv, VtFitIntoTheUnitSquareWithTheAspectKept) {
  const fs::path dir = scratch_dir("param-unit-square");
  const fs::path fitted = dir / "fit.obj", raw = dir / "raw.obj";
  const std::string mesh = mesh_path("lion-head.off").string();
  const CliRun f = run_cli(
      {"param", mesh, "-o", fitted.string(), "--boundary", "rectangle", "--no-texture", "--json"});
  ASSERT_EQ(f.exit_code, 0) << f.err;
  const CliRun r = run_cli({"param", mesh, "-o", raw.string(), "--boundary", "rectangle",
                            "--no-texture", "--uv-raw", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ObjText a = parse_obj(fitted), b = parse_obj(raw);
  ASSERT_EQ(a.vt.size(), b.vt.size());
  ASSERT_GT(a.vt.size(), 1000u);
  Eigen::Vector2d lo = b.vt[0], hi = b.vt[0];
  for (const auto& p : b.vt) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double extent = (hi - lo).maxCoeff();
  ASSERT_GT(std::abs((hi - lo).x() - (hi - lo).y()), 0.05 * extent);  // not a square: aspect
  Eigen::Vector2d flo = a.vt[0], fhi = a.vt[0];
  for (std::size_t i = 0; i < a.vt.size(); ++i) {
    // One uniform scale and shift of the raw coordinates (so the aspect stays).
    EXPECT_NEAR((a.vt[i] - (b.vt[i] - lo) / extent).norm(), 0.0, 1e-12) << i;
    flo = flo.cwiseMin(a.vt[i]), fhi = fhi.cwiseMax(a.vt[i]);
  }
  EXPECT_NEAR(flo.x(), 0.0, 1e-15);
  EXPECT_NEAR(flo.y(), 0.0, 1e-15);
  EXPECT_NEAR(fhi.maxCoeff(), 1.0, 1e-12);
  EXPECT_NEAR((fhi - flo).x() / (fhi - flo).y(), (hi - lo).x() / (hi - lo).y(), 1e-9);
  const auto fj = nlohmann::json::parse(f.out), rj = nlohmann::json::parse(r.out);
  EXPECT_FALSE(fj["uv_transform"]["raw"].get<bool>());
  EXPECT_NEAR(fj["uv_transform"]["scale"].get<double>(), 1.0 / extent, 1e-12 / extent);
  EXPECT_TRUE(rj["uv_transform"]["raw"].get<bool>());
  EXPECT_EQ(rj["uv_transform"]["scale"], 1.0);
  // E_M is invariant under the uniform scale: both files give the same metrics.
  const CliRun ma = run_cli({"metrics", fitted.string(), "--json"});
  const CliRun mb = run_cli({"metrics", raw.string(), "--json"});
  ASSERT_EQ(ma.exit_code, 0) << ma.err;
  ASSERT_EQ(mb.exit_code, 0) << mb.err;
  const auto ja = nlohmann::json::parse(ma.out)["metrics"],
             jb = nlohmann::json::parse(mb.out)["metrics"];
  EXPECT_NEAR(ja["mips_energy_mean"].get<double>(), jb["mips_energy_mean"].get<double>(), 1e-9);
  EXPECT_EQ(nlohmann::json::parse(ma.out)["metrics"]["faces_outside_unit_square"], 0);
}

}  // namespace
}  // namespace mercator::testing
