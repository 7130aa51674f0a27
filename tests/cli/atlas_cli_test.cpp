// `mercator atlas` through the real binary: a closed genus-2 mesh gives an OBJ atlas with
// per-corner vt, material and texture, the map, the base mesh, the layout and a report with every
// field; the same seed gives the same files; a given base mesh is used as it is; bad input
// (non-manifold, several components, a base that is no sub-mesh, too few base faces) is rejected
// with one line and no output.
#include "cli/cli_runner.hpp"

#include <mercator/core/topology.hpp>
#include <mercator/io/mesh_io.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

namespace mercator::testing {
namespace {

namespace fs = std::filesystem;

std::size_t count_lines_starting(const std::string& text, const std::string& prefix) {
  std::size_t n = 0;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) n += line.rfind(prefix, 0) == 0;
  return n;
}

TEST(CliAtlas, ClosedGenusTwoMeshGivesEveryOutput) {
  const fs::path dir = scratch_dir("atlas-ok");
  const fs::path out = dir / "atlas.obj", map = dir / "map.json", base = dir / "base.off",
                 layout = dir / "layout.png", report = dir / "r.json";
  const CliRun r = run_cli({"atlas", mesh_path("eight.off").string(), "-o", out.string(),
                            "--base-out", base.string(), "--map", map.string(), "--layout",
                            layout.string(), "--report", report.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "atlas.mtl"));
  EXPECT_TRUE(fs::exists(dir / "atlas-checker.png"));
  EXPECT_GT(fs::file_size(layout), 1000u);

  const auto j = nlohmann::json::parse(slurp(report));
  for (const char* k : {"vertices", "faces", "boundary_loops", "genus", "components"})
    EXPECT_TRUE(j["input"].contains(k)) << k;
  EXPECT_EQ(j["input"]["genus"], 2);
  for (const char* k : {"faces", "vertices", "genus", "boundary_loops", "collapses"})
    EXPECT_TRUE(j["base"].contains(k)) << k;
  EXPECT_EQ(j["base"]["genus"], 2);
  EXPECT_EQ(j["base"]["boundary_loops"], 0);
  for (const char* k : {"reroutes", "edge_splits", "face_splits"})
    EXPECT_TRUE(j["paths"].contains(k)) << k;
  for (const char* k : {"simplify", "paths", "patch_maps", "packing", "total"})
    EXPECT_TRUE(j["seconds"].contains(k)) << k;
  EXPECT_TRUE(j.contains("warnings"));
  EXPECT_EQ(j["metrics"]["flipped_triangles"], 0);
  ASSERT_EQ(j["patches"].size(), j["base"]["faces"].get<std::size_t>());
  for (const auto& p : j["patches"]) {
    for (const char* k : {"base_face", "vertices", "faces", "flipped_triangles", "mips_energy"})
      EXPECT_TRUE(p.contains(k)) << k;
    EXPECT_EQ(p["flipped_triangles"], 0);
  }

  // The OBJ: the refined mesh, faces with their own vt (seams along the paths).
  const std::string obj = slurp(out);
  EXPECT_NE(obj.find("mtllib atlas.mtl"), std::string::npos);
  const std::size_t nv = j["refined"]["vertices"], nf = j["refined"]["faces"];
  EXPECT_EQ(count_lines_starting(obj, "v "), nv);
  EXPECT_EQ(count_lines_starting(obj, "f "), nf);
  EXPECT_GT(count_lines_starting(obj, "vt "), nv);  // path vertices have one vt per chart
  const ReadMeshResult back = read_mesh(out);
  EXPECT_EQ(back.mesh.number_of_vertices(), nv);
  EXPECT_EQ(genus(back.mesh), 2);
  for (const Vec2& t : back.uv) {
    EXPECT_GE(t.minCoeff(), 0.0);
    EXPECT_LE(t.maxCoeff(), 1.0);
  }

  // The base mesh: its vertices are mesh vertices, same topology.
  const ReadMeshResult b = read_mesh(base);
  EXPECT_EQ(b.mesh.number_of_faces(), j["base"]["faces"].get<std::size_t>());
  EXPECT_EQ(genus(b.mesh), 2);
  EXPECT_TRUE(boundary_loops(b.mesh).empty());

  // The map: one base face and barycentric coordinates per refined vertex.
  const auto m = nlohmann::json::parse(slurp(map));
  ASSERT_EQ(m["base_face"].size(), nv);
  ASSERT_EQ(m["barycentric"].size(), nv);
  for (std::size_t v = 0; v < nv; ++v) {
    const auto& c = m["barycentric"][v];
    EXPECT_NEAR(c[0].get<double>() + c[1].get<double>() + c[2].get<double>(), 1.0, 1e-12);
    EXPECT_GE(m["base_face"][v].get<int>(), 0);
  }
}

TEST(CliAtlas, SameSeedSameFilesAndAGivenBaseIsKept) {
  const fs::path dir = scratch_dir("atlas-seed");
  const std::string mesh = mesh_path("eight.off").string();
  const fs::path a = dir / "a.obj", b = dir / "b.obj", base = dir / "base.off";
  ASSERT_EQ(run_cli({"atlas", mesh, "-o", a.string(), "--seed", "5", "--base-out", base.string(),
                     "--no-texture", "--map", (dir / "a.ply").string()})
                .exit_code,
            0);
  ASSERT_EQ(run_cli({"atlas", mesh, "-o", b.string(), "--seed", "5", "--no-texture"}).exit_code, 0);
  EXPECT_EQ(slurp(a), slurp(b));
  EXPECT_FALSE(fs::exists(dir / "a.mtl"));
  const std::string ply = slurp(dir / "a.ply");
  EXPECT_NE(ply.find("property int base_face"), std::string::npos);

  const CliRun given = run_cli({"atlas", mesh, "-o", (dir / "c.obj").string(), "--base",
                                base.string(), "--json", "--no-texture"});
  ASSERT_EQ(given.exit_code, 0) << given.err;
  const auto j = nlohmann::json::parse(given.out);
  EXPECT_EQ(j["base"]["faces"].get<std::size_t>(), read_mesh(base).mesh.number_of_faces());
  EXPECT_EQ(j["metrics"]["flipped_triangles"], 0);
}

TEST(CliAtlas, BadInputIsRejectedWithOneLineAndNoOutput) {
  const fs::path dir = scratch_dir("atlas-bad");
  const fs::path in = dir / "in";
  fs::create_directories(in);
  // three faces on one edge
  const fs::path nonmanifold = in / "fin.off";
  std::ofstream(nonmanifold) << "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n"
                                "3 0 1 2\n3 1 0 3\n3 0 1 4\n";
  // two tetrahedra
  const fs::path two = in / "two.off";
  std::ofstream(two) << "OFF\n8 8 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n5 0 0\n6 0 0\n5 1 0\n5 0 1\n"
                        "3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n"
                        "3 4 6 5\n3 4 5 7\n3 5 6 7\n3 4 7 6\n";
  // a base whose vertices are not vertices of eight.off
  const fs::path foreign = in / "foreign.off";
  std::ofstream(foreign) << "OFF\n4 4 0\n10 0 0\n11 0 0\n10 1 0\n10 0 1\n"
                            "3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n";
  const fs::path outdir = dir / "out";
  fs::create_directories(outdir);
  const std::string eight = mesh_path("eight.off").string();
  const std::string out = (outdir / "a.obj").string();
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  for (const Case& c : std::vector<Case>{
           {{"atlas", nonmanifold.string(), "-o", out}, "not manifold"},
           {{"atlas", two.string(), "-o", out}, "2 connected components"},
           {{"atlas", eight, "-o", out, "--base", foreign.string()}, "foreign.off"},
           {{"atlas", eight, "-o", out, "--base-faces", "2"}, "base"},
           {{"atlas", eight, "-o", out, "--base-faces", "0"}, "--base-faces"},
           {{"atlas", eight, "-o", (outdir / "a.ply").string()}, "unknown"},
           {{"atlas", eight, "-o", out, "--map", (outdir / "m.csv").string()}, "unknown"},
           {{"atlas", eight, "-o", out, "--base", foreign.string(), "--base-faces", "50"},
            "excludes"}}) {
    const CliRun r = run_cli(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.says << ": " << r.err;
    EXPECT_EQ(r.err_lines().size(), 1u) << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_TRUE(fs::is_empty(outdir)) << c.says;
  }
}

}  // namespace
}  // namespace mercator::testing
