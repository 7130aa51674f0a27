// Tests of the search structures of the surface relaxation (src/remesh/detail/surface_relax.hpp)
// against CGAL's AABB tree on a real mesh.
#include "remesh/detail/surface_relax.hpp"
#include "remesh/remesh_test_util.hpp"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

namespace mercator::remesh_detail {
namespace {

using Primitive = CGAL::AABB_face_graph_triangle_primitive<SurfaceMesh>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

TEST(RemeshTriangleHash, ClosestTriangleAgreesWithTheAabbTreeOnCamel) {
  const SurfaceMesh mesh = testing::load_mesh("camel.off");
  const std::vector<Vec3> points = testing::vertex_points(mesh);
  std::vector<int> tris;
  for (Face f : mesh.faces())
    for (Vertex v : vertices_around_face(mesh.halfedge(f), mesh))
      tris.push_back(static_cast<int>(v.idx()));
  const TriangleHash hash(points, tris);
  Tree tree(faces(mesh).first, faces(mesh).second, mesh);
  const double h = mean_edge_length(points, tris), diag = testing::diagonal(mesh);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> vertex(0, static_cast<int>(points.size()) - 1);
  std::normal_distribution<double> offset(0.0, 1.0);
  // Points near the surface (within a few edges: the snap's queries), far off it and outside
  // the grid's bounding box (the doubling cube and the full scan).
  int within = 0, outside = 0;
  for (double spread : {0.3 * h, 3.0 * h, 0.2 * diag, 2.0 * diag})
    for (int i = 0; i < 300; ++i) {
      const Vec3 p = points[vertex(rng)] + spread * Vec3(offset(rng), offset(rng), offset(rng));
      const double expected = std::sqrt(tree.squared_distance(Point3(p.x(), p.y(), p.z())));
      const auto [t, d] = hash.closest(p);
      ASSERT_GE(t, 0);
      EXPECT_NEAR(d, expected, 1e-12 * diag);
      const int* v = &tris[3 * t];
      EXPECT_NEAR((closest_on_triangle(p, points[v[0]], points[v[1]], points[v[2]]) - p).norm(), d,
                  1e-12 * diag);
      const double r = 0.5 * h;
      const int any = hash.any_within(p, r);
      EXPECT_EQ(any >= 0, expected <= r) << "distance " << expected << ", radius " << r;
      within += any >= 0;
      const double wide = 0.5 * diag;  // more cells than triangles: answered by closest
      EXPECT_EQ(hash.any_within(p, wide) >= 0, expected <= wide);
      outside += expected > 0.5 * diag;
    }
  EXPECT_GT(within, 50);
  EXPECT_GT(outside, 50);
}

// A few triangles far larger than the rest (a flat beside fine fillets) go to the list every
// query scans instead of into thousands of cells each: the answers stay exact (brute force).
TEST(RemeshTriangleHash, LargeTrianglesAmongFineOnesStayExact) {
  const SurfaceMesh mesh = testing::load_mesh("camel.off");
  std::vector<Vec3> points = testing::vertex_points(mesh);
  std::vector<int> tris;
  for (Face f : mesh.faces())
    for (Vertex v : vertices_around_face(mesh.halfedge(f), mesh))
      tris.push_back(static_cast<int>(v.idx()));
  const double diag = testing::diagonal(mesh);
  const int n = static_cast<int>(points.size());
  for (int k = 0; k < 40; ++k) {  // 40 triangles of 0.5-5 diagonals, tilted every way
    const double size = diag * (0.5 + 0.1 * k);
    const Vec3 c = points[(k * 997) % n];
    points.push_back(c + size * Vec3(1, 0.3 * k / 40.0, -0.5));
    points.push_back(c + size * Vec3(-0.4, 1, 0.2 * (k % 3)));
    points.push_back(c + size * Vec3(0.1, -0.7, 1));
    tris.insert(tris.end(), {n + 3 * k, n + 3 * k + 1, n + 3 * k + 2});
  }
  const TriangleHash hash(points, tris);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> vertex(0, n - 1);
  std::normal_distribution<double> offset(0.0, 1.0);
  for (double spread : {0.001 * diag, 0.05 * diag, 1.0 * diag})
    for (int i = 0; i < 60; ++i) {
      const Vec3 p = points[vertex(rng)] + spread * Vec3(offset(rng), offset(rng), offset(rng));
      double expected = std::numeric_limits<double>::infinity();
      for (std::size_t t = 0; 3 * t < tris.size(); ++t) {
        const int* v = &tris[3 * t];
        expected =
            std::min(expected,
                     (closest_on_triangle(p, points[v[0]], points[v[1]], points[v[2]]) - p).norm());
      }
      EXPECT_NEAR(hash.closest(p).second, expected, 1e-12 * diag);
      const double r = 0.002 * diag;
      EXPECT_EQ(hash.any_within(p, r) >= 0, expected <= r);
    }
}

}  // namespace
}  // namespace mercator::remesh_detail
