// Tests of include/mercator/spline/bspline.hpp (thesis 4.2): the explicit pieces of N_0^3 against
// the Cox-de Boor recursion, partition of unity, derivatives against finite differences, linear
// precision (a control grid sampled from an affine map at the Greville abscissae reproduces it) and
// every documented throw.
#include <mercator/error.hpp>
#include <mercator/spline/bspline.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace mercator {
namespace {

// Cox-de Boor recursion (thesis 4.2), independent of the Horner pieces.
double cox_de_boor(const std::vector<double>& t, int i, int k, double u) {
  if (k == 0) return (t[i] <= u && u < t[i + 1]) ? 1.0 : 0.0;
  return (u - t[i]) / (t[i + k] - t[i]) * cox_de_boor(t, i, k - 1, u) +
         (t[i + k + 1] - u) / (t[i + k + 1] - t[i + 1]) * cox_de_boor(t, i + 1, k - 1, u);
}

BSplineSurface random_surface(int m, int n, unsigned seed) {
  BSplineSurface s = make_uniform_bspline(m, n, -0.5, 2.0, 1.0, 1.75);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-1, 1);
  for (Vec3& c : s.control_points) c = Vec3(d(rng), d(rng), d(rng));
  return s;
}

TEST(BSpline, KnotsAreUniformAndSpanTheDomain) {
  const BSplineSurface s = make_uniform_bspline(7, 5, -1.0, 3.0, 2.0, 2.5);
  ASSERT_EQ(s.knots_u.size(), 11u);
  ASSERT_EQ(s.knots_v.size(), 9u);
  EXPECT_DOUBLE_EQ(s.u_min(), -1.0);
  EXPECT_DOUBLE_EQ(s.u_max(), 3.0);
  EXPECT_DOUBLE_EQ(s.v_min(), 2.0);
  EXPECT_DOUBLE_EQ(s.v_max(), 2.5);
  for (std::size_t i = 1; i < s.knots_u.size(); ++i)
    EXPECT_NEAR(s.knots_u[i] - s.knots_u[i - 1], 1.0, 1e-14);
  for (std::size_t i = 1; i < s.knots_v.size(); ++i)
    EXPECT_NEAR(s.knots_v[i] - s.knots_v[i - 1], 0.25, 1e-14);
  EXPECT_EQ(s.control_points.size(), 35u);
}

TEST(BSpline, EvaluateMatchesCoxDeBoorAndPartitionOfUnity) {
  const int m = 7, n = 5;
  BSplineSurface s = make_uniform_bspline(m, n, 0.0, 4.0, -1.0, 1.0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> du(0.0, 4.0), dv(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const double u = du(rng), v = dv(rng);
    // a single control point set to 1 isolates N_i(u) N_j(v)
    const int i = trial % m, j = (trial / m) % n;
    std::fill(s.control_points.begin(), s.control_points.end(), Vec3::Zero());
    s.control_points[i * n + j] = Vec3(1, 2, 3);
    const double expected = cox_de_boor(s.knots_u, i, 3, u) * cox_de_boor(s.knots_v, j, 3, v);
    const Vec3 f = evaluate(s, u, v);
    EXPECT_NEAR(f.x(), expected, 1e-14);
    EXPECT_NEAR(f.z(), 3 * expected, 1e-14);
    // partition of unity: all control points equal gives that point everywhere
    std::fill(s.control_points.begin(), s.control_points.end(), Vec3(1, -2, 0.5));
    const Vec3 g = evaluate(s, u, v);
    EXPECT_NEAR((g - Vec3(1, -2, 0.5)).norm(), 0.0, 1e-14);
  }
}

TEST(BSpline, DerivativesMatchFiniteDifferences) {
  const BSplineSurface s = random_surface(8, 6, 11);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> du(-0.4, 1.9), dv(1.05, 1.7);
  const double h = 1e-5;
  for (int trial = 0; trial < 100; ++trial) {
    const double u = du(rng), v = dv(rng);
    const SurfacePoint p = evaluate_derivatives(s, u, v);
    EXPECT_NEAR((p.f - evaluate(s, u, v)).norm(), 0.0, 1e-14);
    const Vec3 fu = (evaluate(s, u + h, v) - evaluate(s, u - h, v)) / (2 * h);
    const Vec3 fv = (evaluate(s, u, v + h) - evaluate(s, u, v - h)) / (2 * h);
    EXPECT_NEAR((p.f_u - fu).norm(), 0.0, 1e-7 * (1 + fu.norm()));
    EXPECT_NEAR((p.f_v - fv).norm(), 0.0, 1e-7 * (1 + fv.norm()));
    const SurfacePoint pu1 = evaluate_derivatives(s, u + h, v),
                       pu0 = evaluate_derivatives(s, u - h, v);
    const SurfacePoint pv1 = evaluate_derivatives(s, u, v + h),
                       pv0 = evaluate_derivatives(s, u, v - h);
    EXPECT_NEAR((p.f_uu - (pu1.f_u - pu0.f_u) / (2 * h)).norm(), 0.0, 1e-5 * (1 + p.f_uu.norm()));
    EXPECT_NEAR((p.f_vv - (pv1.f_v - pv0.f_v) / (2 * h)).norm(), 0.0, 1e-5 * (1 + p.f_vv.norm()));
    EXPECT_NEAR((p.f_uv - (pu1.f_v - pu0.f_v) / (2 * h)).norm(), 0.0, 1e-5 * (1 + p.f_uv.norm()));
    EXPECT_NEAR((p.f_uv - (pv1.f_u - pv0.f_u) / (2 * h)).norm(), 0.0, 1e-5 * (1 + p.f_uv.norm()));
  }
}

TEST(BSpline, AffineControlGridIsReproduced) {
  // linear precision: c_ij = A(t*_i, s*_j) at the Greville abscissae gives F = A on the domain
  BSplineSurface s = make_uniform_bspline(9, 6, 0.0, 3.0, -2.0, 5.0);
  const auto affine = [](double u, double v) {
    return Vec3(2 * u - v + 1, 0.5 * u + 3 * v, -u + 4);
  };
  for (int i = 0; i < s.size_u; ++i)
    for (int j = 0; j < s.size_v; ++j) {
      const double gu = (s.knots_u[i + 1] + s.knots_u[i + 2] + s.knots_u[i + 3]) / 3;
      const double gv = (s.knots_v[j + 1] + s.knots_v[j + 2] + s.knots_v[j + 3]) / 3;
      s.control_points[i * s.size_v + j] = affine(gu, gv);
    }
  for (int a = 0; a <= 20; ++a)
    for (int b = 0; b <= 20; ++b) {
      const double u = 3.0 * a / 20, v = -2.0 + 7.0 * b / 20;
      const SurfacePoint p = evaluate_derivatives(s, u, v);
      EXPECT_NEAR((p.f - affine(u, v)).norm(), 0.0, 1e-12);
      EXPECT_NEAR((p.f_u - Vec3(2, 0.5, -1)).norm(), 0.0, 1e-12);
      EXPECT_NEAR((p.f_v - Vec3(-1, 3, 0)).norm(), 0.0, 1e-12);
      EXPECT_NEAR(p.f_uu.norm() + p.f_uv.norm() + p.f_vv.norm(), 0.0, 1e-11);
    }
}

TEST(BSpline, OutsideTheDomainIsClamped) {
  const BSplineSurface s = random_surface(5, 5, 2);
  EXPECT_NEAR((evaluate(s, -9.0, 1.2) - evaluate(s, s.u_min(), 1.2)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((evaluate(s, 9.0, 9.0) - evaluate(s, s.u_max(), s.v_max())).norm(), 0.0, 1e-15);
}

TEST(BSpline, RefinementHalvesTheSpansAndKeepsTheSurface) {
  const BSplineSurface s = random_surface(7, 5, 11);
  const BSplineSurface f = refine_uniform(s);
  ASSERT_EQ(f.size_u, 2 * (7 - 3) + 3);
  ASSERT_EQ(f.size_v, 2 * (5 - 3) + 3);
  EXPECT_DOUBLE_EQ(f.u_min(), s.u_min());
  EXPECT_DOUBLE_EQ(f.v_max(), s.v_max());
  EXPECT_NEAR(f.knots_u[1] - f.knots_u[0], 0.5 * (s.knots_u[1] - s.knots_u[0]), 1e-14);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> du(s.u_min(), s.u_max()), dv(s.v_min(), s.v_max());
  for (int k = 0; k < 300; ++k) {  // knot insertion is exact: the same surface, derivatives too
    const double u = du(rng), v = dv(rng);
    const SurfacePoint a = evaluate_derivatives(s, u, v), b = evaluate_derivatives(f, u, v);
    EXPECT_LT((a.f - b.f).norm(), 1e-12);
    EXPECT_LT((a.f_uv - b.f_uv).norm(), 1e-9);
  }
  EXPECT_LT((evaluate(s, s.u_max(), s.v_min()) - evaluate(f, f.u_max(), f.v_min())).norm(), 1e-12);
}

TEST(BSpline, BadGridOrDomainThrows) {
  EXPECT_THROW((void)make_uniform_bspline(3, 5, 0, 1, 0, 1), InputError);
  EXPECT_THROW((void)make_uniform_bspline(5, 2, 0, 1, 0, 1), InputError);
  EXPECT_THROW((void)make_uniform_bspline(5, 5, 1, 1, 0, 1), InputError);
  EXPECT_THROW((void)make_uniform_bspline(5, 5, 0, 1, 0, std::nan("")), InputError);
  EXPECT_THROW((void)make_uniform_bspline(5, 5, 0, INFINITY, 0, 1), InputError);
}

}  // namespace
}  // namespace mercator
