// Tests of include/mercator/spline/indirect.hpp (thesis 4.4): interpolation at the knots, the
// natural end conditions along whole edges and F_uuvv = 0 at the corners, exact reproduction of
// bilinear grids, and the control points against a dense solve of the thesis's A C B^t = P.
#include <mercator/error.hpp>
#include <mercator/spline/indirect.hpp>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace mercator {
namespace {

std::vector<Vec3> random_grid(int m, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> coordinate(-1.0, 1.0);
  std::vector<Vec3> grid(static_cast<std::size_t>(m + 1) * (n + 1));
  for (Vec3& p : grid) p = Vec3(coordinate(rng), coordinate(rng), coordinate(rng));
  return grid;
}

//! The thesis's (k+3) x (k+3) matrix A of 4.4: natural end rows (1, -2, 1), interpolation rows
//! (1/6, 4/6, 1/6).
Eigen::MatrixXd thesis_matrix(int k) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(k + 3, k + 3);
  a.row(0).head(3) << 1.0, -2.0, 1.0;
  a.row(k + 2).tail(3) << 1.0, -2.0, 1.0;
  for (int r = 0; r <= k; ++r) a.row(r + 1).segment(r, 3) << 1.0 / 6, 4.0 / 6, 1.0 / 6;
  return a;
}

TEST(InterpolateGrid, KnotsAndDomainAreTheThesisOnes) {
  const auto s = interpolate_grid(5, 3, random_grid(5, 3, 1));
  ASSERT_EQ(s.size_u, 8);
  ASSERT_EQ(s.size_v, 6);
  ASSERT_EQ(s.knots_u.size(), 12u);
  ASSERT_EQ(s.knots_v.size(), 10u);
  for (std::size_t k = 0; k < s.knots_u.size(); ++k) EXPECT_EQ(s.knots_u[k], -3.0 + k);
  for (std::size_t k = 0; k < s.knots_v.size(); ++k) EXPECT_EQ(s.knots_v[k], -3.0 + k);
  EXPECT_EQ(s.u_min(), 0.0);
  EXPECT_EQ(s.u_max(), 5.0);
  EXPECT_EQ(s.v_min(), 0.0);
  EXPECT_EQ(s.v_max(), 3.0);
}

class InterpolateGridSizes : public ::testing::TestWithParam<std::pair<int, int>> {};

TEST_P(InterpolateGridSizes, HitsEveryGridPoint) {
  const auto [m, n] = GetParam();
  const auto grid = random_grid(m, n, 7);
  const auto s = interpolate_grid(m, n, grid);
  for (int r = 0; r <= m; ++r)
    for (int c = 0; c <= n; ++c)
      EXPECT_LT((evaluate(s, r, c) - grid[r * (n + 1) + c]).norm(), 1e-12) << r << ", " << c;
}

TEST_P(InterpolateGridSizes, NaturalEndConditionsAlongTheWholeEdges) {
  const auto [m, n] = GetParam();
  const auto s = interpolate_grid(m, n, random_grid(m, n, 11));
  for (int k = 0; k <= 40; ++k) {
    const double u = m * k / 40.0, v = n * k / 40.0;
    EXPECT_LT(evaluate_derivatives(s, 0.0, v).f_uu.norm(), 1e-11) << v;
    EXPECT_LT(evaluate_derivatives(s, m, v).f_uu.norm(), 1e-11) << v;
    EXPECT_LT(evaluate_derivatives(s, u, 0.0).f_vv.norm(), 1e-11) << u;
    EXPECT_LT(evaluate_derivatives(s, u, n).f_vv.norm(), 1e-11) << u;
  }
}

TEST_P(InterpolateGridSizes, CornerTwistConditionsHold) {
  // F_uuvv at a corner knot is the tensor second difference (1, -2, 1) x (1, -2, 1) of the 3 x 3
  // control points next to it (N_i'' at a knot of the unit-spaced vector is 1, -2, 1).
  const auto [m, n] = GetParam();
  const auto s = interpolate_grid(m, n, random_grid(m, n, 13));
  const double w[3] = {1.0, -2.0, 1.0};
  for (const int i0 : {0, s.size_u - 3})
    for (const int j0 : {0, s.size_v - 3}) {
      Vec3 f_uuvv = Vec3::Zero();
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) f_uuvv += w[a] * w[b] * s.control(i0 + a, j0 + b);
      EXPECT_LT(f_uuvv.norm(), 1e-12) << i0 << ", " << j0;
    }
}

TEST_P(InterpolateGridSizes, ControlPointsSolveTheThesisSystemDensely) {
  // C = A^-1 P B^-t with the zero-padded P of thesis 4.4, by Eigen's dense LU.
  const auto [m, n] = GetParam();
  const auto grid = random_grid(m, n, 17);
  const auto s = interpolate_grid(m, n, grid);
  const Eigen::MatrixXd a_inv = thesis_matrix(m).inverse(), b_inv = thesis_matrix(n).inverse();
  for (int d = 0; d < 3; ++d) {
    Eigen::MatrixXd p = Eigen::MatrixXd::Zero(m + 3, n + 3);
    for (int r = 0; r <= m; ++r)
      for (int c = 0; c <= n; ++c) p(r + 1, c + 1) = grid[r * (n + 1) + c][d];
    const Eigen::MatrixXd control = a_inv * p * b_inv.transpose();
    for (int i = 0; i < m + 3; ++i)
      for (int j = 0; j < n + 3; ++j) EXPECT_NEAR(s.control(i, j)[d], control(i, j), 1e-11);
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, InterpolateGridSizes,
                         ::testing::Values(std::pair{1, 1}, std::pair{1, 4}, std::pair{2, 2},
                                           std::pair{6, 3}, std::pair{12, 17}, std::pair{40, 40}));

TEST(InterpolateGrid, ReproducesABilinearGridEverywhere) {
  // A bilinear F lies in the spline space and has F_uu = F_vv = F_uuvv = 0: by uniqueness the
  // interpolant is F itself, also between the grid points.
  const int m = 9, n = 6;
  auto bilinear = [](double u, double v) {
    return Vec3(0.5 + 2.0 * u - v + 0.25 * u * v, -1.0 + 0.3 * u + 1.5 * v, 2.0 - u * v);
  };
  std::vector<Vec3> grid;
  for (int r = 0; r <= m; ++r)
    for (int c = 0; c <= n; ++c) grid.push_back(bilinear(r, c));
  const auto s = interpolate_grid(m, n, grid);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    const double u = m * unit(rng), v = n * unit(rng);
    EXPECT_LT((evaluate(s, u, v) - bilinear(u, v)).norm(), 1e-12) << u << ", " << v;
  }
}

TEST(InterpolateGrid, RejectsBadGrids) {
  const auto grid = random_grid(3, 3, 5);
  EXPECT_THROW((void)interpolate_grid(0, 3, grid), InputError);
  EXPECT_THROW((void)interpolate_grid(3, 0, grid), InputError);
  EXPECT_THROW((void)interpolate_grid(3, 2, grid), InputError);  // 16 points for a 4 x 3 grid
  auto bad = grid;
  bad[5].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)interpolate_grid(3, 3, bad), InputError);
  bad[5].y() = std::numeric_limits<double>::infinity();
  EXPECT_THROW((void)interpolate_grid(3, 3, bad), InputError);
}

}  // namespace
}  // namespace mercator
