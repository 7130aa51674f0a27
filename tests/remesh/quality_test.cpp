// measure_remesh_quality on exact small examples: a regular hexagon of six equilateral triangles
// (min angle 60, E_2 = 2, equal sizes, its centre of valence 6) against itself and against a copy
// moved by a known offset (Hausdorff distance both ways = the offset / diagonal).
#include <mercator/error.hpp>
#include <mercator/remesh/quality.hpp>

#include "param/param_test_meshes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace mercator::testing {
namespace {

SurfaceMesh hexagon(double z) {
  std::vector<Vec3> p{{0, 0, z}};
  for (int i = 0; i < 6; ++i)
    p.emplace_back(std::cos(i * std::numbers::pi / 3), std::sin(i * std::numbers::pi / 3), z);
  std::vector<std::array<int, 3>> t;
  for (int i = 0; i < 6; ++i) t.push_back({0, 1 + i, 1 + (i + 1) % 6});
  return make_mesh(p, t);
}

TEST(RemeshQuality, RegularHexagonAgainstItself) {
  const SurfaceMesh h = hexagon(0.0);
  const RemeshQuality q = measure_remesh_quality(h, h);
  EXPECT_NEAR(q.hausdorff_remesh_to_input, 0.0, 1e-15);
  EXPECT_NEAR(q.hausdorff_input_to_remesh, 0.0, 1e-15);
  EXPECT_NEAR(q.min_angle_degrees, 60.0, 1e-9);
  EXPECT_NEAR(q.shape_mean, 2.0, 1e-12);
  EXPECT_NEAR(q.shape_spread, 0.0, 1e-6);
  EXPECT_NEAR(q.relative_size_spread, 0.0, 1e-6);
  EXPECT_DOUBLE_EQ(q.valence6_share, 1.0);
}

TEST(RemeshQuality, OffsetCopyGivesTheOffsetBothWays) {
  const SurfaceMesh a = hexagon(0.0), b = hexagon(0.25);
  // The input's bounding box is 2 x sqrt(3) x 0: diagonal sqrt(7).
  const RemeshQuality q = measure_remesh_quality(a, b);
  EXPECT_NEAR(q.hausdorff_remesh_to_input, 0.25 / std::sqrt(7.0), 1e-12);
  EXPECT_NEAR(q.hausdorff_input_to_remesh, 0.25 / std::sqrt(7.0), 1e-12);
}

TEST(RemeshQuality, ThrowsOnAnEmptyMesh) {
  EXPECT_THROW((void)measure_remesh_quality(SurfaceMesh{}, hexagon(0.0)), InputError);
}

}  // namespace
}  // namespace mercator::testing
