// `mercator triangulate` through the real binary: a disc from the lion-head vertices with the
// report's fields, a genus-1 cloud closed over its surface, and every bad input (a genus-1
// --base FILE too) refused with exit 2,
// one line, no output file.
#include "cli/cli_runner.hpp"

#include <mercator/core/topology.hpp>
#include <mercator/io/mesh_io.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <fstream>
#include <iterator>
#include <numbers>
#include <sstream>

namespace mercator::testing {
namespace {

namespace fs = std::filesystem;

TEST(CliTriangulate, LionHeadVerticesGiveADiscAndAReport) {
  const fs::path dir = scratch_dir("triangulate-ok");
  const fs::path out = dir / "t.off", report = dir / "r.json";
  const CliRun r = run_cli({"triangulate", mesh_path("lion-head.off").string(), "-o", out.string(),
                            "--report", report.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ReadMeshResult back = read_mesh(out);
  EXPECT_EQ(back.mesh.number_of_vertices(), 8356u);
  EXPECT_TRUE(is_disc(back.mesh));
  const auto j = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(j["points"], 8356);
  EXPECT_EQ(j["points_used"], 8356);
  EXPECT_EQ(j["faces"], back.mesh.number_of_faces());
  EXPECT_EQ(j["boundary_loops"], 1);
  EXPECT_EQ(j["genus"], 0);
  EXPECT_EQ(j["components"], 1);
  EXPECT_EQ(j["non_manifold_edges"], 0);
  EXPECT_EQ(j["non_manifold_vertices"], 0);
  EXPECT_EQ(j["topology"], "disc");
  EXPECT_EQ(j["topology_chosen"], "automatically");
  EXPECT_EQ(j["neighbourhoods"]["kind"], "knn");
  EXPECT_EQ(j["neighbourhoods"]["k"], 10);
  EXPECT_EQ(j["parameterization"], "meshless (thesis 2.2.2)");  // its relief is no height field
  EXPECT_GT(j["delaunay_flips"].get<int>(), 0);
  int folds = 0;  // edges whose triangles are more than 120 degrees apart, in the written mesh
  const SurfaceMesh& m = back.mesh;
  auto normal = [&](Halfedge h) {
    const Vector3 n = CGAL::cross_product(m.point(m.target(h)) - m.point(m.source(h)),
                                          m.point(m.target(m.next(h))) - m.point(m.source(h)));
    return n / std::sqrt(n.squared_length());
  };
  for (const Edge e : m.edges())
    if (!m.is_border(e) && normal(m.halfedge(e)) * normal(m.opposite(m.halfedge(e))) < -0.5)
      ++folds;
  EXPECT_EQ(j["folded_edges"].get<int>(), folds);
  for (const char* k : {"neighbourhoods", "boundary", "parameterize", "delaunay", "total", "io"})
    EXPECT_TRUE(j["seconds"].contains(k)) << k;
  fs::remove_all(dir);
}

// three_peaks is a height field over the plane of its boundary: the report says it was
// projected, and the disc has its mesh's 1907 points and one boundary loop.
TEST(CliTriangulate, ThreePeaksIsTriangulatedAsAHeightField) {
  const fs::path dir = scratch_dir("triangulate-height-field");
  const fs::path out = dir / "t.obj", report = dir / "r.json";
  const CliRun r = run_cli({"triangulate", mesh_path("three_peaks.off").string(), "-o",
                            out.string(), "--report", report.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ReadMeshResult back = read_mesh(out);
  EXPECT_EQ(back.mesh.number_of_vertices(), 1907u);
  EXPECT_TRUE(is_disc(back.mesh));
  const auto j = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(j["topology"], "disc");
  EXPECT_EQ(j["parameterization"], "height field: projected into the boundary's plane");
  EXPECT_EQ(j["delaunay_flips"], 0);
  fs::remove_all(dir);
}

// kitten.xyz is a genus-1 cloud: no tetrahedron partitions it, so its advancing-front surface is
// cut into disc patches (thesis 2.2.3 over a genus-1 base): a closed genus-1 manifold of every
// point with F = 2V, the report naming the base's genus and the patches; the same seed writes
// the same file (also with other arguments: CGAL's facet order depends on heap addresses).
TEST(CliTriangulate, GenusOneKittenIsAClosedGenusOneManifold) {
  const fs::path dir = scratch_dir("triangulate-kitten");
  const fs::path out = dir / "t.off", again = dir / "u.off", report = dir / "r.json";
  const std::string kitten = points_path("kitten.xyz").string();
  const CliRun r =
      run_cli({"triangulate", kitten, "-o", out.string(), "--report", report.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j;
  std::ifstream(report) >> j;
  EXPECT_EQ(j["topology"], "sphere");
  EXPECT_EQ(j["genus"], 1);
  EXPECT_EQ(j["base_genus"], 1);
  EXPECT_GT(j["patches"].get<int>(), 1);
  EXPECT_EQ(j["points_used"], 5210);
  EXPECT_EQ(j["faces"], 2 * 5210);  // closed genus 1: F = 2V
  EXPECT_EQ(j["boundary_loops"], 0);
  EXPECT_EQ(j["components"], 1);
  EXPECT_EQ(j["non_manifold_edges"], 0);
  EXPECT_EQ(j["non_manifold_vertices"], 0);
  EXPECT_NE(j["base_chosen"].get<std::string>().find("advancing-front"), std::string::npos);
  ASSERT_EQ(run_cli({"triangulate", kitten, "-o", again.string()}).exit_code, 0);
  std::ifstream a(out), b(again);
  EXPECT_TRUE(std::string(std::istreambuf_iterator<char>(a), {}) ==
              std::string(std::istreambuf_iterator<char>(b), {}));  // not printed: 400 kB
  fs::remove_all(dir);
}

// --base FILE of genus 1 over a torus cloud (40 x 16 points, every other ring turned by half a
// step): a 4 x 4 torus grid of its points seeds one surface region per triangle.
TEST(CliTriangulate, GenusOneBaseFileSeedsOneRegionPerTriangle) {
  const fs::path dir = scratch_dir("triangulate-torus");
  const fs::path cloud = dir / "torus.xyz", base = dir / "base.off", out = dir / "t.off",
                 report = dir / "r.json";
  const int nu = 40, nv = 16;
  std::ostringstream xyz, off;
  xyz.precision(17);
  off.precision(17);
  std::vector<std::array<double, 3>> points;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * std::numbers::pi * (i + 0.5 * (j % 2)) / nu,
                   v = 2 * std::numbers::pi * j / nv;
      points.push_back({(2 + 0.7 * std::cos(v)) * std::cos(u),
                        (2 + 0.7 * std::cos(v)) * std::sin(u), 0.7 * std::sin(v)});
      xyz << points.back()[0] << " " << points.back()[1] << " " << points.back()[2] << "\n";
    }
  std::ofstream(cloud) << xyz.str();
  off << "OFF\n16 32 0\n";
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) {
      const auto& p = points[std::size_t(10 * a * nv + 4 * b)];
      off << p[0] << " " << p[1] << " " << p[2] << "\n";
    }
  const auto id = [](int a, int b) { return std::to_string(4 * (a % 4) + b % 4); };
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b)
      off << "3 " << id(a, b) << " " << id(a + 1, b) << " " << id(a + 1, b + 1) << "\n3 "
          << id(a, b) << " " << id(a + 1, b + 1) << " " << id(a, b + 1) << "\n";
  std::ofstream(base) << off.str();
  const CliRun r = run_cli({"triangulate", cloud.string(), "-o", out.string(), "--topology",
                            "sphere", "--base", base.string(), "--report", report.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j;
  std::ifstream(report) >> j;
  EXPECT_EQ(j["base_chosen"], "given");
  EXPECT_EQ(j["base_genus"], 1);
  EXPECT_EQ(j["patches"], 32);
  EXPECT_EQ(j["genus"], 1);
  EXPECT_EQ(j["faces"], 2 * nu * nv);
  EXPECT_EQ(j["boundary_loops"], 0);
  fs::remove_all(dir);
}

void expect_refused(const std::vector<std::string>& args, const fs::path& out) {
  const CliRun r = run_cli(args);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
  EXPECT_EQ(r.err_lines()[0].rfind("mercator: error: ", 0), 0u) << r.err;
  EXPECT_FALSE(fs::exists(out)) << r.err;
}

TEST(CliTriangulate, BadInputIsExitTwoWithOneLineAndNoOutput) {
  const fs::path dir = scratch_dir("triangulate-bad");
  const fs::path out = dir / "t.off";
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  const std::string points = mesh_path("three_peaks.off").string();
  expect_refused({"triangulate", (dir / "missing.xyz").string(), "-o", out.string()}, out);
  expect_refused({"triangulate", write("empty.xyz", ""), "-o", out.string()}, out);
  expect_refused({"triangulate", write("three.xyz", "0 0 0\n1 0 0\n0 1 0\n"), "-o", out.string()},
                 out);
  expect_refused({"triangulate", write("nan.xyz", "0 0 0\n1 0 0\n0 1 0\nnan 1 1\n1 1 1\n"), "-o",
                  out.string()},
                 out);
  expect_refused({"triangulate", write("cloud.abc", "0 0 0\n"), "-o", out.string()}, out);
  expect_refused({"triangulate", points, "-o", (dir / "t.xyz").string()}, dir / "t.xyz");
  expect_refused({"triangulate", points, "-o", out.string(), "--neighbours", "knn:2"}, out);
  expect_refused({"triangulate", points, "-o", out.string(), "--neighbours", "ball:-1"}, out);
  expect_refused({"triangulate", points, "-o", out.string(), "--neighbours", "many"}, out);
  expect_refused({"triangulate", points, "-o", out.string(), "--topology", "torus"}, out);
  expect_refused({"triangulate", points, "-o", out.string(), "--weights", "magic"}, out);
  expect_refused({"triangulate", points, "-o", out.string(), "--optimize", "F9"}, out);
  expect_refused({"triangulate", points, "-o", out.string(), "--base", "1,2,3"}, out);
  // --base FILE whose vertices are the cloud's first points (exact coordinates): two
  // tetrahedra sharing the edge (0, 1), four faces on it; two disjoint tetrahedra
  {
    const ReadMeshResult read = read_mesh(mesh_path("three_peaks.off"));
    const auto corners = [&](int count) {
      std::ostringstream text;
      text.precision(17);
      for (int i = 0; i < count; ++i) {
        const Point3& p = read.mesh.point(Vertex(i));
        text << p.x() << " " << p.y() << " " << p.z() << "\n";
      }
      return text.str();
    };
    const std::string tetrahedron = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
    const std::string fins =
        "OFF\n6 8 0\n" + corners(6) + tetrahedron + "3 0 4 1\n3 0 1 5\n3 0 5 4\n3 1 4 5\n";
    const std::string two =
        "OFF\n8 8 0\n" + corners(8) + tetrahedron + "3 4 6 5\n3 4 5 7\n3 4 7 6\n3 5 6 7\n";
    std::string torus = "OFF\n9 18 0\n" + corners(9);  // the 3x3 torus grid: genus 1
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) {
        const auto id = [](int a, int b) { return std::to_string(3 * (a % 3) + b % 3); };
        torus += "3 " + id(i, k) + " " + id(i + 1, k) + " " + id(i + 1, k + 1) + "\n3 " + id(i, k) +
                 " " + id(i + 1, k + 1) + " " + id(i, k + 1) + "\n";
      }
    for (const auto& [name, text] :
         {std::pair{"fins.off", fins}, std::pair{"two.off", two}, std::pair{"torus.off", torus}}) {
      const CliRun r = run_cli({"triangulate", points, "-o", out.string(), "--topology", "sphere",
                                "--base", write(name, text)});
      EXPECT_EQ(r.exit_code, 2) << r.err;
      const auto lines = r.err_lines();
      ASSERT_FALSE(lines.empty());
      // one error naming the base mesh (not a point mismatch), after the mesh reader's repair
      // warning for the fins (it splits the edge, which maps back onto the same points)
      EXPECT_EQ(lines.back().rfind("mercator: error: ", 0), 0u) << r.err;
      EXPECT_NE(lines.back().find("the base mesh"), std::string::npos) << r.err;
      for (std::size_t i = 0; i + 1 < lines.size(); ++i)
        EXPECT_EQ(lines[i].rfind("mercator: warning: ", 0), 0u) << r.err;
      EXPECT_FALSE(fs::exists(out));
    }
  }
  // two far copies of a cloud: E has two components
  std::string twice;
  {
    const ReadMeshResult read = read_mesh(mesh_path("three_peaks.off"));
    for (const Vertex v : read.mesh.vertices()) {
      const Point3& p = read.mesh.point(v);
      twice += std::to_string(p.x()) + " " + std::to_string(p.y()) + " " + std::to_string(p.z()) +
               "\n" + std::to_string(p.x() + 1000.0) + " " + std::to_string(p.y()) + " " +
               std::to_string(p.z()) + "\n";
    }
  }
  const CliRun r = run_cli({"triangulate", write("two.xyz", twice), "-o", out.string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("2 components"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mercator::testing
