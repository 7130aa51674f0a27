// `mercator unwrap` through the real binary: the OBJ keeps the input's vertices (in order, same
// coordinates) and faces (in order, same corners), adds per-corner vt, material and checker
// texture; the report has the fields and the seam-aware metrics find no flip, fold or
// overlap; several components and boundary loops work; the same seed gives the same files; user
// seams are cut; every bad input or option exits 2 with one line and writes nothing.
#include "cli/cli_runner.hpp"

#include <mercator/io/mesh_io.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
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

std::vector<int> face_corners(const SurfaceMesh& m, Face f) {
  std::vector<int> c;
  for (const Halfedge h : CGAL::halfedges_around_face(m.halfedge(f), m))
    c.push_back(int(m.source(h).idx()));
  std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
  return c;
}

void expect_same_mesh(const SurfaceMesh& in, const SurfaceMesh& out) {
  ASSERT_EQ(in.number_of_vertices(), out.number_of_vertices());
  ASSERT_EQ(in.number_of_faces(), out.number_of_faces());
  for (const Vertex v : in.vertices()) EXPECT_EQ(in.point(v), out.point(v)) << v.idx();
  for (const Face f : in.faces()) EXPECT_EQ(face_corners(in, f), face_corners(out, f)) << f.idx();
}

TEST(CliUnwrap, KeepsTheMeshAndWritesEveryOutput) {
  const fs::path dir = scratch_dir("unwrap-ok");
  const fs::path out = dir / "pig.obj", layout = dir / "layout.png", report = dir / "r.json";
  const fs::path input = mesh_path("pig.off");
  const CliRun r = run_cli({"unwrap", input.string(), "-o", out.string(), "--layout",
                            layout.string(), "--report", report.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "pig.mtl"));
  EXPECT_TRUE(fs::exists(dir / "pig-checker.png"));
  EXPECT_GT(fs::file_size(layout), 1000u);
  const std::string obj = slurp(out);
  EXPECT_EQ(count_lines_starting(obj, "mtllib "), 1u);
  EXPECT_EQ(count_lines_starting(obj, "usemtl "), 1u);
  const ReadMeshResult original = read_mesh(input);
  const ReadMeshResult written = read_mesh(out);
  EXPECT_EQ(count_lines_starting(obj, "v "), original.mesh.number_of_vertices());
  expect_same_mesh(original.mesh, written.mesh);
  ASSERT_EQ(written.corner_uv.size(), original.mesh.number_of_faces());  // seams: per corner
  for (const auto& t : written.corner_uv)
    for (const Vec2& p : t) {
      EXPECT_GT(p.x(), 0.0);
      EXPECT_LT(p.x(), 1.0);
      EXPECT_GT(p.y(), 0.0);
      EXPECT_LT(p.y(), 1.0);
    }

  const auto j = nlohmann::json::parse(slurp(report));
  for (const char* k : {"vertices", "faces", "genus", "boundary_loops", "components"})
    EXPECT_TRUE(j["input"].contains(k)) << k;
  EXPECT_EQ(j["input"]["boundary_loops"], 7);
  for (const char* k : {"charts", "coverage", "seam_length_ratio", "warnings"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* k :
       {"flipped_triangles", "folded_faces", "overlapping_charts", "mips_energy_mean",
        "mips_energy_p99", "mips_energy_max", "area_distortion_p99", "texel_density_spread"})
    EXPECT_TRUE(j["metrics"].contains(k)) << k;
  for (const char* k : {"total", "charts", "flatten", "pack"})
    EXPECT_TRUE(j["seconds"].contains(k)) << k;
  EXPECT_EQ(j["metrics"]["flipped_triangles"], 0);
  EXPECT_EQ(j["metrics"]["folded_faces"], 0);
  EXPECT_EQ(j["metrics"]["overlapping_charts"], 0);
  EXPECT_EQ(j["metrics"]["mirrored_charts"], 0);
  EXPECT_LT(j["metrics"]["texel_density_spread"].get<double>(), 1e-9);
  EXPECT_LE(j["metrics"]["mips_energy_mean"].get<double>(), 2.02);
  EXPECT_LE(j["metrics"]["mips_energy_p99"].get<double>(), 2.3);
  EXPECT_GT(j["seam_length_ratio"].get<double>(), 0.0);
  EXPECT_LT(j["seam_length_ratio"].get<double>(), 1.0);
  // The measured charts (faces joined by equal uv) are the unwrapper's charts.
  EXPECT_GE(j["charts"].get<int>(), 1);
  // The pixel-centre coverage of the union agrees with the exact area share.
  EXPECT_NEAR(j["coverage_pixels"].get<double>(), j["coverage"].get<double>(), 0.02);
}

TEST(CliUnwrap, SeveralComponentsSameSeedSameFilesAndSeams) {
  const fs::path dir = scratch_dir("unwrap-two");
  // two tetrahedra, far apart
  const fs::path two = dir / "two.off";
  std::ofstream(two) << "OFF\n8 8 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n5 0 0\n6 0 0\n5 1 0\n5 0 1\n"
                        "3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n"
                        "3 4 6 5\n3 4 5 7\n3 5 6 7\n3 4 7 6\n";
  const fs::path a = dir / "a.obj", b = dir / "b.obj", ra = dir / "ra.json";
  ASSERT_EQ(run_cli({"unwrap", two.string(), "-o", a.string(), "--texture", "none", "--report",
                     ra.string()})
                .exit_code,
            0);
  EXPECT_FALSE(fs::exists(dir / "a.mtl"));
  const auto j = nlohmann::json::parse(slurp(ra));
  EXPECT_EQ(j["input"]["components"], 2);
  EXPECT_GE(j["charts"].get<int>(), 2);
  EXPECT_EQ(j["metrics"]["overlapping_charts"], 0);
  expect_same_mesh(read_mesh(two).mesh, read_mesh(a).mesh);

  const std::string eight = mesh_path("eight.off").string();
  ASSERT_EQ(run_cli({"unwrap", eight, "-o", a.string(), "--seed", "3"}).exit_code, 0);
  ASSERT_EQ(run_cli({"unwrap", eight, "-o", b.string(), "--seed", "3"}).exit_code, 0);
  std::string ta = slurp(a), tb = slurp(b);
  ta.erase(0, ta.find('\n'));  // the mtllib line names the file
  tb.erase(0, tb.find('\n'));
  EXPECT_EQ(ta.substr(ta.find("\nv ")), tb.substr(tb.find("\nv ")));

  // A seam through the faces around vertex 0 of eight.off: its edges become chart borders.
  const SurfaceMesh mesh = read_mesh(eight).mesh;
  const fs::path seams = dir / "seams.txt";
  {
    std::ofstream s(seams);
    s << "# edges around vertex 0\n";
    for (const Halfedge h : CGAL::halfedges_around_target(mesh.halfedge(Vertex(0)), mesh))
      s << mesh.source(h).idx() << " 0\n";
  }
  const fs::path rs = dir / "rs.json";
  ASSERT_EQ(run_cli({"unwrap", eight, "-o", a.string(), "--seams", seams.string(), "--report",
                     rs.string()})
                .exit_code,
            0);
  const ReadMeshResult cut = read_mesh(a);
  // Around vertex 0 every face has its own chart-corner: the uv of vertex 0 differs between
  // consecutive faces of its fan (they meet along a seam edge).
  std::vector<Vec2> at_zero;
  int f = 0;
  for (const Face face : cut.mesh.faces()) {
    int k = 0;
    for (const Halfedge h : CGAL::halfedges_around_face(cut.mesh.halfedge(face), cut.mesh)) {
      if (cut.mesh.source(h).idx() == 0) at_zero.push_back(cut.corner_uv[f][k]);
      ++k;
    }
    ++f;
  }
  ASSERT_GE(at_zero.size(), 3u);
  for (std::size_t i = 0; i < at_zero.size(); ++i)
    for (std::size_t k = i + 1; k < at_zero.size(); ++k) EXPECT_NE(at_zero[i], at_zero[k]);
}

TEST(CliUnwrap, BadInputIsRejectedWithOneLineAndNoOutput) {
  const fs::path dir = scratch_dir("unwrap-bad");
  const fs::path in = dir / "in";
  fs::create_directories(in);
  const fs::path nonmanifold = in / "fin.off";
  std::ofstream(nonmanifold) << "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n"
                                "3 0 1 2\n3 1 0 3\n3 0 1 4\n";
  const fs::path empty = in / "empty.off";
  std::ofstream(empty) << "";
  const fs::path nan = in / "nan.off";
  std::ofstream(nan) << "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n";
  const fs::path unknown = in / "mesh.foo";
  std::ofstream(unknown) << "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const fs::path bad_seams = in / "bad-seams.txt";
  std::ofstream(bad_seams) << "1 two\n";
  const fs::path no_edge = in / "no-edge.txt";
  std::ofstream(no_edge) << "0 0\n";
  const fs::path outdir = dir / "out";
  fs::create_directories(outdir);
  const std::string eight = mesh_path("eight.off").string();
  const std::string out = (outdir / "a.obj").string();
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  for (const Case& c : std::vector<Case>{
           {{"unwrap", (in / "missing.off").string(), "-o", out}, "missing.off"},
           {{"unwrap", empty.string(), "-o", out}, "empty.off"},
           {{"unwrap", nan.string(), "-o", out}, "nan.off"},
           {{"unwrap", unknown.string(), "-o", out}, "mesh.foo"},
           {{"unwrap", nonmanifold.string(), "-o", out}, "not manifold"},
           {{"unwrap", eight, "-o", (outdir / "a.ply").string()}, ".ply"},
           {{"unwrap", eight, "-o", out, "--layout", (outdir / "l.gif").string()}, ".gif"},
           {{"unwrap", eight, "-o", out, "--resolution", "4"}, "--resolution"},
           {{"unwrap", eight, "-o", out, "--padding", "-1"}, "--padding"},
           {{"unwrap", eight, "-o", out, "--max-distortion", "1.5"}, "--max-distortion"},
           {{"unwrap", eight, "-o", out, "--charts", "0"}, "--charts"},
           {{"unwrap", eight, "-o", out, "--charts", "many"}, "--charts"},
           {{"unwrap", eight, "-o", out, "--texture", "wood"}, "--texture"},
           {{"unwrap", eight, "-o", out, "--seed", "-1"}, "--seed"},
           {{"unwrap", eight, "-o", out, "--seams", (in / "none.txt").string()}, "none.txt"},
           {{"unwrap", eight, "-o", out, "--seams", bad_seams.string()}, "line 1"},
           {{"unwrap", eight, "-o", out, "--seams", no_edge.string()}, "no edge"}}) {
    const CliRun r = run_cli(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.says << ": " << r.err;
    EXPECT_EQ(r.err_lines().size(), 1u) << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_TRUE(fs::is_empty(outdir)) << c.says;
  }
}

}  // namespace
}  // namespace mercator::testing
