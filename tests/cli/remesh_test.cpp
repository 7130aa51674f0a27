// `mercator remesh` through the real binary: a disc remesh with subdivision connectivity, its
// hierarchy, histograms and report; a quad remesh of the given dimension; a closed genus-3 mesh
// through the atlas; bad input (missing / empty / unknown format file, NaN, closed mesh for
// quads, bad options, too many levels for memory) -> exit 2, one line, no output.
#include "cli/cli_runner.hpp"

#include <mercator/core/topology.hpp>
#include <mercator/io/mesh_io.hpp>
#include <mercator/remesh/subdivision_remesh.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>

namespace mercator::testing {
namespace {

namespace fs = std::filesystem;

TEST(CliRemesh, DiscSubdivisionWithHierarchyHistogramsAndReport) {
  const fs::path dir = scratch_dir("remesh-disc");
  const fs::path out = dir / "r.obj", report = dir / "r.json";
  const CliRun r =
      run_cli({"remesh", mesh_path("nefertiti.off").string(), "-o", out.string(), "--levels", "3",
               "--hierarchy", (dir / "h").string(), "--histograms", (dir / "hist").string(),
               "--layout", (dir / "l.png").string(), "--report", report.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const SurfaceMesh m = read_mesh(out).mesh;
  EXPECT_EQ(m.number_of_faces(), 6u * 64u);
  EXPECT_TRUE(is_disc(m));
  for (int k = 0; k <= 3; ++k) {
    const SurfaceMesh level = read_mesh(dir / "h" / ("level" + std::to_string(k) + ".obj")).mesh;
    EXPECT_EQ(level.number_of_faces(), 6u << (2 * k));
    // Nested: level k's vertices are the first vertices of the remesh, at the same positions.
    ASSERT_LE(level.number_of_vertices(), m.number_of_vertices());
    double worst = 0.0;
    for (Vertex v : level.vertices())
      worst = std::max(worst, std::sqrt(CGAL::squared_distance(level.point(v), m.point(v))));
    EXPECT_EQ(worst, 0.0) << "level " << k;  // the writer round-trips doubles
  }
  EXPECT_GT(fs::file_size(dir / "hist" / "relative_size.png"), 1000u);
  EXPECT_GT(fs::file_size(dir / "hist" / "shape_deformation.png"), 1000u);
  EXPECT_GT(fs::file_size(dir / "l.png"), 1000u);
  const auto j = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(j["input"]["faces"], 562);
  EXPECT_EQ(j["type"], "subdivision");
  EXPECT_EQ(j["levels"], 3);
  EXPECT_EQ(j["base"]["kind"], "hexagon");
  EXPECT_EQ(j["chosen"]["base"], "hexagon");
  ASSERT_EQ(j["faces_per_level"].size(), 4u);
  EXPECT_EQ(j["faces_per_level"][3]["faces"], 384);
  EXPECT_EQ(j["curvature_adaptation"], SubdivisionRemeshOptions{}.curvature_adaptation);
  ASSERT_TRUE(j.contains("snapped"));  // the disc's snap onto input points it cuts off
  EXPECT_GE(j["snapped"].get<int>(), 0);
  for (const char* k :
       {"hausdorff_remesh_to_input", "hausdorff_input_to_remesh", "min_angle_degrees",
        "relative_size_spread", "shape_spread", "valence6_share"})
    EXPECT_TRUE(j["quality"].contains(k)) << k;
  // Samples at edge midpoints and centroids: the chord error of 384 faces, a few % of the diagonal.
  for (const char* k : {"hausdorff_remesh_to_input", "hausdorff_input_to_remesh"}) {
    EXPECT_GT(j["quality"][k].get<double>(), 0.0) << k;
    EXPECT_LT(j["quality"][k].get<double>(), 0.1) << k;
  }
  for (const char* k : {"total", "param", "refine", "solve", "lift", "io"})
    EXPECT_TRUE(j["seconds"].contains(k)) << k;
  fs::remove_all(dir);
}

TEST(CliRemesh, FacesChoosesTheLevels) {
  const fs::path dir = scratch_dir("remesh-faces");
  const fs::path out = dir / "r.off", report = dir / "r.json";
  const CliRun r = run_cli({"remesh", mesh_path("nefertiti.off").string(), "-o", out.string(),
                            "--faces", "1500", "--report", report.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(j["chosen"]["levels"], 4);  // 6 * 4^4 = 1536
  EXPECT_EQ(read_mesh(out).mesh.number_of_faces(), 1536u);
  fs::remove_all(dir);
}

TEST(CliRemesh, QuadGridOfTheGivenDimension) {
  const fs::path dir = scratch_dir("remesh-quad");
  const fs::path out = dir / "q.obj";
  const CliRun r = run_cli({"remesh", mesh_path("nefertiti.off").string(), "-o", out.string(),
                            "--type", "quad", "--base-grid", "3x2", "--levels", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(out);
  std::size_t quads = 0, vertices = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("v ", 0) == 0) ++vertices;
    if (line.rfind("f ", 0) == 0) {
      std::istringstream f(line.substr(2));
      int corners = 0;
      for (std::string c; f >> c;) ++corners;
      EXPECT_EQ(corners, 4) << line;
      ++quads;
    }
  }
  EXPECT_EQ(quads, 12u * 8u);
  EXPECT_EQ(vertices, 13u * 9u);
  fs::remove_all(dir);
}

// --faces without --atlas-base-faces: the base gets about faces / 64 faces (J = 3), and the
// report says so under "chosen".
TEST(CliRemesh, FacesChoosesTheAtlasBaseSize) {
  const fs::path dir = scratch_dir("remesh-atlas-auto");
  const fs::path out = dir / "r.off", report = dir / "r.json";
  const CliRun r = run_cli({"remesh", mesh_path("elephant.off").string(), "-o", out.string(),
                            "--faces", "25000", "--report", report.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(j["chosen"]["atlas_base_faces"], 25000 / 64);
  EXPECT_EQ(j["levels"], 3);
  const std::size_t base_faces = j["base"]["faces"].get<std::size_t>();
  EXPECT_LE(base_faces, 25000u / 64);
  EXPECT_EQ(read_mesh(out).mesh.number_of_faces(), 64u * base_faces);
  const CliRun bad = run_cli({"remesh", mesh_path("elephant.off").string(), "-o",
                              (dir / "bad.off").string(), "--atlas-base-faces", "0"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_FALSE(fs::exists(dir / "bad.off"));
  fs::remove_all(dir);
}

TEST(CliRemesh, ClosedGenusThreeMeshThroughTheAtlas) {
  const fs::path dir = scratch_dir("remesh-closed");
  const fs::path out = dir / "r.ply", report = dir / "r.json";
  const CliRun r = run_cli({"remesh", mesh_path("elephant.off").string(), "-o", out.string(),
                            "--levels", "2", "--report", report.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const SurfaceMesh m = read_mesh(out).mesh;
  EXPECT_EQ(genus(m), 3);
  EXPECT_EQ(boundary_loops(m).size(), 0u);
  const auto j = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(j["base"]["kind"], "atlas");
  EXPECT_EQ(m.number_of_faces(), 16u * j["base"]["faces"].get<std::size_t>());
  fs::remove_all(dir);
}

void expect_bad_input(const std::vector<std::string>& args, const fs::path& out) {
  const CliRun r = run_cli(args);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
  EXPECT_EQ(r.err_lines()[0].rfind("mercator: error: ", 0), 0u) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// --base FILE: the user's base mesh (here the atlas's own, written by `mercator atlas
// --base-out`) is T^0: its faces times 4^J faces (the surface relaxation then moves every
// vertex, base vertices included, along the surface).
TEST(CliRemesh, GivenBaseMeshFileIsTheCoarsestLevel) {
  const fs::path dir = scratch_dir("remesh-base-file");
  const fs::path base = dir / "base.off", out = dir / "r.off", report = dir / "r.json";
  const std::string eight = mesh_path("eight.off").string();
  const CliRun a = run_cli({"atlas", eight, "-o", (dir / "a.obj").string(), "--base-faces", "60",
                            "--base-out", base.string()});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const CliRun r =
      run_cli({"remesh", eight, "-o", out.string(), "--base", base.string(), "--levels", "2",
               "--report", report.string(), "--hierarchy", (dir / "h").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const SurfaceMesh b = read_mesh(base).mesh;
  const SurfaceMesh m = read_mesh(out).mesh;
  EXPECT_EQ(m.number_of_faces(), 16u * b.number_of_faces());
  EXPECT_EQ(genus(m), 2);
  const auto j = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(j["base"]["kind"], "file");
  EXPECT_EQ(j["base"]["faces"].get<std::size_t>(), b.number_of_faces());
  // The file's base, not the automatic one (100 faces with --levels): T^0 has its faces.
  EXPECT_LE(b.number_of_faces(), 60u);
  const SurfaceMesh level0 = read_mesh(dir / "h" / "level0.off").mesh;
  EXPECT_EQ(level0.number_of_faces(), b.number_of_faces());
  EXPECT_EQ(level0.number_of_vertices(), b.number_of_vertices());
  // A base whose vertices are not vertices of the mesh: exit 2, one line, nothing written.
  std::ofstream(dir / "foreign.off") << "OFF\n4 4 0\n10 0 0\n11 0 0\n10 1 0\n10 0 1\n"
                                        "3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n";
  const fs::path bad = dir / "bad.off";
  const CliRun f =
      run_cli({"remesh", eight, "-o", bad.string(), "--base", (dir / "foreign.off").string()});
  EXPECT_EQ(f.exit_code, 2) << f.err;
  EXPECT_EQ(f.err_lines().size(), 1u) << f.err;
  EXPECT_NE(f.err.find("foreign.off"), std::string::npos) << f.err;
  EXPECT_FALSE(fs::exists(bad));
  expect_bad_input(
      {"remesh", eight, "-o", bad.string(), "--base", base.string(), "--atlas-base-faces", "50"},
      bad);
  fs::remove_all(dir);
}

TEST(CliRemesh, BadInputsExitTwoWithOneLineAndNoOutput) {
  const fs::path dir = scratch_dir("remesh-bad");
  const fs::path out = dir / "r.obj";
  const std::string disc = mesh_path("nefertiti.off").string();
  {
    std::ofstream(dir / "empty.off");
    std::ofstream(dir / "x.xyz") << "0 0 0\n";
    std::ofstream(dir / "nan.off") << "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n";
    // two triangles sharing only vertex 0 (a non-manifold bowtie)
    std::ofstream(dir / "bowtie.off")
        << "OFF\n5 2 0\n0 0 0\n1 0 0\n0 1 0\n-1 0 0\n0 -1 0\n3 0 1 2\n3 0 3 4\n";
    // three triangles on the edge (0, 1)
    std::ofstream(dir / "fin.off") << "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n"
                                      "3 0 1 2\n3 1 0 3\n3 0 1 4\n";
  }
  expect_bad_input({"remesh", (dir / "missing.off").string(), "-o", out.string()}, out);
  expect_bad_input({"remesh", (dir / "empty.off").string(), "-o", out.string()}, out);
  expect_bad_input({"remesh", (dir / "x.xyz").string(), "-o", out.string()}, out);
  expect_bad_input({"remesh", (dir / "nan.off").string(), "-o", out.string()}, out);
  for (const char* name : {"bowtie.off", "fin.off"}) {  // refused, not repaired: one line
    const CliRun r = run_cli({"remesh", (dir / name).string(), "-o", out.string()});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err_lines().size(), 1u) << r.err;
    EXPECT_NE(r.err.find("not manifold"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  expect_bad_input({"remesh", disc, "-o", (dir / "r.stl2").string()}, dir / "r.stl2");
  expect_bad_input({"remesh", disc, "-o", out.string(), "--type", "hex"}, out);
  expect_bad_input({"remesh", disc, "-o", out.string(), "--levels", "2", "--faces", "100"}, out);
  expect_bad_input({"remesh", disc, "-o", out.string(), "--weights", "cotan"}, out);
  expect_bad_input({"remesh", disc, "-o", out.string(), "--curvature", "-1"}, out);
  expect_bad_input({"remesh", disc, "-o", out.string(), "--curvature", "nan"}, out);
  expect_bad_input({"remesh", disc, "-o", out.string(), "--type", "quad", "--curvature", "3"}, out);
  expect_bad_input({"remesh", disc, "-o", out.string(), "--type", "quad", "--base-grid", "0x2"},
                   out);
  expect_bad_input({"remesh", disc, "-o", out.string(), "--type", "quad", "--corners", "1,2"}, out);
  expect_bad_input(
      {"remesh", mesh_path("sphere966.off").string(), "-o", out.string(), "--type", "quad"}, out);
  {  // a disc with three boundary vertices has no four corners for the grid
    std::ofstream(dir / "tri.off") << "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    const CliRun r =
        run_cli({"remesh", (dir / "tri.off").string(), "-o", out.string(), "--type", "quad"});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err_lines().size(), 1u) << r.err;
    EXPECT_NE(r.err.find("--type subdivision"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  expect_bad_input(
      {"remesh", mesh_path("sphere966.off").string(), "-o", out.string(), "--base", "hexagon"},
      out);
  // 6 * 4^12 = 100M faces: refused by the memory estimate before anything is allocated.
  expect_bad_input({"remesh", disc, "-o", out.string(), "--levels", "12"}, out);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mercator::testing
