// Loop subdivision: counts follow V' = V + E, F' = 4F; topology is kept; Loop's masks.
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>
#include <mercator/remesh/subdivision.hpp>

#include <gtest/gtest.h>

namespace mercator {
namespace {

SurfaceMesh octahedron() {
  SurfaceMesh m;
  const Vertex px = m.add_vertex({1, 0, 0}), nx = m.add_vertex({-1, 0, 0});
  const Vertex py = m.add_vertex({0, 1, 0}), ny = m.add_vertex({0, -1, 0});
  const Vertex pz = m.add_vertex({0, 0, 1}), nz = m.add_vertex({0, 0, -1});
  m.add_face(px, py, pz);
  m.add_face(py, nx, pz);
  m.add_face(nx, ny, pz);
  m.add_face(ny, px, pz);
  m.add_face(py, px, nz);
  m.add_face(nx, py, nz);
  m.add_face(ny, nx, nz);
  m.add_face(px, ny, nz);
  return m;
}

//! n x n grid of squares in the plane z = 0, each split into two triangles.
SurfaceMesh planar_grid(int n) {
  SurfaceMesh m;
  std::vector<Vertex> v;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) v.push_back(m.add_vertex({double(i), double(j), 0.0}));
  auto at = [&](int i, int j) { return v[j * (n + 1) + i]; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.add_face(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      m.add_face(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  return m;
}

TEST(LoopSubdivision, CountsAndTopologyOfAClosedMesh) {
  SurfaceMesh m = octahedron();
  const std::size_t v = m.number_of_vertices(), e = m.number_of_edges(), f = m.number_of_faces();
  const SubdivisionStats s = loop_subdivide(m, {.levels = 1});
  EXPECT_EQ(s.vertices_after, v + e);
  EXPECT_EQ(s.faces_after, 4 * f);
  EXPECT_EQ(m.number_of_vertices(), v + e);
  EXPECT_EQ(euler_characteristic(m), 2);
  EXPECT_EQ(genus(m), 0);
  EXPECT_TRUE(m.is_valid(false));
}

TEST(LoopSubdivision, TwoLevelsOfADiscKeepOneBoundaryLoop) {
  SurfaceMesh m = planar_grid(4);
  const std::size_t f = m.number_of_faces();
  (void)loop_subdivide(m, {.levels = 2});
  EXPECT_EQ(m.number_of_faces(), 16 * f);
  EXPECT_TRUE(is_disc(m));
  EXPECT_EQ(boundary_loops(m).size(), 1u);
}

TEST(LoopSubdivision, PlanarMeshStaysPlanar) {
  SurfaceMesh m = planar_grid(5);
  (void)loop_subdivide(m, {.levels = 2});
  for (Vertex v : m.vertices()) EXPECT_NEAR(m.point(v).z(), 0.0, 1e-15);
}

TEST(LoopSubdivision, OctahedronVertexFollowsLoopsVertexMask) {
  // A valence-4 vertex moves to (1 - 4 beta) p + beta * sum(neighbours), with Loop's
  // beta = (5/8 - (3/8 + cos(2 pi / n) / 4)^2) / n. For the octahedron's top vertex (0,0,1)
  // with neighbours on z = 0, the new height is 1 - 4 beta.
  SurfaceMesh m = octahedron();
  (void)loop_subdivide(m, {.levels = 1});
  const double n = 4.0, c = 3.0 / 8.0 + std::cos(2.0 * M_PI / n) / 4.0;
  const double beta = (5.0 / 8.0 - c * c) / n;
  double top = -1.0;
  for (Vertex v : m.vertices()) top = std::max(top, m.point(v).z());
  EXPECT_NEAR(top, 1.0 - 4.0 * beta, 1e-12);
}

TEST(LoopSubdivision, RejectsBadLevels) {
  SurfaceMesh m = octahedron();
  EXPECT_THROW((void)loop_subdivide(m, {.levels = -1}), InputError);
  EXPECT_THROW((void)loop_subdivide(m, {.levels = 9}), InputError);
}

}  // namespace
}  // namespace mercator
