// Discrete curvatures (thesis 2.3.1): Gauss-Bonnet, Voronoi areas against nearest-vertex
// sampling and the surface area, flat regions, spheres.
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>
#include <mercator/optimize/curvature.hpp>

#include "optimize/optimize_test_util.hpp"

#include <CGAL/Polygon_mesh_processing/measure.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <numbers>
#include <numeric>

namespace mercator::testing {
namespace {

constexpr double kPi = std::numbers::pi;

double sum(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0);
}

TEST(Curvature, GaussBonnetHoldsExactlyOnClosedMeshes) {
  // Σ_v (2π - Σ α) = 2π|V| - π|T| = 2π χ (thesis 2.3.2).
  for (const char* name : {"eight.off", "elk.off", "fandisk.off", "sphere966.off", "knot1.off"}) {
    const SurfaceMesh mesh = shared_mesh(name);
    const DiscreteCurvatures c = discrete_curvatures(mesh);
    EXPECT_NEAR(sum(c.gauss), 2 * kPi * euler_characteristic(mesh), 1e-9) << name;
  }
}

TEST(Curvature, GaussBonnetWithBoundaryTurningAngles) {
  // With K̄ = π - Σ α at boundary vertices the sum is 2π χ as well.
  for (const char* name : {"nefertiti.off", "head.off", "pig.off", "three_peaks.off"}) {
    const SurfaceMesh mesh = shared_mesh(name);
    const DiscreteCurvatures c = discrete_curvatures(mesh);
    EXPECT_NEAR(sum(c.gauss), 2 * kPi * euler_characteristic(mesh), 1e-9) << name;
    for (Vertex v : boundary_vertices(mesh)) EXPECT_EQ(c.on_boundary[v.idx()], 1);
  }
}

TEST(Curvature, VoronoiAreasSumToTheSurfaceArea) {
  for (const char* name : {"fandisk.off", "lion-head.off", "elephant.off", "nefertiti.off"}) {
    const SurfaceMesh mesh = shared_mesh(name);
    const DiscreteCurvatures c = discrete_curvatures(mesh);
    const double area = CGAL::Polygon_mesh_processing::area(mesh);
    EXPECT_NEAR(sum(c.voronoi_area), area, 1e-11 * area) << name;
    EXPECT_GE(*std::min_element(c.voronoi_area.begin(), c.voronoi_area.end()), 0.0) << name;
  }
}

TEST(Curvature, ObtuseTriangleCellsAreTheRightTrianglesOfFigure217) {
  // Obtuse at A: S_B is the right triangle B, midpoint of AB, (1, 1/3): area 1/6; S_C = 1/8.
  const auto s = voronoi_corner_areas({0, 0, 0}, {2, 0, 0}, {-1, 1, 0});
  EXPECT_NEAR(s[1], 1.0 / 6.0, 1e-15);
  EXPECT_NEAR(s[2], 1.0 / 8.0, 1e-15);
  EXPECT_NEAR(s[0], 1.0 - 1.0 / 6.0 - 1.0 / 8.0, 1e-15);
  // Equilateral: a third each.
  const auto e = voronoi_corner_areas({0, 0, 0}, {1, 0, 0}, {0.5, std::sqrt(3.0) / 2, 0});
  for (double x : e) EXPECT_NEAR(x, std::sqrt(3.0) / 12.0, 1e-15);
}

TEST(Curvature, VoronoiCornerAreasMatchNearestVertexSampling) {
  // Independent: the area of the points of the triangle nearest to each corner, by sampling.
  const std::vector<std::array<Vec3, 3>> triangles = {
      {Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(1, 2, 0)},       // acute
      {Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(0.5, 0.6, 0)},   // obtuse at the third corner
      {Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(2, 1.5, 0)},     // right angle
      {Vec3(1, 2, 3), Vec3(0, 1, -1), Vec3(2, -0.5, 0.5)}  // in 3D
  };
  for (const auto& t : triangles) {
    const auto s = voronoi_corner_areas(t[0], t[1], t[2]);
    const double area = 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).norm();
    std::array<double, 3> count{};
    const int n = 600;
    int total = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j) {
        const double u = (i + 1.0 / 3.0) / n, v = (j + 1.0 / 3.0) / n;
        const Vec3 p = t[0] + u * (t[1] - t[0]) + v * (t[2] - t[0]);
        int best = 0;
        for (int k = 1; k < 3; ++k)
          if ((p - t[k]).squaredNorm() < (p - t[best]).squaredNorm()) best = k;
        ++count[best];
        ++total;
      }
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(s[k], area * count[k] / total, 5e-3 * area) << k;
  }
}

//! A perturbed planar grid, rotated out of the coordinate planes.
SurfaceMesh tilted_grid(int n) {
  SurfaceMesh m;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  const Vec3 u = Vec3(1, 2, 0.5).normalized(), w = u.cross(Vec3(0, 0, 1)).normalized();
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      const bool inner = i > 0 && j > 0 && i < n && j < n;
      const double x = i + (inner ? jitter(rng) : 0.0), y = j + (inner ? jitter(rng) : 0.0);
      const Vec3 p = x * u + y * w + Vec3(3, -1, 2);
      m.add_vertex(Point3(p.x(), p.y(), p.z()));
    }
  auto id = [n](int i, int j) {
    return Vertex(static_cast<SurfaceMesh::size_type>(i * (n + 1) + j));
  };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      m.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      m.add_face(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  return m;
}

TEST(Curvature, FlatRegionHasZeroMeanAndGaussCurvature) {
  const SurfaceMesh m = tilted_grid(12);
  const DiscreteCurvatures c = discrete_curvatures(m);
  for (Vertex v : interior_vertices(m)) {
    EXPECT_NEAR(c.mean_abs[v.idx()], 0.0, 1e-12);
    EXPECT_NEAR(c.gauss[v.idx()], 0.0, 1e-12);
  }
  // The boundary of the square turns by π/2 at the corners and 0 elsewhere.
  EXPECT_NEAR(c.gauss[0], kPi / 2, 1e-12);
  EXPECT_NEAR(c.gauss[5], 0.0, 1e-12);
}

TEST(Curvature, SphereHasMeanCurvatureOneOverRadius) {
  const double r = 2.5;
  const SurfaceMesh m = icosphere(3, r);  // 642 vertices
  const DiscreteCurvatures c = discrete_curvatures(m);
  for (Vertex v : m.vertices()) {
    EXPECT_NEAR(c.mean_abs_density(v.idx()), 1.0 / r, 0.02 / r);
    EXPECT_NEAR(c.gauss_density(v.idx()), 1.0 / (r * r), 0.03 / (r * r));
  }
  EXPECT_NEAR(sum(c.mean_abs), 4 * kPi * r, 0.01 * 4 * kPi * r);  // ∫|H| = 4π r² / r
  // Random samples of the sphere, triangulated by their convex hull: H ≈ 1/r on average.
  const SurfaceMesh hull = ellipsoid_hull(2000, 3, r, r, r);
  const DiscreteCurvatures h = discrete_curvatures(hull);
  EXPECT_NEAR(sum(h.mean_abs), 4 * kPi * r, 0.02 * 4 * kPi * r);
  std::vector<double> density;
  for (Vertex v : hull.vertices()) density.push_back(h.mean_abs_density(v.idx()));
  std::nth_element(density.begin(), density.begin() + density.size() / 2, density.end());
  EXPECT_NEAR(density[density.size() / 2], 1.0 / r, 0.05 / r);
}

TEST(Curvature, FlatArraysAndSurfaceMeshAgree) {
  const SurfaceMesh m = shared_mesh("nefertiti.off");
  std::vector<double> positions;
  for (Vertex v : m.vertices())
    for (int k = 0; k < 3; ++k) positions.push_back(m.point(v)[k]);
  std::vector<int> triangles;
  for (Face f : m.faces())
    for (Vertex v : CGAL::vertices_around_face(m.halfedge(f), m))
      triangles.push_back(static_cast<int>(v.idx()));
  const DiscreteCurvatures a = discrete_curvatures(positions, triangles),
                           b = discrete_curvatures(m);
  for (std::size_t v = 0; v < a.gauss.size(); ++v) {
    EXPECT_NEAR(a.gauss[v], b.gauss[v], 1e-12);
    EXPECT_NEAR(a.mean_abs[v], b.mean_abs[v], 1e-12);
    EXPECT_NEAR(a.voronoi_area[v], b.voronoi_area[v], 1e-12);
  }
}

TEST(Curvature, RejectsBadFlatInput) {
  const std::vector<double> p = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1};
  EXPECT_THROW((void)discrete_curvatures(p, {0, 1, 7}), InputError);           // range
  EXPECT_THROW((void)discrete_curvatures(p, {0, 1, 2, 0, 1, 3}), InputError);  // orientation
  EXPECT_THROW((void)discrete_curvatures(p, {0, 1, 2, 1, 0, 3, 0, 1, 4}),
               InputError);                                        // 3 at (0, 1)
  EXPECT_THROW((void)discrete_curvatures(p, {0, 1}), InputError);  // size
  std::vector<double> nan = p;
  nan[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)discrete_curvatures(nan, {0, 1, 2}), InputError);
  SurfaceMesh quad;
  std::vector<Vertex> v;
  for (int i = 0; i < 4; ++i) v.push_back(quad.add_vertex(Point3(i % 2, i / 2, 0)));
  quad.add_face(v[0], v[1], v[3], v[2]);
  EXPECT_THROW((void)discrete_curvatures(quad), InputError);
}

}  // namespace
}  // namespace mercator::testing
