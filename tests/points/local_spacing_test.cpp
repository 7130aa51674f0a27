// Tests of src/points/detail/local_spacing.hpp: the local spacing and plane of every point from
// its neighbours in E, against brute force over the whole cloud.
#include <mercator/param/boundary.hpp>
#include <mercator/points/neighbourhoods.hpp>

#include "points/detail/local_spacing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace mercator::points_detail {
namespace {

//! Points of the wavy sheet z = 0.2 sin(3x) cos(2y) over [-1, 1]^2, in random order.
std::vector<Vec3> wavy_sheet(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> points(n);
  for (Vec3& p : points) {
    const double x = u(rng), y = u(rng);
    p = Vec3(x, y, 0.2 * std::sin(3 * x) * std::cos(2 * y));
  }
  return points;
}

//! The distances from v to every other point (or those closer than `radius`), nearest first.
std::vector<std::pair<double, int>> by_distance(std::span<const Vec3> points, int v,
                                                double radius = 1e300) {
  std::vector<std::pair<double, int>> out;
  for (int w = 0; w < int(points.size()); ++w)
    if (const double d = (points[w] - points[v]).norm(); w != v && d < radius)
      out.push_back({d, w});
  std::sort(out.begin(), out.end());
  return out;
}

//! local_frames over `graph` against brute force: the mean distance to the `count(v)` nearest
//! points of the cloud, and the plane of v and those points.
template <class Count>
void expect_brute_force(std::span<const Vec3> points, const Neighbourhoods& graph, Count count,
                        double radius = 1e300) {
  const LocalFrames frames = local_frames(points, graph);
  const std::vector<double> spacing = local_spacing(points, graph);
  ASSERT_EQ(frames.spacing.size(), points.size());
  ASSERT_EQ(frames.normal.size(), points.size());
  for (int v = 0; v < int(points.size()); ++v) {
    const auto near = by_distance(points, v, radius);
    const int m = count(v, int(near.size()));
    double mean = 0.0;  // 0 for a point alone in its ball
    std::vector<Vec3> plane_points{points[v]};
    for (int i = 0; i < m; ++i) {
      mean += near[i].first / m;
      plane_points.push_back(points[near[i].second]);
    }
    EXPECT_NEAR(frames.spacing[v], mean, 1e-12 * mean) << "point " << v;
    EXPECT_EQ(spacing[v], frames.spacing[v]) << "point " << v;
    if (m >= 2) {  // three points or more span a plane
      EXPECT_GT(std::abs(frames.normal[v].dot(fit_plane(plane_points).normal)), 1.0 - 1e-9)
          << "point " << v;
    }
  }
}

// E of the k nearest points contains every point's 10 nearest (k >= 10): the frames are those of
// the 10 nearest points of the whole cloud, for k = 10 and for k = 16 (more to choose from).
TEST(LocalSpacing, TheTenNearestPointsOfTheCloud) {
  const std::vector<Vec3> points = wavy_sheet(600, 3);
  for (const int k : {10, 16})
    expect_brute_force(points, build_neighbourhoods(points, {NeighbourhoodKind::knn, k, 0.0}),
                       [](int, int) { return kSpacingNeighbours; });
}

// A ball of radius r holds fewer than 10 points at some points and more at others: the mean over
// the nearest 10 of those in the ball, or over all of them where there are fewer.
TEST(LocalSpacing, BallNeighbourhoodsTakeTheNearestTenInTheBall) {
  const std::vector<Vec3> points = wavy_sheet(600, 5);
  const double r = 0.12;
  const Neighbourhoods graph = build_neighbourhoods(points, {NeighbourhoodKind::ball, 10, r});
  int fewer = 0, more = 0;
  for (int v = 0; v < graph.size(); ++v)
    (int(graph.of(v).size()) < kSpacingNeighbours ? fewer : more) += 1;
  ASSERT_GT(fewer, 0);
  ASSERT_GT(more, 0);
  expect_brute_force(
      points, graph, [](int, int in_ball) { return std::min(in_ball, kSpacingNeighbours); }, r);
}

}  // namespace
}  // namespace mercator::points_detail
