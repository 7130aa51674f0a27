// Tests for include/mercator/core/flat_mesh.hpp: the flat arrays agree with the halfedge mesh.
#include <mercator/core/flat_mesh.hpp>
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <numeric>

#include "core/test_meshes.hpp"
#include "test_data.hpp"

namespace mercator {
namespace {

using testing::mesh_from;

void expect_flat_matches(const SurfaceMesh& m) {
  const FlatMesh flat = flatten(m);
  ASSERT_EQ(flat.num_vertices, static_cast<int>(m.number_of_vertices()));
  ASSERT_EQ(flat.num_faces, static_cast<int>(m.number_of_faces()));
  ASSERT_EQ(flat.positions.size(), 3 * m.number_of_vertices());
  ASSERT_EQ(flat.triangles.size(), 3 * m.number_of_faces());
  ASSERT_EQ(flat.adjacency_offsets.size(), m.number_of_vertices() + 1);
  EXPECT_EQ(flat.adjacency_offsets.front(), 0);
  // every edge appears once from each end
  EXPECT_EQ(flat.adjacency.size(), 2 * m.number_of_edges());
  for (Vertex v : m.vertices()) {
    const int i = static_cast<int>(v.idx());
    const Point3& p = m.point(v);
    EXPECT_EQ(flat.position(i), Vec3(p.x(), p.y(), p.z()));
    EXPECT_EQ(flat.on_boundary[i] != 0, m.is_border(v));
    const std::vector<Vertex> ring = one_ring_ccw(m, v);
    ASSERT_EQ(flat.degree(i), static_cast<int>(ring.size()));
    for (std::size_t k = 0; k < ring.size(); ++k)
      EXPECT_EQ(flat.adjacency[flat.adjacency_offsets[i] + k], static_cast<int>(ring[k].idx()));
  }
  for (Face f : m.faces()) {
    const int j = static_cast<int>(f.idx());
    // the corners are the face's vertices in face order (a cyclic rotation of CGAL's order)
    std::vector<int> cgal;
    for (Vertex v : m.vertices_around_face(m.halfedge(f)))
      cgal.push_back(static_cast<int>(v.idx()));
    ASSERT_EQ(cgal.size(), 3u);
    const int* t = &flat.triangles[3 * j];
    bool rotation = false;
    for (int r = 0; r < 3; ++r)
      rotation |= t[0] == cgal[r] && t[1] == cgal[(r + 1) % 3] && t[2] == cgal[(r + 2) % 3];
    EXPECT_TRUE(rotation) << "face " << j;
  }
}

TEST(FlatMesh, ArraysMatchTheHalfedgeMesh) {
  expect_flat_matches(mesh_from(testing::tetrahedron_soup()));
  expect_flat_matches(mesh_from(testing::grid_soup(6, 4)));
  expect_flat_matches(mesh_from(testing::annulus_soup(3, 16)));
  expect_flat_matches(mesh_from(testing::torus_soup(10, 7)));
  expect_flat_matches(mesh_from(testing::read_off_soup(testing::mesh_path("pig.off"))));
  expect_flat_matches(mesh_from(testing::read_off_soup(testing::mesh_path("lion-head.off"))));
  // large enough (>= 20000 vertices and faces) for the parallel loops
  expect_flat_matches(mesh_from(testing::grid_soup(200, 150)));
}

TEST(FlatMesh, PlanarDiscTrianglesAreCounterClockwise) {
  const FlatMesh flat = flatten(mesh_from(testing::grid_soup(5, 5)));
  for (int f = 0; f < flat.num_faces; ++f) {
    const Vec3 a = flat.position(flat.triangles[3 * f]);
    const Vec3 b = flat.position(flat.triangles[3 * f + 1]);
    const Vec3 c = flat.position(flat.triangles[3 * f + 2]);
    EXPECT_GT((b - a).cross(c - a).z(), 0.0);
  }
  // boundary rings start and end at the two boundary neighbours
  for (int v = 0; v < flat.num_vertices; ++v) {
    if (!flat.on_boundary[v]) continue;
    const int first = flat.adjacency[flat.adjacency_offsets[v]];
    const int last = flat.adjacency[flat.adjacency_offsets[v + 1] - 1];
    EXPECT_TRUE(flat.on_boundary[first]);
    EXPECT_TRUE(flat.on_boundary[last]);
  }
}

TEST(FlatMesh, IsolatedVertexHasNoNeighbours) {
  PolygonSoup soup = testing::grid_soup(1, 1);
  soup.points.emplace_back(3, 3, 3);
  const FlatMesh flat = flatten(mesh_from(soup));
  EXPECT_EQ(flat.degree(4), 0);
  EXPECT_EQ(flat.on_boundary[4], 1);
  EXPECT_EQ(flat.adjacency_offsets.back(), static_cast<int>(flat.adjacency.size()));
}

// A vertex whose halfedge belongs to another vertex's ring (a corrupted halfedge structure, not
// a file a reader accepts): its walk does not match its edge count, and flatten says so.
TEST(FlatMesh, ThrowsOnACorruptedRing) {
  SurfaceMesh m = mesh_from(testing::grid_soup(4, 4));
  Vertex corner, interior;
  for (Vertex v : m.vertices()) {
    if (m.degree(v) <= 3 && corner == SurfaceMesh::null_vertex()) corner = v;
    if (m.degree(v) == 6 && interior == SurfaceMesh::null_vertex()) interior = v;
  }
  ASSERT_NE(corner, SurfaceMesh::null_vertex());
  ASSERT_NE(interior, SurfaceMesh::null_vertex());
  m.set_halfedge(corner, m.halfedge(interior));
  try {
    (void)flatten(m);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("vertex " + std::to_string(corner.idx())),
              std::string::npos)
        << e.what();
  }
}

TEST(FlatMesh, EmptyMesh) {
  const FlatMesh flat = flatten(SurfaceMesh());
  EXPECT_EQ(flat.num_vertices, 0);
  EXPECT_EQ(flat.num_faces, 0);
  ASSERT_EQ(flat.adjacency_offsets.size(), 1u);
  EXPECT_EQ(flat.adjacency_offsets[0], 0);
}

TEST(FlatMesh, ThrowsOnGarbageAndNonTriangles) {
  SurfaceMesh m = mesh_from(testing::grid_soup(2, 2));
  CGAL::Euler::remove_face(m.halfedge(*m.faces().begin()), m);
  ASSERT_TRUE(m.has_garbage());
  EXPECT_THROW((void)flatten(m), InputError);
  m.collect_garbage();
  EXPECT_NO_THROW((void)flatten(m));

  SurfaceMesh quad;
  const Vertex a = quad.add_vertex(Point3(0, 0, 0)), b = quad.add_vertex(Point3(1, 0, 0));
  const Vertex c = quad.add_vertex(Point3(1, 1, 0)), d = quad.add_vertex(Point3(0, 1, 0));
  quad.add_face(a, b, c, d);
  try {
    (void)flatten(quad);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("face 0"), std::string::npos);
  }
}

}  // namespace
}  // namespace mercator
