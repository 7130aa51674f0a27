// Tests for include/mercator/core/topology.hpp on procedural shapes with known topology and on the
// shared meshes (whose topology is listed in ../shared/data/README.md).
#include <mercator/core/polygon_soup.hpp>
#include <mercator/core/topology.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "core/test_meshes.hpp"
#include "test_data.hpp"

namespace mercator {
namespace {

using testing::annulus_soup;
using testing::cube_soup;
using testing::grid_soup;
using testing::mesh_from;
using testing::tetrahedron_soup;
using testing::torus_soup;

//! Signed area (shoelace) of a loop projected to the xy plane.
double signed_area_xy(const SurfaceMesh& m, const BoundaryLoop& loop) {
  double a = 0.0;
  const std::size_t n = loop.vertices.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Point3& p = m.point(loop.vertices[i]);
    const Point3& q = m.point(loop.vertices[(i + 1) % n]);
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

//! The halfedge from a to b, or null.
Halfedge find_halfedge(const SurfaceMesh& m, Vertex a, Vertex b) {
  for (Halfedge h : m.halfedges_around_target(m.halfedge(a)))
    if (m.source(h) == b) return m.opposite(h);
  return m.null_halfedge();
}

//! Checks the documented contract of one_ring_ccw against the faces of the mesh.
void expect_rings_match_faces(const SurfaceMesh& m) {
  for (Vertex v : m.vertices()) {
    const std::vector<Vertex> ring = one_ring_ccw(m, v);
    ASSERT_EQ(ring.size(), m.degree(v)) << "vertex " << v.idx();
    const std::set<Vertex> unique(ring.begin(), ring.end());
    EXPECT_EQ(unique.size(), ring.size());
    const bool border = m.is_border(v);
    const std::size_t n = ring.size();
    const std::size_t spans = border ? n - 1 : n;
    for (std::size_t i = 0; i < spans; ++i) {
      // (v, ring[i], ring[i+1]) is a face in this orientation: the halfedge v -> ring[i] has a
      // face whose next halfedge ends at ring[i+1].
      const Halfedge h = find_halfedge(m, v, ring[i]);
      ASSERT_NE(h, m.null_halfedge());
      ASSERT_FALSE(m.is_border(h)) << "vertex " << v.idx() << " position " << i;
      EXPECT_EQ(m.target(m.next(h)), ring[(i + 1) % n]);
    }
    if (border) {
      // ring.back() -> ring.front() is the gap: both edges are boundary edges.
      const Halfedge back = find_halfedge(m, v, ring.back());
      const Halfedge front = find_halfedge(m, v, ring.front());
      EXPECT_TRUE(m.is_border(back));
      EXPECT_TRUE(m.is_border(m.opposite(front)));
    }
  }
}

TEST(Topology, TetrahedronAndCubeAreClosedSpheres) {
  for (const PolygonSoup& soup : {tetrahedron_soup(), cube_soup()}) {
    const SurfaceMesh m = mesh_from(soup);
    EXPECT_EQ(euler_characteristic(m), 2);
    EXPECT_EQ(genus(m), 0);
    EXPECT_TRUE(boundary_loops(m).empty());
    EXPECT_EQ(connected_components(m), 1);
    EXPECT_FALSE(is_disc(m));
    EXPECT_TRUE(boundary_vertices(m).empty());
    EXPECT_EQ(interior_vertices(m).size(), soup.points.size());
    expect_rings_match_faces(m);
  }
}

TEST(Topology, GridDiscLoopRunsCounterClockwise) {
  const int nx = 5, ny = 3;
  const double dx = 0.5, dy = 2.0;
  const SurfaceMesh m = mesh_from(grid_soup(nx, ny, dx, dy));
  EXPECT_EQ(euler_characteristic(m), 1);
  EXPECT_EQ(genus(m), 0);
  EXPECT_TRUE(is_disc(m));
  const auto loops = boundary_loops(m);
  ASSERT_EQ(loops.size(), 1u);
  const BoundaryLoop& loop = loops[0];
  ASSERT_EQ(loop.vertices.size(), static_cast<std::size_t>(2 * (nx + ny)));
  EXPECT_NEAR(loop.length, 2 * (nx * dx + ny * dy), 1e-12);
  // mesh to the left: a counter-clockwise loop around the rectangle, enclosing all of it
  EXPECT_NEAR(signed_area_xy(m, loop), nx * dx * ny * dy, 1e-12);
  const std::size_t n = loop.vertices.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Halfedge h = loop.halfedges[i];
    EXPECT_TRUE(m.is_border(h));
    EXPECT_EQ(m.source(h), loop.vertices[i]);
    EXPECT_EQ(m.target(h), loop.vertices[(i + n - 1) % n]);
    // the edge to the next loop vertex has the mesh on its left: it carries a face
    const Halfedge forward = find_halfedge(m, loop.vertices[i], loop.vertices[(i + 1) % n]);
    ASSERT_NE(forward, m.null_halfedge());
    EXPECT_FALSE(m.is_border(forward));
  }
  EXPECT_EQ(boundary_vertices(m).size(), n);
  EXPECT_EQ(interior_vertices(m).size(), static_cast<std::size_t>((nx - 1) * (ny - 1)));
  for (Vertex v : boundary_vertices(m)) {
    const Point3& p = m.point(v);
    const bool on_rim = std::abs(p.x()) < 1e-12 || std::abs(p.y()) < 1e-12 ||
                        std::abs(p.x() - nx * dx) < 1e-12 || std::abs(p.y() - ny * dy) < 1e-12;
    EXPECT_TRUE(on_rim);
  }
  expect_rings_match_faces(m);
}

TEST(Topology, OneRingIsAngularlyCounterClockwiseInThePlane) {
  const SurfaceMesh m = mesh_from(grid_soup(4, 4));
  for (Vertex v : m.vertices()) {
    const auto ring = one_ring_ccw(m, v);
    const Point3& c = m.point(v);
    const std::size_t spans = m.is_border(v) ? ring.size() - 1 : ring.size();
    for (std::size_t i = 0; i < spans; ++i) {
      const Point3& a = m.point(ring[i]);
      const Point3& b = m.point(ring[(i + 1) % ring.size()]);
      const double cross = (a.x() - c.x()) * (b.y() - c.y()) - (a.y() - c.y()) * (b.x() - c.x());
      EXPECT_GT(cross, 0.0);
    }
    if (!m.is_border(v)) {
      // the angles of an interior ring sum to one full turn
      double turn = 0.0;
      for (std::size_t i = 0; i < ring.size(); ++i) {
        const Point3& a = m.point(ring[i]);
        const Point3& b = m.point(ring[(i + 1) % ring.size()]);
        turn += std::atan2((a.x() - c.x()) * (b.y() - c.y()) - (a.y() - c.y()) * (b.x() - c.x()),
                           (a.x() - c.x()) * (b.x() - c.x()) + (a.y() - c.y()) * (b.y() - c.y()));
      }
      EXPECT_NEAR(turn, 2 * std::numbers::pi, 1e-12);
    }
  }
}

TEST(Topology, AnnulusHasTwoLoopsOuterFirst) {
  const int sectors = 24;
  const double r0 = 1.0, r1 = 2.0;
  const SurfaceMesh m = mesh_from(annulus_soup(3, sectors, r0, r1));
  EXPECT_EQ(euler_characteristic(m), 0);
  EXPECT_EQ(genus(m), 0);
  EXPECT_FALSE(is_disc(m));
  const auto loops = boundary_loops(m);
  ASSERT_EQ(loops.size(), 2u);
  const double side = 2.0 * std::sin(std::numbers::pi / sectors);  // chord of the unit circle
  EXPECT_NEAR(loops[0].length, sectors * side * r1, 1e-12);
  EXPECT_NEAR(loops[1].length, sectors * side * r0, 1e-12);
  // regular polygon area (k/2) r^2 sin(2 pi / k); the inner loop runs clockwise (mesh on its left)
  const double unit_area = 0.5 * sectors * std::sin(2 * std::numbers::pi / sectors);
  EXPECT_NEAR(signed_area_xy(m, loops[0]), unit_area * r1 * r1, 1e-12);
  EXPECT_NEAR(signed_area_xy(m, loops[1]), -unit_area * r0 * r0, 1e-12);
  for (const auto& loop : loops)
    for (Vertex v : loop.vertices) {
      const Point3& p = m.point(v);
      const double r = std::hypot(p.x(), p.y());
      EXPECT_TRUE(std::abs(r - r0) < 1e-12 || std::abs(r - r1) < 1e-12);
    }
  expect_rings_match_faces(m);
}

TEST(Topology, TorusHasGenusOne) {
  const SurfaceMesh m = mesh_from(torus_soup(12, 8));
  EXPECT_EQ(euler_characteristic(m), 0);
  EXPECT_EQ(genus(m), 1);
  EXPECT_TRUE(boundary_loops(m).empty());
  EXPECT_EQ(connected_components(m), 1);
  EXPECT_FALSE(is_disc(m));
  expect_rings_match_faces(m);
}

TEST(Topology, ComponentsSumGenusAndCountIsolatedVertices) {
  // torus + tetrahedron + disc + an isolated vertex
  PolygonSoup soup = torus_soup(8, 6);
  auto append = [&soup](const PolygonSoup& part) {
    const int base = static_cast<int>(soup.points.size());
    for (const Point3& p : part.points) soup.points.emplace_back(p.x() + 10, p.y(), p.z());
    for (auto t : part.triangles) soup.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  };
  append(tetrahedron_soup());
  append(grid_soup(2, 2));
  soup.points.emplace_back(-20, 0, 0);
  const SurfaceMesh m = mesh_from(soup);
  std::vector<int> label;
  EXPECT_EQ(connected_components(m, &label), 4);
  ASSERT_EQ(label.size(), m.num_vertices());
  for (Edge e : m.edges()) EXPECT_EQ(label[m.vertex(e, 0).idx()], label[m.vertex(e, 1).idx()]);
  EXPECT_EQ(std::set<int>(label.begin(), label.end()).size(), 4u);
  EXPECT_EQ(label[0], 0);
  EXPECT_NE(label[0], label[48]);  // torus vs tetrahedron
  EXPECT_EQ(genus(m), 1);          // 1 + 0 + 0; the point adds nothing
  EXPECT_EQ(boundary_loops(m).size(), 1u);
  EXPECT_FALSE(is_disc(m));
  // a disc plus an isolated vertex is two components, hence no disc
  PolygonSoup disc = grid_soup(2, 2);
  disc.points.emplace_back(5, 5, 5);
  const SurfaceMesh dm = mesh_from(disc);
  EXPECT_EQ(connected_components(dm), 2);
  EXPECT_EQ(genus(dm), 0);
  EXPECT_FALSE(is_disc(dm));
  EXPECT_TRUE(one_ring_ccw(dm, Vertex(9)).empty());
}

TEST(Topology, BoundingBoxAndEdgeLengthsOfTheCube) {
  const SurfaceMesh m = mesh_from(cube_soup());
  const BoundingBox box = bounding_box(m);
  EXPECT_EQ(box.min, Vec3(0, 0, 0));
  EXPECT_EQ(box.max, Vec3(1, 1, 1));
  EXPECT_DOUBLE_EQ(box.diagonal(), std::sqrt(3.0));
  // 12 unit edges and 6 face diagonals of length sqrt(2)
  const EdgeLengthStats s = edge_length_stats(m);
  const double r2 = std::sqrt(2.0);
  EXPECT_EQ(s.count, 18u);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, r2);
  EXPECT_NEAR(s.mean, (12 + 6 * r2) / 18, 1e-15);
  EXPECT_DOUBLE_EQ(s.median, 1.0);
  // a two-valued distribution with weights 2/3 and 1/3: stddev = sqrt(p (1 - p)) |a - b|
  EXPECT_NEAR(s.stddev, std::sqrt(2.0 / 9.0) * (r2 - 1), 1e-15);
}

TEST(Topology, EdgeLengthMedianOfAnEvenCountAveragesTheMiddle) {
  // corner tetrahedron with legs 1, 2, 3: edges 1, 2, 3, sqrt5, sqrt10, sqrt13
  PolygonSoup soup = tetrahedron_soup();
  soup.points = {Point3(0, 0, 0), Point3(1, 0, 0), Point3(0, 2, 0), Point3(0, 0, 3)};
  const EdgeLengthStats s = edge_length_stats(mesh_from(soup));
  EXPECT_EQ(s.count, 6u);
  EXPECT_NEAR(s.median, 0.5 * (std::sqrt(5.0) + 3.0), 1e-15);
  EXPECT_NEAR(s.mean, (6 + std::sqrt(5.0) + std::sqrt(10.0) + std::sqrt(13.0)) / 6, 1e-15);
}

TEST(Topology, EmptyMesh) {
  const SurfaceMesh m;
  EXPECT_EQ(connected_components(m), 0);
  EXPECT_EQ(euler_characteristic(m), 0);
  EXPECT_FALSE(is_disc(m));
  EXPECT_EQ(edge_length_stats(m).count, 0u);
  EXPECT_EQ(bounding_box(m).diagonal(), 0.0);
}

TEST(Topology, SummaryAgreesWithTheSingleQueries) {
  for (const PolygonSoup& soup : {annulus_soup(2, 10), torus_soup(6, 5), grid_soup(3, 3)}) {
    const SurfaceMesh m = mesh_from(soup);
    const TopologySummary s = summarize_topology(m);
    EXPECT_EQ(s.vertices, m.number_of_vertices());
    EXPECT_EQ(s.edges, m.number_of_edges());
    EXPECT_EQ(s.faces, m.number_of_faces());
    EXPECT_EQ(s.components, connected_components(m));
    EXPECT_EQ(s.euler_characteristic, euler_characteristic(m));
    EXPECT_EQ(s.genus, genus(m));
    EXPECT_EQ(s.is_disc, is_disc(m));
    const auto loops = boundary_loops(m);
    ASSERT_EQ(s.boundary_loop_lengths.size(), loops.size());
    for (std::size_t i = 0; i < loops.size(); ++i)
      EXPECT_EQ(s.boundary_loop_lengths[i], loops[i].length);
  }
}

TEST(Topology, SharedMeshesMatchTheirListedTopology) {
  for (const auto& entry : testing::shared_meshes()) {
    SCOPED_TRACE(entry.name);
    const SurfaceMesh m = mesh_from(testing::read_off_soup(testing::mesh_path(entry.name)));
    const TopologySummary s = summarize_topology(m);
    EXPECT_EQ(s.vertices, entry.vertices);
    EXPECT_EQ(s.faces, entry.faces);
    EXPECT_EQ(s.boundary_loop_lengths.size(), static_cast<std::size_t>(entry.loops));
    EXPECT_EQ(s.genus, entry.genus);
    EXPECT_EQ(s.is_disc, entry.loops == 1 && entry.genus == 0 && s.components == 1);
    EXPECT_TRUE(std::is_sorted(s.boundary_loop_lengths.rbegin(), s.boundary_loop_lengths.rend()));
    // every boundary loop vertex is a boundary vertex, and each appears in exactly one loop
    std::size_t loop_vertices = 0;
    for (const auto& loop : boundary_loops(m)) loop_vertices += loop.vertices.size();
    EXPECT_EQ(loop_vertices, boundary_vertices(m).size());
    if (m.number_of_vertices() < 5000) expect_rings_match_faces(m);
  }
}

}  // namespace
}  // namespace mercator
