// Tests of include/mercator/param/boundary.hpp: thesis 1.2.5 (chord-length spacing, Thm. 1.1 iv;
// square / rectangle corners and sides; least-squares plane, Prop. 1.3).
#include <mercator/core/flat_mesh.hpp>
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>
#include <mercator/param/boundary.hpp>

#include <gtest/gtest.h>

#include "param_test_meshes.hpp"

#include <array>
#include <cmath>
#include <numbers>

namespace mercator {
namespace {

std::vector<int> loop_of(const SurfaceMesh& m) {
  std::vector<int> out;
  const auto loops = boundary_loops(m);
  for (Vertex v : loops.front().vertices) out.push_back(static_cast<int>(v.idx()));
  return out;
}

double cross2(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double signed_area2(const std::vector<Vec2>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) a += cross2(p[i], p[(i + 1) % p.size()]);
  return a;
}

TEST(Boundary, CircleChordLengthSpacingIsProportionalToArcLength) {
  const SurfaceMesh m = testing::load("lion-head.off");
  const FlatMesh f = flatten(m);
  const std::vector<int> loop = loop_of(m);
  const BoundaryParameterization b = map_boundary(f, loop, {.map = BoundaryMap::circle});
  const int n = static_cast<int>(loop.size());
  double length = 0;
  for (int i = 0; i < n; ++i)
    length += (f.position(loop[(i + 1) % n]) - f.position(loop[i])).norm();
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(b.uv[i].norm(), 1.0, 1e-14);
    // Thm. 1.1 (iv): alpha_{i+1} - alpha_i = 2 pi |v_{i+1} - v_i| / L, counter-clockwise
    const Vec2 &p = b.uv[i], &q = b.uv[(i + 1) % n];
    const double step = std::atan2(cross2(p, q), p.dot(q));
    const double edge = (f.position(loop[(i + 1) % n]) - f.position(loop[i])).norm();
    EXPECT_NEAR(step, 2 * std::numbers::pi * edge / length, 1e-12);
  }
  EXPECT_GT(signed_area2(b.uv), 0.0);
}

TEST(Boundary, CircleUniformIsEquallySpaced) {
  const SurfaceMesh m = testing::load("nefertiti.off");
  const FlatMesh f = flatten(m);
  const std::vector<int> loop = loop_of(m);
  const BoundaryParameterization b = map_boundary(f, loop, {.map = BoundaryMap::circle_uniform});
  const int n = static_cast<int>(loop.size());
  for (int i = 0; i < n; ++i) {
    const Vec2 &p = b.uv[i], &q = b.uv[(i + 1) % n];
    EXPECT_NEAR(std::atan2(cross2(p, q), p.dot(q)), 2 * std::numbers::pi / n, 1e-12);
  }
}

// Checks the polygon maps: corners exactly on the rectangle's corners, every other vertex on the
// side between its corners, spaced by chord length.
void check_rectangle(const FlatMesh& f, const std::vector<int>& loop,
                     const BoundaryParameterization& b, double a, double h) {
  ASSERT_EQ(b.corners.size(), 4u);
  const Vec2 corner[5] = {{0, 0}, {a, 0}, {a, h}, {0, h}, {0, 0}};
  const int n = static_cast<int>(loop.size());
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(b.uv[b.corners[k]], corner[k]) << "corner " << k;  // exactly
    const int start = b.corners[k], stop = k < 3 ? b.corners[k + 1] : b.corners[0] + n;
    double arc = 0;
    for (int i = start; i < stop; ++i)
      arc += (f.position(loop[(i + 1) % n]) - f.position(loop[i % n])).norm();
    const double side = (corner[k + 1] - corner[k]).norm();
    double s = 0;
    for (int i = start; i < stop; ++i) {
      const Vec2 expected = corner[k] + (s / arc) * (corner[k + 1] - corner[k]);
      EXPECT_LT((b.uv[i % n] - expected).norm(), 1e-12 * std::max(1.0, side));
      s += (f.position(loop[(i + 1) % n]) - f.position(loop[i % n])).norm();
    }
  }
}

TEST(Boundary, SquareCornersAndChordLengthSides) {
  const SurfaceMesh m = testing::load("lion-head.off");
  const FlatMesh f = flatten(m);
  const std::vector<int> loop = loop_of(m);
  for (CornerRule rule : {CornerRule::angle, CornerRule::distance}) {
    const BoundaryParameterization b =
        map_boundary(f, loop, {.map = BoundaryMap::square, .corner_rule = rule});
    check_rectangle(f, loop, b, 1.0, 1.0);
    EXPECT_GT(signed_area2(b.uv), 0.0);
  }
}

TEST(Boundary, AngleRuleFindsTheCornersOfAPlanarRectangle) {
  // A 2 x 1 planar grid: the four 90-degree corners have the smallest inner angles; its
  // rectangle boundary is the identity up to a rigid motion, with sides 2 and 1.
  const auto planar = testing::jittered_grid(8, 4, 0.2, 5, [](int, int) { return false; });
  const SurfaceMesh m = testing::make_mesh(planar.points, planar.triangles);
  const FlatMesh f = flatten(m);
  const std::vector<int> loop = loop_of(m);
  const BoundaryParameterization b = map_boundary(f, loop, {.map = BoundaryMap::rectangle});
  ASSERT_EQ(b.corners.size(), 4u);
  for (int c : b.corners) {
    const Vec3 p = f.position(loop[c]);
    EXPECT_TRUE((p.x() == 0 || p.x() == 2) && (p.y() == 0 || p.y() == 1)) << p.transpose();
  }
  std::vector<Vec3> ref;
  for (int v : loop) ref.push_back(f.position(v));
  EXPECT_LT(testing::rigid_distance(b.uv, ref), 1e-12);
  EXPECT_NEAR(std::max(b.width, b.height), 2.0, 1e-12);
  EXPECT_NEAR(std::min(b.width, b.height), 1.0, 1e-12);
}

TEST(Boundary, RectangleSidesAreMeansOfOppositeArcs) {
  const SurfaceMesh m = testing::load("three_peaks.off");
  const FlatMesh f = flatten(m);
  const std::vector<int> loop = loop_of(m);
  const BoundaryParameterization b =
      map_boundary(f, loop, {.map = BoundaryMap::rectangle, .corner_rule = CornerRule::distance});
  ASSERT_EQ(b.corners.size(), 4u);
  const int n = static_cast<int>(loop.size());
  double arc[4];
  for (int k = 0; k < 4; ++k) {
    arc[k] = 0;
    const int stop = k < 3 ? b.corners[k + 1] : b.corners[0] + n;
    for (int i = b.corners[k]; i < stop; ++i)
      arc[k] += (f.position(loop[(i + 1) % n]) - f.position(loop[i % n])).norm();
  }
  EXPECT_NEAR(b.width, 0.5 * (arc[0] + arc[2]), 1e-12 * b.width);
  EXPECT_NEAR(b.height, 0.5 * (arc[1] + arc[3]), 1e-12 * b.height);
  check_rectangle(f, loop, b, b.width, b.height);
}

TEST(Boundary, DistanceRuleSpreadsCornersEvenly) {
  const SurfaceMesh m = testing::load("lion-head.off");
  const FlatMesh f = flatten(m);
  const std::vector<int> loop = loop_of(m);
  const BoundaryParameterization b =
      map_boundary(f, loop, {.map = BoundaryMap::square, .corner_rule = CornerRule::distance});
  const int n = static_cast<int>(loop.size());
  std::vector<double> s(n + 1, 0);
  double longest = 0;
  for (int i = 0; i < n; ++i) {
    const double e = (f.position(loop[(i + 1) % n]) - f.position(loop[i])).norm();
    s[i + 1] = s[i] + e;
    longest = std::max(longest, e);
  }
  for (int k = 0; k < 4; ++k) EXPECT_LE(std::abs(s[b.corners[k]] - k * s[n] / 4), longest);
}

TEST(Boundary, GivenCornersAreUsed) {
  const SurfaceMesh m = testing::load("nefertiti.off");
  const FlatMesh f = flatten(m);
  const std::vector<int> loop = loop_of(m);
  const int n = static_cast<int>(loop.size());
  ASSERT_GE(n, 8);
  const int c[4] = {n / 8, n / 3, n / 2, 4 * n / 5};
  const std::vector<int> ids{loop[c[2]], loop[c[0]], loop[c[3]], loop[c[1]]};  // any order
  const BoundaryParameterization b =
      map_boundary(f, loop, {.map = BoundaryMap::square, .corners = ids});
  EXPECT_EQ(b.corners, (std::vector<int>{c[0], c[1], c[2], c[3]}));
  check_rectangle(f, loop, b, 1.0, 1.0);
}

TEST(Boundary, InvalidCornersThrow) {
  const SurfaceMesh m = testing::load("nefertiti.off");
  const FlatMesh f = flatten(m);
  const std::vector<int> loop = loop_of(m);
  int interior = 0;
  while (f.on_boundary[interior]) ++interior;
  auto square = [&](std::vector<int> c) {
    return BoundaryOptions{.map = BoundaryMap::square, .corners = std::move(c)};
  };
  EXPECT_THROW((void)map_boundary(f, loop, square({loop[0], loop[5], loop[9]})), InputError);
  EXPECT_THROW((void)map_boundary(f, loop, square({loop[0], loop[5], loop[9], interior})),
               InputError);
  EXPECT_THROW((void)map_boundary(f, loop, square({loop[0], loop[5], loop[9], loop[5]})),
               InputError);
  EXPECT_THROW(
      (void)map_boundary(
          f, loop, {.map = BoundaryMap::circle, .corners = {loop[0], loop[1], loop[2], loop[3]}}),
      InputError);
  EXPECT_THROW((void)map_boundary(f, std::vector<int>{loop[0], loop[1]}), InputError);
  EXPECT_THROW((void)map_boundary(f, std::vector<int>{0, 1, f.num_vertices}), InputError);
  EXPECT_THROW((void)map_boundary(f, std::vector<int>{loop[0], loop[1], loop[2]},
                                  {.map = BoundaryMap::square}),
               InputError);
}

TEST(Boundary, ProjectReproducesAPlanarBoundaryCounterClockwise) {
  const auto planar = testing::l_shape(5, 11);
  for (bool reversed : {false, true}) {
    // the same domain rotated into 3D, with either face orientation
    auto tris = planar.triangles;
    if (reversed)
      for (auto& t : tris) std::swap(t[1], t[2]);
    const SurfaceMesh m = testing::make_mesh(testing::rotated_into_3d(planar.points), tris);
    const FlatMesh f = flatten(m);
    const std::vector<int> loop = loop_of(m);
    const BoundaryParameterization b = map_boundary(f, loop, {.map = BoundaryMap::project});
    EXPECT_GT(signed_area2(b.uv), 0.0);
    std::vector<Vec3> ref;
    for (int v : loop) {
      Vec3 p = planar.points[v];
      if (reversed) p.y() = -p.y();  // the loop runs clockwise in the original plane
      ref.push_back(p);
    }
    EXPECT_LT(testing::rigid_distance(b.uv, ref), 1e-12);
  }
}

TEST(Boundary, FitPlaneIsTheLeastSquaresPlane) {
  // Prop. 1.3: the normal minimizes sum dist^2 and the centroid lies in the plane.
  std::vector<Vec3> pts;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.05);
  const Vec3 n0 = Vec3(1, -2, 0.5).normalized();
  const Vec3 e1 = n0.unitOrthogonal(), e2 = n0.cross(e1);
  for (int i = 0; i < 200; ++i)
    pts.push_back(3 * std::cos(i) * e1 + 2 * std::sin(1.7 * i) * e2 + noise(rng) * n0 +
                  Vec3(1, 2, 3));
  const LeastSquaresPlane plane = fit_plane(pts);
  auto energy = [&](const Vec3& n, const Vec3& c) {
    double e = 0;
    for (const Vec3& p : pts) e += std::pow((p - c).dot(n), 2);
    return e;
  };
  const double best = energy(plane.normal, plane.centroid);
  EXPECT_GT(std::abs(plane.normal.dot(n0)), 0.99);
  for (int i = 0; i < 50; ++i) {
    const Vec3 n =
        (plane.normal + 0.05 * Vec3(std::cos(i), std::sin(2 * i), std::cos(3 * i))).normalized();
    EXPECT_GE(energy(n, plane.centroid), best);
    EXPECT_GE(energy(plane.normal, plane.centroid + 0.01 * n), best * (1 - 1e-12));
  }
  EXPECT_NEAR(plane.axis_u.dot(plane.normal), 0.0, 1e-14);
  EXPECT_NEAR(plane.axis_v.dot(plane.normal), 0.0, 1e-14);
  EXPECT_NEAR(plane.axis_u.cross(plane.axis_v).dot(plane.normal), 1.0, 1e-14);
  EXPECT_THROW((void)fit_plane(std::vector<Vec3>{}), InputError);
}

// A 2 x 2 grid (vertices 0..8, row by row, diagonals from (i, j) to (i+1, j+1)) with an ear
// glued under its bottom edge 0-1 (apex 9 at (0.5, -0.3)).
SurfaceMesh grid_with_an_ear() {
  std::vector<Vec3> p;
  for (int j = 0; j <= 2; ++j)
    for (int i = 0; i <= 2; ++i) p.emplace_back(i, j, 0);
  p.emplace_back(0.5, -0.3, 0);
  return testing::make_mesh(p, {{0, 1, 4},
                                {0, 4, 3},
                                {1, 2, 5},
                                {1, 5, 4},
                                {3, 4, 7},
                                {3, 7, 6},
                                {4, 5, 8},
                                {4, 8, 7},
                                {0, 9, 1}});
}

TEST(Boundary, StraightSideChordsAreTheInteriorEdgesBetweenBoundaryVerticesOfOneSide) {
  const SurfaceMesh m = grid_with_an_ear();
  const FlatMesh f = flatten(m);
  const std::vector<int> loop = loop_of(m);
  // Corners at the grid's corners: the ear's base 0-1 lies on the bottom side (Cor. 1.3 fails
  // for the ear); the chords 1-5 and 3-7 cut the corners 2 and 6, whose two sides differ.
  const BoundaryParameterization grid_corners =
      map_boundary(f, loop, {.map = BoundaryMap::square, .corners = {0, 2, 8, 6}});
  EXPECT_EQ(straight_side_chords(f, grid_corners), (std::vector<std::array<int, 2>>{{0, 1}}));
  // A corner at the apex puts 0 and 1 on two sides.
  const BoundaryParameterization apex_corner =
      map_boundary(f, loop, {.map = BoundaryMap::square, .corners = {9, 2, 8, 6}});
  EXPECT_TRUE(straight_side_chords(f, apex_corner).empty());
  // No corner at 6: the chord 3-7 lies on the side from 7 to 9 (7, 6, 3, 0, 9).
  const BoundaryParameterization no_corner_at_6 =
      map_boundary(f, loop, {.map = BoundaryMap::rectangle, .corners = {9, 2, 8, 7}});
  EXPECT_EQ(straight_side_chords(f, no_corner_at_6), (std::vector<std::array<int, 2>>{{3, 7}}));
  // The circle is strictly convex: nothing to report.
  EXPECT_TRUE(straight_side_chords(f, map_boundary(f, loop, {.map = BoundaryMap::circle})).empty());
}

TEST(Boundary, NamesRoundTrip) {
  for (BoundaryMap b : {BoundaryMap::circle, BoundaryMap::circle_uniform, BoundaryMap::square,
                        BoundaryMap::rectangle, BoundaryMap::project})
    EXPECT_EQ(boundary_map_from_string(to_string(b)), b);
  EXPECT_EQ(corner_rule_from_string("distance"), CornerRule::distance);
  EXPECT_THROW((void)boundary_map_from_string("ellipse"), InputError);
  EXPECT_THROW((void)corner_rule_from_string("random"), InputError);
}

}  // namespace
}  // namespace mercator
