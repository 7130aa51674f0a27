// Tests of include/mercator/io/mesh_io.hpp: parsers, triangulation, errors, writers, round trips.
#include <mercator/core/topology.hpp>
#include <mercator/io/mesh_io.hpp>

#include "io/io_test_util.hpp"
#include "test_data.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <tbb/global_control.h>
#include <unistd.h>
#include <Eigen/Geometry>

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <sstream>

namespace fs = std::filesystem;
using namespace mercator;
using namespace mercator::testing;

namespace {

class MeshIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = scratch_dir(std::string("io-") +
                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(dir_, ec);
  }
  fs::path file(const std::string& name, std::string_view content) {
    const fs::path p = dir_ / name;
    write_bytes(p, content);
    return p;
  }
  fs::path dir_;
};

Vec3 vec(const Point3& p) {
  return {p.x(), p.y(), p.z()};
}

// Signed volume enclosed by a closed triangle soup (divergence theorem) and its surface area.
double signed_volume(const PolygonSoup& soup) {
  double v = 0;
  for (const auto& t : soup.triangles) {
    v += vec(soup.points[t[0]]).dot(vec(soup.points[t[1]]).cross(vec(soup.points[t[2]]))) / 6.0;
  }
  return v;
}
double area(const PolygonSoup& soup) {
  double a = 0;
  for (const auto& t : soup.triangles) {
    const Vec3 p = vec(soup.points[t[0]]);
    a += 0.5 * (vec(soup.points[t[1]]) - p).cross(vec(soup.points[t[2]]) - p).norm();
  }
  return a;
}

constexpr std::string_view kCubeOff =
    "OFF\n8 6 12\n"
    "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n";

// A triangle rotated so that its smallest index comes first (same orientation).
std::array<int, 3> canonical(std::array<int, 3> t) {
  while (t[0] > t[1] || t[0] > t[2]) t = {t[1], t[2], t[0]};
  return t;
}
std::vector<std::array<int, 3>> canonical(std::vector<std::array<int, 3>> ts) {
  for (auto& t : ts) t = canonical(t);
  return ts;
}

std::vector<std::array<int, 3>> faces_of(const SurfaceMesh& mesh) {
  std::vector<std::array<int, 3>> out;
  for (const Face f : mesh.faces()) {
    std::array<int, 3> t{};
    int k = 0;
    for (const Vertex v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      if (k < 3) t[k] = static_cast<int>(v.idx());
      ++k;
    }
    EXPECT_EQ(k, 3);
    out.push_back(canonical(t));
  }
  return out;
}

void expect_same_mesh(const SurfaceMesh& a, const SurfaceMesh& b, double tol) {
  ASSERT_EQ(a.number_of_vertices(), b.number_of_vertices());
  ASSERT_EQ(a.number_of_faces(), b.number_of_faces());
  auto va = a.vertices().begin();
  auto vb = b.vertices().begin();
  for (; va != a.vertices().end(); ++va, ++vb) {
    ASSERT_LE((vec(a.point(*va)) - vec(b.point(*vb))).norm(), tol) << "vertex " << va->idx();
  }
  EXPECT_EQ(faces_of(a), faces_of(b));
}

}  // namespace

// ------------------------------------------------------------------------------ formats

TEST(MeshFormat, ByExtensionCaseInsensitive) {
  EXPECT_EQ(mesh_format_from_path("a/b.OFF"), MeshFormat::off);
  EXPECT_EQ(mesh_format_from_path("x.Obj"), MeshFormat::obj);
  EXPECT_EQ(mesh_format_from_path("x.ply"), MeshFormat::ply);
  EXPECT_EQ(mesh_format_from_path("x.stl"), MeshFormat::stl);
  expect_error<InputError>([] { (void)mesh_format_from_path("model.3ds"); }, {"model.3ds"});
}

TEST_F(MeshIo, QuadCubeOffIsTriangulatedKeepingOrientation) {
  const auto content = read_mesh_file(file("cube.off", kCubeOff));
  EXPECT_EQ(content.soup.points.size(), 8u);
  EXPECT_EQ(content.soup.triangles.size(), 12u);
  EXPECT_EQ(content.polygons_triangulated, 6u);
  // The triangles tile the unit cube's surface with outward orientation.
  EXPECT_NEAR(area(content.soup), 6.0, 1e-14);
  EXPECT_NEAR(signed_volume(content.soup), 1.0, 1e-14);

  const auto read = read_mesh(dir_ / "cube.off");
  EXPECT_EQ(read.mesh.number_of_vertices(), 8u);
  EXPECT_EQ(read.mesh.number_of_faces(), 12u);
  EXPECT_EQ(euler_characteristic(read.mesh), 2);
  EXPECT_TRUE(boundary_loops(read.mesh).empty());
  EXPECT_TRUE(read.validation.clean());
  EXPECT_FALSE(read.repairs.any());
}

TEST_F(MeshIo, NonConvexPolygonIsEarClippedInItsPlane) {
  // A U shape (area 5) in a tilted plane; a fan from its first corner would overlap the notch.
  const double xy[8][2] = {{0, 0}, {3, 0}, {3, 2}, {2, 2}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  const Vec3 a = Vec3(1, 1, 0).normalized(), b = Vec3(-1, 1, 2).normalized();
  const Vec3 normal = a.cross(b), origin(0.5, -2, 3);
  std::string off = "OFF\n8 1 0\n";
  for (const auto& p : xy) {
    const Vec3 q = origin + p[0] * a + p[1] * b;
    char line[128];
    std::snprintf(line, sizeof line, "%.17g %.17g %.17g\n", q.x(), q.y(), q.z());
    off += line;
  }
  off += "8 0 1 2 3 4 5 6 7\n";
  const auto content = read_mesh_file(file("u.off", off));
  ASSERT_EQ(content.soup.triangles.size(), 6u);
  EXPECT_EQ(content.polygons_triangulated, 1u);
  double total = 0;
  for (const auto& t : content.soup.triangles) {
    const Vec3 p = vec(content.soup.points[t[0]]);
    const Vec3 n = (vec(content.soup.points[t[1]]) - p).cross(vec(content.soup.points[t[2]]) - p);
    EXPECT_GT(n.dot(normal), 1e-9) << "triangle flipped or degenerate";
    total += 0.5 * n.norm();
  }
  EXPECT_NEAR(total, 5.0, 1e-12);  // no overlap, nothing missing
}

TEST_F(MeshIo, OffVariantsCommentsAndColours) {
  const auto c = read_mesh_file(file("c.off",
                                     "# leading comment\nCOFF\n# another\n4 2 0\n"
                                     "0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n"
                                     "1 1 0.5 0 0 255 255 # trailing comment\n0 1 0 1 1 1 1\n"
                                     "3 0 1 2 1 0 0\n3 0 2 3\n"));
  ASSERT_EQ(c.soup.points.size(), 4u);
  EXPECT_EQ(c.soup.points[2], Point3(1, 1, 0.5));
  EXPECT_EQ(c.soup.triangles, (std::vector<std::array<int, 3>>{{0, 1, 2}, {0, 2, 3}}));
  const auto n = read_mesh_file(file("n.off",
                                     "NOFF 3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n"
                                     "0 1 0 0 0 1\n3 0 1 2\n"));
  EXPECT_EQ(n.soup.triangles.size(), 1u);
  EXPECT_EQ(n.soup.points[1], Point3(1, 0, 0));
}

TEST_F(MeshIo, ObjFaceFormsNegativeIndicesAndUvs) {
  const auto c = read_mesh_file(file("a.obj",
                                     "# test\nmtllib foo.mtl\no thing\n"
                                     "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                     "vt 0 0\nvt 0.25 0\nvt 0.25 0.5\nvt 0 0.5\nvn 0 0 1\n"
                                     "g group\nusemtl m\ns off\n"
                                     "f 1/1/1 2/2/1 3/3/1\nf -4/-4/1 -2/-2/1 -1/-1/1\n"));
  EXPECT_EQ(c.soup.triangles, (std::vector<std::array<int, 3>>{{0, 1, 2}, {0, 2, 3}}));
  ASSERT_EQ(c.uv.size(), 4u);
  EXPECT_EQ(c.uv[2], Vec2(0.25, 0.5));
  EXPECT_EQ(c.uv[3], Vec2(0, 0.5));
  EXPECT_TRUE(c.warnings.empty());

  const auto q = read_mesh_file(file("q.obj",
                                     "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\n"
                                     "f 1//1 2//1 3//1 4//1\n"));
  EXPECT_EQ(q.soup.triangles.size(), 2u);
  EXPECT_EQ(q.polygons_triangulated, 1u);
  EXPECT_TRUE(q.uv.empty());
  EXPECT_NEAR(area(q.soup), 1.0, 1e-15);
}

TEST_F(MeshIo, ObjSeamsKeepEveryCornerUvAndTheFirstPerVertex) {
  const auto c = read_mesh_file(file("seam.obj",
                                     "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                     "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\n"
                                     "f 1/1 2/2 3/3\nf 1/5 3/3 4/4\n"));
  ASSERT_EQ(c.uv.size(), 4u);
  EXPECT_EQ(c.uv[0], Vec2(0, 0));   // the first, not (0.5, 0.5)
  EXPECT_TRUE(c.warnings.empty());  // nothing is lost: corner_uv has them all
  using T = std::array<Vec2, 3>;
  ASSERT_EQ(c.corner_uv.size(), 2u);
  EXPECT_EQ(c.corner_uv[0], (T{Vec2(0, 0), Vec2(1, 0), Vec2(1, 1)}));
  EXPECT_EQ(c.corner_uv[1], (T{Vec2(0.5, 0.5), Vec2(1, 1), Vec2(0, 1)}));
  // Without seams there are no corner UVs (per-vertex uv as before).
  const auto plain = read_mesh_file(file("plain.obj",
                                         "v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\n"
                                         "f 1/1 2/2 3/3\n"));
  EXPECT_TRUE(plain.corner_uv.empty());
  EXPECT_EQ(plain.uv.size(), 3u);
  // A quad with a seam vertex is triangulated; each triangle corner keeps its own vt.
  const auto quad = read_mesh_file(file("quad.obj",
                                        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\n"
                                        "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 9 9\n"
                                        "f 1/1 2/2 3/3 4/4\nf 2/5 5/2 3/3\n"));
  ASSERT_EQ(quad.soup.triangles.size(), 3u);
  ASSERT_EQ(quad.corner_uv.size(), 3u);
  const std::vector<Vec2> quad_vt = {Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1)};
  for (std::size_t t = 0; t < 2; ++t)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(quad.corner_uv[t][k], quad_vt[quad.soup.triangles[t][k]]);
  EXPECT_EQ(quad.corner_uv[2], (T{Vec2(9, 9), Vec2(1, 0), Vec2(1, 1)}));

  const auto partial = read_mesh_file(file("partial.obj",
                                           "v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\n"
                                           "f 1/1 2 3\n"));
  EXPECT_TRUE(partial.uv.empty());
  EXPECT_EQ(partial.warnings.size(), 1u);
}

TEST_F(MeshIo, PlyAsciiSkipsUnknownPropertiesAndElements) {
  const auto c = read_mesh_file(file("a.ply",
                                     "ply\nformat ascii 1.0\ncomment test\n"
                                     "element vertex 4\nproperty float x\nproperty float y\n"
                                     "property float z\nproperty uchar red\n"
                                     "property list uchar float junk\nproperty float u\n"
                                     "property float v\n"
                                     "element face 2\nproperty list uchar float texcoord\n"
                                     "property list uchar int vertex_indices\nproperty int flags\n"
                                     "element edge 1\nproperty int vertex1\nproperty int vertex2\n"
                                     "end_header\n"
                                     "0 0 0 255 2 9 9 0 0\n1 0 0 255 0 1 0\n"
                                     "1 1 0.5 255 1 7 1 1\n0 1 0 255 0 0 1\n"
                                     "6 0 0 1 0 1 1 3 0 1 2 7\n0 3 0 2 3 5\n0 1\n"));
  ASSERT_EQ(c.soup.points.size(), 4u);
  EXPECT_EQ(c.soup.points[2], Point3(1, 1, 0.5));
  EXPECT_EQ(c.soup.triangles, (std::vector<std::array<int, 3>>{{0, 1, 2}, {0, 2, 3}}));
  ASSERT_EQ(c.uv.size(), 4u);
  EXPECT_EQ(c.uv[2], Vec2(1, 1));
  EXPECT_EQ(c.uv[3], Vec2(0, 1));

  const auto st = read_mesh_file(file("st.ply",
                                      "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\n"
                                      "property double y\nproperty double z\nproperty float s\n"
                                      "property float t\nelement face 1\n"
                                      "property list uchar uint vertex_index\nend_header\n"
                                      "0 0 0 0.5 0.25\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n"));
  ASSERT_EQ(st.uv.size(), 3u);
  EXPECT_EQ(st.uv[0], Vec2(0.5, 0.25));
}

namespace {

// A binary PLY with mixed types; both endiannesses, built byte by byte.
std::string binary_ply(bool big) {
  std::string s = std::string("ply\nformat ") +
                  (big ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\nelement vertex 4\nproperty double x\nproperty float y\nproperty int z\n"
                  "property uchar alpha\nproperty list ushort short junk\n"
                  "property double texture_u\nproperty double texture_v\n"
                  "element face 2\nproperty list uchar uint vertex_indices\n"
                  "property list int short extra\nelement material 2\nproperty float k\n"
                  "end_header\n";
  const double x[4] = {0.1, 1.25, 1, 0}, uvs[4][2] = {{0, 0}, {1, 0}, {1, 1}, {1.0 / 3, 1}};
  const float y[4] = {0, 0, 1.5f, 1};
  const std::int32_t z[4] = {0, -2, 7, 3};
  for (int i = 0; i < 4; ++i) {
    append_scalar(s, x[i], big);
    append_scalar(s, y[i], big);
    append_scalar(s, z[i], big);
    append_scalar(s, std::uint8_t{200});
    append_scalar(s, static_cast<std::uint16_t>(i), big);
    for (int k = 0; k < i; ++k) append_scalar(s, static_cast<std::int16_t>(-k), big);
    append_scalar(s, uvs[i][0], big);
    append_scalar(s, uvs[i][1], big);
  }
  const std::uint32_t faces[2][3] = {{0, 1, 2}, {0, 2, 3}};
  for (const auto& f : faces) {
    append_scalar(s, std::uint8_t{3});
    for (std::uint32_t v : f) append_scalar(s, v, big);
    append_scalar(s, std::int32_t{2}, big);
    append_scalar(s, std::int16_t{1}, big);
    append_scalar(s, std::int16_t{2}, big);
  }
  append_scalar(s, 1.0f, big);
  append_scalar(s, 2.0f, big);
  return s;
}

}  // namespace

TEST_F(MeshIo, PlyBinaryLittleAndBigEndian) {
  for (const bool big : {false, true}) {
    const auto c = read_mesh_file(file(big ? "be.ply" : "le.ply", binary_ply(big)));
    ASSERT_EQ(c.soup.points.size(), 4u) << big;
    EXPECT_EQ(c.soup.points[0], Point3(0.1, 0, 0));
    EXPECT_EQ(c.soup.points[1], Point3(1.25, 0, -2));
    EXPECT_EQ(c.soup.points[2], Point3(1, 1.5, 7));
    EXPECT_EQ(c.soup.triangles, (std::vector<std::array<int, 3>>{{0, 1, 2}, {0, 2, 3}}));
    ASSERT_EQ(c.uv.size(), 4u);
    EXPECT_EQ(c.uv[3], Vec2(1.0 / 3, 1));
  }
}

namespace {

// A regular tetrahedron's faces, outward.
const double kTet[4][3] = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
const int kTetFaces[4][3] = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};

std::string tet_stl_ascii() {
  std::string s = "solid tet\n";
  for (const auto& f : kTetFaces) {
    s += "  facet normal 0 0 0\n    outer loop\n";
    for (int c : f) {
      s += "      vertex " + std::to_string(kTet[c][0]) + " " + std::to_string(kTet[c][1]) + " " +
           std::to_string(kTet[c][2]) + "\n";
    }
    s += "    endloop\n  endfacet\n";
  }
  return s + "endsolid tet\n";
}

std::string tet_stl_binary() {
  std::string s = "solid but actually binary";  // many exporters do this
  s.resize(80, ' ');
  append_scalar(s, std::uint32_t{4});
  for (const auto& f : kTetFaces) {
    for (int k = 0; k < 3; ++k) append_scalar(s, 0.0f);
    for (int c : f) {
      for (int k = 0; k < 3; ++k) append_scalar(s, static_cast<float>(kTet[c][k]));
    }
    append_scalar(s, std::uint16_t{0});
  }
  return s;
}

}  // namespace

TEST_F(MeshIo, StlAsciiAndBinaryReadToTheSameMergedMesh) {
  const auto ascii_raw = read_mesh_file(file("ta.stl", tet_stl_ascii()));
  EXPECT_EQ(ascii_raw.soup.points.size(), 12u);  // per facet, unmerged
  const auto ascii = read_mesh(dir_ / "ta.stl");
  const auto binary = read_mesh(file("tb.stl", tet_stl_binary()));
  for (const auto* r : {&ascii, &binary}) {
    EXPECT_EQ(r->mesh.number_of_vertices(), 4u);
    EXPECT_EQ(r->mesh.number_of_faces(), 4u);
    EXPECT_EQ(r->repairs.merged_vertices, 8u);
    EXPECT_TRUE(boundary_loops(r->mesh).empty());
    EXPECT_EQ(genus(r->mesh), 0);
  }
  expect_same_mesh(ascii.mesh, binary.mesh, 0.0);
  EXPECT_NEAR(signed_volume(ascii_raw.soup), 8.0 / 3.0, 1e-12);  // outward, as written
}

// ------------------------------------------------------------------------------ errors

TEST_F(MeshIo, MissingFileAndDirectoryAreIOErrors) {
  expect_error<IOError>([&] { (void)read_mesh_file(dir_ / "nothere.off"); }, {"nothere.off"});
  expect_error<IOError>([&] { (void)read_mesh(dir_ / "nothere.obj"); }, {"nothere.obj"});
  fs::create_directory(dir_ / "folder.off");
  expect_error<IOError>([&] { (void)read_mesh_file(dir_ / "folder.off"); }, {"folder.off"});
}

TEST_F(MeshIo, UnreadableFileIsIOError) {
  if (::geteuid() == 0) GTEST_SKIP() << "root reads any file";
  const auto p = file("secret.off", kCubeOff);
  fs::permissions(p, fs::perms::none);
  expect_error<IOError>([&] { (void)read_mesh_file(p); }, {"secret.off"});
}

TEST_F(MeshIo, EmptyFileAndUnknownExtensionAreInputErrors) {
  for (const char* name : {"empty.off", "empty.obj", "empty.ply", "empty.stl", "blank.off"}) {
    const auto p = file(name, std::string(name) == "blank.off" ? " \n\t\n" : "");
    expect_error<InputError>([&] { (void)read_mesh_file(p); }, {name, "empty"});
  }
  const auto p = file("mesh.dae", "whatever");
  expect_error<InputError>([&] { (void)read_mesh(p); }, {"mesh.dae", "unknown"});
}

TEST_F(MeshIo, TruncatedFilesSayWhatTheHeaderPromised) {
  expect_error<InputError>(
      [&] { (void)read_mesh_file(file("lion.off", "OFF\n8 2 0\n0 0 0\n1 0 0\n")); },
      {"lion.off", "truncated", "header says 8 vertices, file has 2"});
  expect_error<InputError>(
      [&] { (void)read_mesh_file(file("f.off", "OFF\n3 4 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")); },
      {"f.off", "header says 4 faces, file has 1"});
  expect_error<InputError>(
      [&] {
        (void)read_mesh_file(
            file("t.ply",
                 "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
                 "property float y\nproperty float z\nend_header\n0 0 0\n1 1 1\n"));
      },
      {"t.ply", "header says 4 vertices, file has 2"});
  std::string ply = binary_ply(false);
  ply.resize(ply.size() - 20);  // 8 bytes of materials, 12 of the second face
  expect_error<InputError>([&] { (void)read_mesh_file(file("tb.ply", ply)); },
                           {"tb.ply", "truncated", "faces, file has 1"});
  std::string stl = tet_stl_binary();
  stl[80] = 10;  // claims 10 triangles, has 4
  expect_error<InputError>([&] { (void)read_mesh_file(file("t.stl", stl)); },
                           {"t.stl", "header says 10 triangles, file has 4"});
  std::string ascii = tet_stl_ascii();
  ascii.resize(ascii.size() / 2);
  expect_error<InputError>([&] { (void)read_mesh_file(file("ta.stl", ascii)); },
                           {"ta.stl", "truncated"});
}

TEST_F(MeshIo, NegativeCountsAreRejected) {
  expect_error<InputError>([&] { (void)read_mesh_file(file("n.off", "OFF\n-3 1 0\n")); },
                           {"n.off", "negative"});
  expect_error<InputError>(
      [&] {
        (void)read_mesh_file(file("n.ply",
                                  "ply\nformat ascii 1.0\nelement vertex -3\n"
                                  "property float x\nend_header\n"));
      },
      {"n.ply", "negative"});
  expect_error<InputError>(
      [&] {
        (void)read_mesh_file(file("nl.ply",
                                  "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                  "property float y\nproperty float z\nelement face 1\n"
                                  "property list int int vertex_indices\nend_header\n"
                                  "0 0 0\n1 0 0\n0 1 0\n-3 0 1 2\n"));
      },
      {"nl.ply", "face 0 has -3 corners"});
}

TEST_F(MeshIo, OutOfRangeIndicesNameFaceAndVertex) {
  const std::string verts = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
  expect_error<InputError>(
      [&] { (void)read_mesh_file(file("r.off", "OFF\n4 2 0\n" + verts + "3 0 1 2\n3 0 9 2\n")); },
      {"r.off", "face 1 refers to vertex 9, but the file has 4 vertices"});
  expect_error<InputError>(
      [&] { (void)read_mesh_file(file("r.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 9\n")); },
      {"r.obj", "face 0 refers to vertex 9, but the file has 4 vertices"});
  expect_error<InputError>(
      [&] { (void)read_mesh_file(file("neg.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\n")); },
      {"neg.obj", "face 0 refers to vertex -3"});
  expect_error<InputError>(
      [&] { (void)read_mesh_file(file("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n")); },
      {"zero.obj", "vertex 0"});
  expect_error<InputError>(
      [&] {
        (void)read_mesh_file(file("r.ply",
                                  "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                  "property float y\nproperty float z\nelement face 1\n"
                                  "property list uchar int vertex_indices\nend_header\n"
                                  "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"));
      },
      {"r.ply", "face 0 refers to vertex 3, but the file has 3 vertices"});
  expect_error<InputError>(
      [&] {
        (void)read_mesh_file(file("two.off", "OFF\n3 1 0\n" + verts.substr(0, 18) + "2 0 1\n"));
      },
      {"two.off", "face 0 has 2 corners"});
}

TEST_F(MeshIo, NonFiniteCoordinatesNameTheVertex) {
  expect_error<InputError>(
      [&] {
        (void)read_mesh_file(file("nan.off", "OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n"));
      },
      {"nan.off", "vertex 1 has a non-finite coordinate"});
  expect_error<InputError>(
      [&] { (void)read_mesh_file(file("inf.obj", "v 0 0 0\nv 1 0 0\nv 0 1 inf\nf 1 2 3\n")); },
      {"inf.obj", "vertex 2 has a non-finite coordinate"});
  std::string ply = binary_ply(false);
  const std::size_t first_x = ply.find("end_header\n") + 11;
  const double inf = HUGE_VAL;
  std::memcpy(ply.data() + first_x, &inf, sizeof inf);
  expect_error<InputError>([&] { (void)read_mesh_file(file("inf.ply", ply)); },
                           {"inf.ply", "vertex 0 has a non-finite coordinate"});
  std::string stl = tet_stl_ascii();
  stl.replace(stl.find("vertex ") + 7, 8, "-inf    ");
  expect_error<InputError>([&] { (void)read_mesh_file(file("inf.stl", stl)); },
                           {"inf.stl", "vertex 0 has a non-finite coordinate"});
}

TEST_F(MeshIo, ZeroFacesIsAPointCloudHint) {
  const auto p = file("cloud.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n");
  EXPECT_EQ(read_mesh_file(p).soup.points.size(), 3u);
  expect_error<InputError>([&] { (void)read_mesh(p); }, {"cloud.off", "no faces", "point cloud"});
  const auto o = file("cloud.obj", "v 0 0 0\nv 1 0 0\n");
  expect_error<InputError>([&] { (void)read_mesh(o); }, {"cloud.obj", "no faces"});
}

TEST_F(MeshIo, GarbageBytesGiveInputErrorNeverACrash) {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> byte(0, 255);
  const std::string prefixes[] = {
      "",
      "OFF\n",
      "OFF\n2000000000 2000000000 0\n",
      "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\n"
      "property float x\nproperty float y\nproperty float z\n"
      "element face 1000000000\nproperty list uint int vertex_indices\n"
      "end_header\n",
      "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\n"
      "end_header\n",
      "solid x\n",
      "v 1 2 3\nf 1 1 "};
  std::size_t cases = 0;
  for (const auto& prefix : prefixes) {
    for (const char* ext : {".off", ".obj", ".ply", ".stl"}) {
      for (const std::size_t size : {1, 7, 84, 133, 1000, 4096}) {
        std::string junk = prefix;
        for (std::size_t i = 0; i < size; ++i) junk.push_back(static_cast<char>(byte(rng)));
        const std::string name = "junk" + std::to_string(cases++) + ext;
        const auto p = file(name, junk);
        try {
          (void)read_mesh(p);
          // Random bytes rarely form a valid mesh; if they do, that is fine too.
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
        } catch (const std::exception& e) {
          ADD_FAILURE() << name << ": not an InputError: " << e.what();
        }
      }
    }
  }
  // A binary STL of exactly the right size is valid whatever its bytes: it must read.
  std::string stl(84 + 50 * 2, '\0');
  stl[80] = 2;
  for (std::size_t i = 84; i < stl.size(); ++i) stl[i] = static_cast<char>(byte(rng) & 0x3f);
  const auto raw = read_mesh_file(file("random.stl", stl));
  EXPECT_EQ(raw.soup.triangles.size(), 2u);
}

// ------------------------------------------------------------------------------ repairs

TEST_F(MeshIo, NonManifoldEdgeAndBowtieAreRepairedWithAWarning) {
  // Three triangles on the edge 0-1.
  const auto fin = read_mesh(file("fin.off",
                                  "OFF\n5 3 0\n0 0 0\n1 0 0\n0.5 1 0\n0.5 -1 0\n"
                                  "0.5 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n"));
  EXPECT_GE(fin.validation.non_manifold_edges.count, 1u);
  EXPECT_FALSE(fin.warnings.empty());
  EXPECT_GT(fin.repairs.duplicated_vertices, 0u);
  EXPECT_EQ(fin.mesh.number_of_faces(), 3u);

  // Two triangles touching at vertex 0 only.
  const auto bowtie = read_mesh(file("bowtie.off",
                                     "OFF\n5 2 0\n0 0 0\n1 1 0\n-1 1 0\n-1 -1 0\n"
                                     "1 -1 0\n3 0 1 2\n3 0 3 4\n"));
  EXPECT_EQ(bowtie.validation.non_manifold_vertices.count, 1u);
  EXPECT_FALSE(bowtie.warnings.empty());
  EXPECT_EQ(bowtie.mesh.number_of_faces(), 2u);
  EXPECT_EQ(bowtie.mesh.number_of_vertices(), 6u);  // vertex 0 split in two
  EXPECT_EQ(boundary_loops(bowtie.mesh).size(), 2u);
  for (const auto& w : bowtie.warnings) EXPECT_NE(w.find("bowtie.off"), std::string::npos) << w;
}

// ------------------------------------------------------------------------------ writers

TEST_F(MeshIo, RoundTripOffObjPlyOffKeepsEverything) {
  const fs::path src = mesh_path("nefertiti.off");
  const auto original = read_mesh(src);
  const auto raw = read_mesh_file(src);
  // read_mesh keeps the file's vertex numbering for a clean file.
  ASSERT_EQ(original.mesh.number_of_vertices(), raw.soup.points.size());
  for (std::size_t i = 0; i < raw.soup.points.size(); ++i) {
    ASSERT_EQ(original.mesh.point(Vertex(static_cast<Vertex::size_type>(i))), raw.soup.points[i]);
  }
  EXPECT_EQ(faces_of(original.mesh), canonical(raw.soup.triangles));

  SurfaceMesh current = original.mesh;
  const char* chain[] = {"a.obj", "b.ply", "c.ply", "d.off"};
  for (const char* name : chain) {
    WriteMeshOptions options;
    options.binary = std::string(name) == "c.ply";
    write_mesh(dir_ / name, current, options);
    const auto back = read_mesh(dir_ / name);
    expect_same_mesh(original.mesh, back.mesh, 1e-12);
    EXPECT_TRUE(back.uv.empty());
    current = back.mesh;
  }
}

// The faces indexed into one flat array: the bytes of the serial loops written out here
// (std::to_chars, shortest round trip) for OFF, OBJ and the bodies of ascii and binary PLY, on all
// threads and on one. The grid's 270 400 vertices and 538 722 faces pass the 262 144 items from
// which the writers format blocks in parallel: 17 blocks of vertices, the last partial, and two
// rounds of blocks of faces, the second one partial block.
TEST_F(MeshIo, MeshesAreWrittenAsByASerialLoop) {
  SurfaceMesh grid;
  const int n = 520;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      grid.add_vertex(Point3(i / 7.0, j * 0.1, std::sin(i * 0.37 + j) * 1e-3));
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const auto at = [&](int a, int b) {
        return Vertex(static_cast<Vertex::size_type>(b * n + a));
      };
      grid.add_face(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      grid.add_face(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  }
  ASSERT_GT(grid.number_of_vertices(), 262144u);
  const auto text = [](double x) {
    char buffer[32];
    return std::string(buffer, std::to_chars(buffer, buffer + sizeof buffer, x).ptr);
  };
  std::string body;  // OFF's and ascii PLY's lines after the header
  std::string binary;
  std::string obj = "# written by mercator\n";
  for (const Vertex v : grid.vertices()) {
    const Point3& p = grid.point(v);
    const std::string line = text(p.x()) + ' ' + text(p.y()) + ' ' + text(p.z()) + '\n';
    body += line;
    obj.append("v ").append(line);
    for (int k = 0; k < 3; ++k) append_scalar(binary, p[k]);
  }
  for (const Face f : grid.faces()) {
    body += "3";
    obj += "f";
    append_scalar(binary, std::uint8_t{3});
    for (const Vertex v : CGAL::vertices_around_face(grid.halfedge(f), grid)) {
      body.append(" ").append(std::to_string(v.idx()));
      obj.append(" ").append(std::to_string(v.idx() + 1));
      append_scalar(binary, static_cast<std::int32_t>(v.idx()));
    }
    body += "\n";
    obj += "\n";
  }
  const std::string off = "OFF\n" + std::to_string(grid.number_of_vertices()) + ' ' +
                          std::to_string(grid.number_of_faces()) + " 0\n" + body;
  const auto ends_with = [](const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
  };
  const auto write_all = [&](const std::string& tag) {
    write_mesh(dir_ / (tag + ".off"), grid);
    write_mesh(dir_ / (tag + ".obj"), grid);
    write_mesh(dir_ / (tag + ".ply"), grid);
    WriteMeshOptions options;
    options.binary = true;
    write_mesh(dir_ / (tag + "_bin.ply"), grid, options);
  };
  write_all("all");
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    write_all("one");
  }
  for (const char* tag : {"all", "one"}) {
    const std::string t = tag;
    EXPECT_TRUE(read_bytes(dir_ / (t + ".off")) == off) << tag;
    EXPECT_TRUE(read_bytes(dir_ / (t + ".obj")) == obj) << tag;
    EXPECT_TRUE(ends_with(read_bytes(dir_ / (t + ".ply")), "end_header\n" + body)) << tag;
    EXPECT_TRUE(ends_with(read_bytes(dir_ / (t + "_bin.ply")), "end_header\n" + binary)) << tag;
  }
}

TEST_F(MeshIo, UvsSurviveObjAndPly) {
  const auto original = read_mesh(mesh_path("nefertiti.off"));
  std::vector<Vec2> uv;
  for (const Vertex v : original.mesh.vertices()) {
    const Point3& p = original.mesh.point(v);
    uv.emplace_back(p.x() / 3.0 + 0.1, std::sin(p.y()));
  }
  for (const char* name : {"uv.obj", "uv.ply", "uvb.ply"}) {
    WriteMeshOptions options;
    options.uv = &uv;
    options.binary = std::string(name) == "uvb.ply";
    write_mesh(dir_ / name, original.mesh, options);
    const auto back = read_mesh(dir_ / name);
    expect_same_mesh(original.mesh, back.mesh, 1e-12);
    ASSERT_EQ(back.uv.size(), uv.size()) << name;
    for (std::size_t i = 0; i < uv.size(); ++i) ASSERT_LE((back.uv[i] - uv[i]).norm(), 1e-12);
  }
}

TEST_F(MeshIo, ObjWithTextureWritesAMaterial) {
  const auto cube = read_mesh(file("cube.off", kCubeOff));
  std::vector<Vec2> uv(cube.mesh.number_of_vertices(), Vec2(0.5, 0.25));
  WriteMeshOptions options;
  options.uv = &uv;
  options.texture_image = "checker.png";
  write_mesh(dir_ / "tex.obj", cube.mesh, options);
  const std::string mtl = read_bytes(dir_ / "tex.mtl");
  EXPECT_NE(mtl.find("newmtl "), std::string::npos);
  EXPECT_NE(mtl.find("map_Kd checker.png"), std::string::npos);
  const std::string obj = read_bytes(dir_ / "tex.obj");
  EXPECT_NE(obj.find("mtllib tex.mtl\n"), std::string::npos);
  EXPECT_NE(obj.find("usemtl "), std::string::npos);
  const auto back = read_mesh(dir_ / "tex.obj");
  EXPECT_EQ(back.uv, uv);
}

TEST_F(MeshIo, PerCornerUvsRoundTripThroughObj) {
  // A texture atlas: every face has its own UVs (a seam at every edge for faces f % 3 != 0), so a
  // vertex has up to one vt per face around it; equal (vertex, UV) pairs share a vt.
  const auto original = read_mesh(mesh_path("nefertiti.off"));
  const SurfaceMesh& mesh = original.mesh;
  std::vector<std::array<Vec2, 3>> corner_uv;
  std::vector<std::array<int, 3>> corner_vertex;
  std::set<std::pair<int, std::pair<double, double>>> distinct;
  for (const Face f : mesh.faces()) {
    const Halfedge h = mesh.halfedge(f);
    const std::array<Vertex, 3> c = {mesh.source(h), mesh.target(h), mesh.target(mesh.next(h))};
    std::array<Vec2, 3> t;
    for (int k = 0; k < 3; ++k) {
      const Point3& p = mesh.point(c[k]);
      t[k] = Vec2(p.x() / 7.0 + (f.idx() % 3 == 0 ? 0.0 : f.idx() * 0.001), p.y() / 3.0);
      distinct.insert({int(c[k].idx()), {t[k].x(), t[k].y()}});
    }
    corner_uv.push_back(t);
    corner_vertex.push_back({int(c[0].idx()), int(c[1].idx()), int(c[2].idx())});
  }
  WriteMeshOptions options;
  options.corner_uv = &corner_uv;
  options.texture_image = "atlas.png";
  write_mesh(dir_ / "atlas.obj", mesh, options);

  // Parse the file: every face lists its corners in FlatMesh order with its own UVs.
  std::ifstream in(dir_ / "atlas.obj");
  std::vector<Vec2> vt;
  std::size_t face = 0, vertices = 0;
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      ++vertices;
    } else if (tag == "vt") {
      double u, v;
      ls >> u >> v;
      vt.emplace_back(u, v);
    } else if (tag == "f") {
      ASSERT_LT(face, corner_uv.size());
      for (int k = 0; k < 3; ++k) {
        std::string corner;
        ls >> corner;
        const std::size_t slash = corner.find('/');
        ASSERT_NE(slash, std::string::npos) << corner;
        EXPECT_EQ(std::stoi(corner.substr(0, slash)) - 1, corner_vertex[face][k]);
        const int t = std::stoi(corner.substr(slash + 1)) - 1;
        ASSERT_LT(t, int(vt.size()));
        EXPECT_EQ(vt[t], corner_uv[face][k]);  // shortest exact decimal form
      }
      ++face;
    }
  }
  EXPECT_EQ(face, corner_uv.size());
  EXPECT_EQ(vertices, mesh.number_of_vertices());
  EXPECT_EQ(vt.size(), distinct.size());
  EXPECT_GT(vt.size(), mesh.number_of_vertices());
  EXPECT_NE(read_bytes(dir_ / "atlas.mtl").find("map_Kd atlas.png"), std::string::npos);
  // The reader gets the same mesh back with every corner's UV (and per vertex the first).
  const auto back = read_mesh(dir_ / "atlas.obj");
  expect_same_mesh(mesh, back.mesh, 1e-12);
  EXPECT_EQ(back.uv.size(), mesh.number_of_vertices());
  EXPECT_EQ(back.corner_uv, corner_uv);
  EXPECT_TRUE(back.warnings.empty());

  // Misuse: other formats, wrong count, both kinds of UVs, non-finite values.
  expect_error<InputError>([&] { write_mesh(dir_ / "atlas.ply", mesh, options); }, {"OBJ"});
  std::vector<std::array<Vec2, 3>> short_uv(corner_uv.begin(), corner_uv.end() - 1);
  WriteMeshOptions wrong;
  wrong.corner_uv = &short_uv;
  expect_error<InputError>([&] { write_mesh(dir_ / "x.obj", mesh, wrong); }, {"per face"});
  std::vector<Vec2> uv(mesh.number_of_vertices(), Vec2(0, 0));
  WriteMeshOptions both = options;
  both.uv = &uv;
  expect_error<InputError>([&] { write_mesh(dir_ / "x.obj", mesh, both); }, {"not both"});
  std::vector<std::array<Vec2, 3>> nan_uv = corner_uv;
  nan_uv[5][1].x() = std::nan("");
  WriteMeshOptions bad;
  bad.corner_uv = &nan_uv;
  expect_error<InputError>([&] { write_mesh(dir_ / "x.obj", mesh, bad); }, {"face 5"});
  EXPECT_FALSE(fs::exists(dir_ / "x.obj"));
}

TEST_F(MeshIo, CornerUvsFollowTheirVerticesThroughRepairs) {
  // Face 2 is listed clockwise (read_mesh reorients it) and face 0 repeats a corner (dropped):
  // every kept corner still carries the vt the file gave that vertex in that face.
  const auto r = read_mesh(file("repair.obj",
                                "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 1 0\n"
                                "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 5 5\nvt 6 6\nvt 7 7\n"
                                "f 1/1 1/1 2/2\nf 1/1 2/2 3/3\nf 1/1 4/4 3/3\nf 2/5 5/6 3/7\n"));
  ASSERT_EQ(r.mesh.number_of_faces(), 3u);
  EXPECT_EQ(r.repairs.removed_faces, 1u);
  EXPECT_EQ(r.repairs.reoriented_faces, 1u);
  ASSERT_EQ(r.corner_uv.size(), 3u);
  // The vt of vertex v in file face j (j = 1, 2, 3 are mesh faces 0, 1, 2).
  const std::vector<std::vector<std::pair<int, Vec2>>> given = {
      {{0, Vec2(0, 0)}, {1, Vec2(1, 0)}, {2, Vec2(1, 1)}},
      {{0, Vec2(0, 0)}, {3, Vec2(0, 1)}, {2, Vec2(1, 1)}},
      {{1, Vec2(5, 5)}, {4, Vec2(6, 6)}, {2, Vec2(7, 7)}}};
  for (const Face f : r.mesh.faces()) {
    Halfedge h = r.mesh.halfedge(f);
    for (int k = 0; k < 3; ++k, h = r.mesh.next(h)) {
      const int v = int(r.mesh.source(h).idx());
      const auto& list = given[f.idx()];
      const auto it = std::find_if(list.begin(), list.end(), [&](auto& e) { return e.first == v; });
      ASSERT_NE(it, list.end()) << "face " << f.idx() << " vertex " << v;
      EXPECT_EQ(r.corner_uv[f.idx()][k], it->second) << "face " << f.idx() << " corner " << k;
    }
  }
}

TEST_F(MeshIo, StlWritersAsciiAndBinaryMergeBackToTheSameMesh) {
  const auto original = read_mesh(mesh_path("nefertiti.off"));
  for (const bool binary : {false, true}) {
    WriteMeshOptions options;
    options.binary = binary;
    const fs::path p = dir_ / (binary ? "b.stl" : "a.stl");
    write_mesh(p, original.mesh, options);
    if (binary) {
      EXPECT_EQ(fs::file_size(p), 84 + 50 * original.mesh.number_of_faces());
    }
    const auto back = read_mesh(p);
    EXPECT_EQ(back.mesh.number_of_vertices(), original.mesh.number_of_vertices());
    EXPECT_EQ(back.mesh.number_of_faces(), original.mesh.number_of_faces());
    EXPECT_EQ(boundary_loops(back.mesh).size(), 1u);
    EXPECT_EQ(genus(back.mesh), 0);
  }
}

TEST_F(MeshIo, FailedWritesLeaveTheOldFileIntact) {
  const auto cube = read_mesh(file("cube.off", kCubeOff));
  const fs::path target = file("old.ply", "old content");
  // The writer fails half-way: a 300-gon does not fit PLY's uchar list length.
  SurfaceMesh big;
  std::vector<Vertex> ring;
  for (int i = 0; i < 300; ++i) {
    ring.push_back(big.add_vertex(Point3(std::cos(i * 0.02), std::sin(i * 0.02), 0)));
  }
  ASSERT_TRUE(big.add_face(ring) != SurfaceMesh::null_face());
  expect_error<InputError>([&] { write_mesh(target, big); }, {"old.ply", "300 corners"});
  EXPECT_EQ(read_bytes(target), "old content");
  // Wrong UV count.
  std::vector<Vec2> uv(3);
  WriteMeshOptions options;
  options.uv = &uv;
  expect_error<InputError>([&] { write_mesh(target, cube.mesh, options); }, {"old.ply"});
  EXPECT_EQ(read_bytes(target), "old content");
  // No temporary files left behind.
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 2u);  // cube.off, old.ply
  // A missing folder.
  EXPECT_THROW(write_mesh(dir_ / "missing" / "x.off", cube.mesh), IOError);
  EXPECT_FALSE(fs::exists(dir_ / "missing"));
}

TEST_F(MeshIo, WriteIntoReadOnlyFolderFailsAndKeepsTheOldFile) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes into read-only folders";
  const auto cube = read_mesh(file("cube.off", kCubeOff));
  const fs::path ro = dir_ / "ro";
  fs::create_directory(ro);
  const fs::path target = ro / "old.off";
  write_bytes(target, "old content");
  fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
  EXPECT_THROW(write_mesh(target, cube.mesh), IOError);
  EXPECT_EQ(read_bytes(target), "old content");
  fs::permissions(ro, fs::perms::owner_all);
}

// Not a unit test: `test_io --gtest_also_run_disabled_tests --gtest_filter=*Speed*` prints how
// long a 1M-triangle file takes to parse in each format.
TEST_F(MeshIo, DISABLED_SpeedOfOneMillionTriangles) {
  SurfaceMesh grid;
  const int n = 708;  // 2 * 707^2 ~ 1M triangles
  std::vector<Vertex> v;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i)
      v.push_back(grid.add_vertex(Point3(i * 0.001, j * 0.001, std::sin(i * 0.01) * 0.1)));
  }
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const Vertex a = v[j * n + i], b = v[j * n + i + 1], c = v[(j + 1) * n + i + 1],
                   d = v[(j + 1) * n + i];
      grid.add_face(a, b, c);
      grid.add_face(a, c, d);
    }
  }
  for (const char* name : {"g.off", "g.obj", "g.ply", "gb.ply", "g.stl", "gb.stl"}) {
    WriteMeshOptions options;
    options.binary = name[1] == 'b';
    auto t0 = std::chrono::steady_clock::now();
    write_mesh(dir_ / name, grid, options);
    auto t1 = std::chrono::steady_clock::now();
    const auto content = read_mesh_file(dir_ / name);
    auto t2 = std::chrono::steady_clock::now();
    const auto mesh = read_mesh(dir_ / name);
    auto t3 = std::chrono::steady_clock::now();
    std::printf(
        "%-7s %9zu triangles, %6.1f MB: write %.3f s, read_mesh_file %.3f s, read_mesh %.3f s\n",
        name, content.soup.triangles.size(), fs::file_size(dir_ / name) / 1e6,
        std::chrono::duration<double>(t1 - t0).count(),
        std::chrono::duration<double>(t2 - t1).count(),
        std::chrono::duration<double>(t3 - t2).count());
    EXPECT_EQ(mesh.mesh.number_of_faces(), grid.number_of_faces());
  }
}
