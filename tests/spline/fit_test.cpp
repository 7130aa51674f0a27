// Tests of include/mercator/spline/fit.hpp (thesis 4.3): exact reproduction of a bicubic of the
// same space by l2, the default, linf and interpolation; the default below least squares; the
// smoothness matrix against independent quadrature of evaluate_derivatives; the mu properties
// of 4.3.2; Chebyshev below l2 on Franke's function (Table 4.5) and its LP optimum against an
// independent dense dual solve; IRLS below l2 within 4 iterations and tending to the Chebyshev
// value (Fig. 4.19); parameter correction (4.3.1); throws.
#include <mercator/error.hpp>
#include <mercator/io/mesh_io.hpp>
#include <mercator/param/linear.hpp>
#include <mercator/spline/fit.hpp>

#include <gtest/gtest.h>

#include "test_data.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <numeric>
#include <random>

namespace mercator {
namespace {

double franke(double x, double y) {  // thesis (4.10)
  return 0.75 * std::exp(-(std::pow(9 * x - 2, 2) + std::pow(9 * y - 2, 2)) / 4) +
         0.75 * std::exp(-std::pow(9 * x + 1, 2) / 49 - (9 * y + 1) / 10) +
         0.5 * std::exp(-(std::pow(9 * x - 7, 2) + std::pow(9 * y - 3, 2)) / 4) -
         0.2 * std::exp(-std::pow(9 * x - 4, 2) - std::pow(9 * y - 7, 2));
}

struct Samples {
  std::vector<Vec3> points;
  std::vector<Vec2> params;
};

//! n seeded random samples of Franke's function in [0,1]^2, parameters (x, y).
Samples franke_samples(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(0, 1);
  Samples s;
  for (int i = 0; i < n; ++i) {
    const double x = d(rng), y = d(rng);
    s.points.emplace_back(x, y, franke(x, y));
    s.params.emplace_back(x, y);
  }
  return s;
}

BSplineSurface random_surface(int m, int n, unsigned seed, double u0 = 0, double u1 = 1,
                              double v0 = 0, double v1 = 2) {
  BSplineSurface s = make_uniform_bspline(m, n, u0, u1, v0, v1);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-1, 1);
  for (Vec3& c : s.control_points) c = Vec3(d(rng), d(rng), d(rng));
  return s;
}

//! n samples of s at random parameters, the domain's four corners among them (so the fit's
//! bounding box is s's domain).
Samples sample_surface(const BSplineSurface& s, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> du(s.u_min(), s.u_max()), dv(s.v_min(), s.v_max());
  Samples out;
  for (int i = 0; i < n; ++i) {
    Vec2 p(du(rng), dv(rng));
    if (i < 4) p = Vec2(i % 2 ? s.u_max() : s.u_min(), i / 2 ? s.v_max() : s.v_min());
    out.params.push_back(p);
    out.points.push_back(evaluate(s, p.x(), p.y()));
  }
  return out;
}

double max_control_distance(const BSplineSurface& a, const BSplineSurface& b) {
  double d = 0;
  for (std::size_t i = 0; i < a.control_points.size(); ++i)
    d = std::max(d, (a.control_points[i] - b.control_points[i]).norm());
  return d;
}

//! Least squares (--norm l2) on an m x n grid: the tests of 4.3-4.3.2 check its properties.
FitOptions grid(int m, int n) {
  FitOptions o;
  o.size_u = m;
  o.size_v = n;
  o.norm = FitNorm::l2;
  return o;
}

//! The default fit (automatic norm and mu) on an m x n grid.
FitOptions default_grid(int m, int n) {
  FitOptions o;
  o.size_u = m;
  o.size_v = n;
  return o;
}

// ------------------------------------------------------------------------- exact reproduction

TEST(Fit, LeastSquaresReproducesABicubicOfTheSameSpace) {
  const BSplineSurface truth = random_surface(7, 6, 1);
  const Samples s = sample_surface(truth, 400, 2);
  FitOptions o = grid(7, 6);
  o.smoothing = 0.0;
  const FitResult r = fit_surface(s.points, s.params, o);
  EXPECT_LT(max_control_distance(r.surface, truth), 1e-10);
  EXPECT_LT(r.errors.max, 1e-10);
  EXPECT_EQ(r.mu, 0.0);
}

TEST(Fit, DefaultFitReproducesABicubicOfTheSameSpace) {
  // the automatic mu (the sweep's smallest, ~1e-12 mu*) and the Lawson steps of the default
  // keep a surface of the space: exact at the data, its control points within 1e-9
  const BSplineSurface truth = random_surface(7, 6, 21);
  const Samples s = sample_surface(truth, 400, 22);
  const FitResult r = fit_surface(s.points, s.params, default_grid(7, 6));
  EXPECT_LT(r.errors.max, 1e-10);
  EXPECT_LT(max_control_distance(r.surface, truth), 1e-9);
  EXPECT_LT(r.mu, 1e-9 * r.mu_star);
}

TEST(Fit, ChebyshevReproducesABicubicOfTheSameSpace) {
  const BSplineSurface truth = random_surface(6, 5, 3);
  const Samples s = sample_surface(truth, 150, 4);
  FitOptions o = grid(6, 5);
  o.norm = FitNorm::linf;
  const FitResult r = fit_surface(s.points, s.params, o);
  EXPECT_LT(max_control_distance(r.surface, truth), 1e-10);
  EXPECT_LT(r.errors.max, 1e-10);
}

TEST(Fit, InterpolationReproducesABicubicOfTheSameSpace) {
  const BSplineSurface truth = random_surface(6, 6, 5);
  const Samples s = sample_surface(truth, 120, 6);
  FitOptions o = grid(6, 6);
  o.tolerance = 0.0;
  const FitResult r = fit_surface(s.points, s.params, o);
  EXPECT_TRUE(r.interpolated);
  EXPECT_TRUE(r.tolerance_met);
  EXPECT_LT(max_control_distance(r.surface, truth), 1e-10);
}

TEST(Fit, SmoothInterpolationHitsThePointsAndMinimizesJAmongInterpolants) {
  // fewer points than control points: (4.2) picks the interpolant of least J, so A c is
  // orthogonal to every d with B d = 0 (the KKT condition), checked by polarization of J
  // against the null space of an independently built B; affine data is reproduced (J = 0)
  const Samples s = franke_samples(40, 7);
  FitOptions o = grid(9, 9);
  o.tolerance = 0.0;
  const FitResult r = fit_surface(s.points, s.params, o);
  EXPECT_LT(r.errors.max, 1e-10);
  Eigen::MatrixXd b(40, 81);
  BSplineSurface unit = r.surface;
  for (int c = 0; c < 81; ++c) {
    std::fill(unit.control_points.begin(), unit.control_points.end(), Vec3::Zero());
    unit.control_points[c] = Vec3(0, 0, 1);
    for (int i = 0; i < 40; ++i) b(i, c) = evaluate(unit, s.params[i].x(), s.params[i].y()).z();
  }
  const Eigen::MatrixXd null = b.fullPivLu().kernel();
  ASSERT_EQ(null.cols(), 81 - 40);
  const double j0 = smoothness_energy(r.surface, o.functional);
  for (int col = 0; col < null.cols(); col += 5) {
    BSplineSurface plus = r.surface, minus = r.surface;
    for (int c = 0; c < 81; ++c) {
      plus.control_points[c].z() += null(c, col);
      minus.control_points[c].z() -= null(c, col);
    }
    const double jp = smoothness_energy(plus, o.functional);
    const double jm = smoothness_energy(minus, o.functional);
    EXPECT_NEAR((jp - jm) / 4, 0.0, 1e-8 * (jp + jm));  // d^T A c = 0
    EXPECT_GT(jp, j0);
    EXPECT_NEAR(fit_errors(plus, s.points, s.params).max, 0.0, 1e-9);  // still interpolates
  }

  Samples affine = s;
  const auto map = [](const Vec2& p) { return Vec3(p.x() - 2 * p.y(), 3 * p.x() + 1, p.y()); };
  for (std::size_t i = 0; i < affine.points.size(); ++i) affine.points[i] = map(affine.params[i]);
  const FitResult ra = fit_surface(affine.points, affine.params, o);
  for (double u : {0.1, 0.5, 0.9})
    for (double v : {0.2, 0.6, 0.95})
      EXPECT_NEAR((evaluate(ra.surface, u, v) - map(Vec2(u, v))).norm(), 0.0, 1e-10);
}

// --------------------------------------------------------------- smoothness functionals (4.3.3)

//! Gauss-Legendre (5 points a span, exact beyond degree 6) of an integrand over the domain.
template <class F>
double integrate(const BSplineSurface& s, F integrand) {
  static const double x[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                              0.9061798459386640};
  static const double w[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                              0.4786286704993665, 0.2369268850561891};
  double sum = 0;
  const double hu = s.knots_u[1] - s.knots_u[0], hv = s.knots_v[1] - s.knots_v[0];
  for (int a = 3; a < s.size_u; ++a)
    for (int b = 3; b < s.size_v; ++b)
      for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 5; ++j) {
          const double u = s.knots_u[a] + hu * (1 + x[i]) / 2;
          const double v = s.knots_v[b] + hv * (1 + x[j]) / 2;
          sum += w[i] * w[j] * hu * hv / 4 * integrand(u, v, hu, hv);
        }
  return sum;
}

TEST(Fit, SmoothnessEnergyMatchesQuadratureOfTheDerivatives) {
  const BSplineSurface s = random_surface(7, 5, 8, -1, 2, 0.5, 1.5);
  const auto d = [&](double u, double v) { return evaluate_derivatives(s, u, v); };
  const auto third_u = [&](double u, double v, double hu) {  // F_uu is linear in u on a span
    return ((d(u + hu / 1000, v).f_uu - d(u - hu / 1000, v).f_uu) / (hu / 500)).eval();
  };
  const auto third_v = [&](double u, double v, double hv) {
    return ((d(u, v + hv / 1000).f_vv - d(u, v - hv / 1000).f_vv) / (hv / 500)).eval();
  };
  struct Case {
    SmoothingFunctional f;
    std::function<double(double, double, double, double)> integrand;
  };
  SmoothingFunctional none = SmoothingFunctional::order2(0, 0, 0, 0, 0, 0);
  auto with = [&](auto set) {
    SmoothingFunctional f = none;
    set(f);
    return f;
  };
  const std::vector<Case> cases = {
      {SmoothingFunctional::thin_plate(),
       [&](double u, double v, double, double) {
         const SurfacePoint p = d(u, v);
         return p.f_uu.squaredNorm() + 2 * p.f_uv.squaredNorm() + p.f_vv.squaredNorm();
       }},
      {SmoothingFunctional::order2(1.5, 0.7, 2, 0, 0, 0),
       [&](double u, double v, double, double) {
         const SurfacePoint p = d(u, v);
         return 1.5 * p.f_u.squaredNorm() + 0.7 * p.f_u.dot(p.f_v) + 2 * p.f_v.squaredNorm();
       }},
      {with([](auto& f) { f.c30 = 1; }),
       [&](double u, double v, double hu, double) { return third_u(u, v, hu).squaredNorm(); }},
      {with([](auto& f) { f.c03 = 1; }),
       [&](double u, double v, double, double hv) { return third_v(u, v, hv).squaredNorm(); }},
      {with([](auto& f) { f.c21 = 1; }),  // F_uuv: d/dv of F_uu, F_uu linear in u -> use f_uv
       [&](double u, double v, double hu, double) {
         return ((d(u + hu / 1000, v).f_uv - d(u - hu / 1000, v).f_uv) / (hu / 500)).squaredNorm();
       }},
  };
  for (const Case& c : cases) {
    const double expected = integrate(s, c.integrand);
    EXPECT_NEAR(smoothness_energy(s, c.f), expected, 1e-9 * (1 + std::abs(expected)));
  }
}

// ----------------------------------------------------------------- mu properties (4.3.2)

TEST(Fit, ErrorIncreasesAndSmoothnessDecreasesWithMu) {
  const Samples s = franke_samples(400, 9);
  FitOptions o = grid(10, 10);
  const FitResult star = fit_surface(s.points, s.params, o);
  EXPECT_GT(star.mu_star, 0);
  double last_e2 = -1, last_j = INFINITY;
  for (int e = -6; e <= 2; ++e) {
    o.smoothing = star.mu_star * std::pow(10.0, e);
    const FitResult r = fit_surface(s.points, s.params, o);
    const double e2 = r.errors.rms * r.errors.rms * 400;
    const double j = smoothness_energy(r.surface, o.functional);
    EXPECT_GT(e2, last_e2) << "mu = " << *o.smoothing;
    EXPECT_LT(j, last_j) << "mu = " << *o.smoothing;
    last_e2 = e2, last_j = j;
  }
}

TEST(Fit, AutomaticSmoothingWithoutToleranceTakesTheMuOfLeastMaxError) {
  for (int m : {6, 10}) {
    const Samples s = franke_samples(400, 11);
    const FitResult r = fit_surface(s.points, s.params, grid(m, m));
    const auto& tried = r.smoothing_tried;
    ASSERT_GE(tried.size(), 4u);
    EXPECT_DOUBLE_EQ(tried.front().mu, r.mu_star);
    for (const SmoothingTrial& t : tried) EXPECT_LE(r.errors.max, t.max_error) << t.mu;
    // the chosen surface is the one of its trial, and the half decades around it were tried
    const auto chosen = std::find_if(tried.begin(), tried.end(),
                                     [&](const SmoothingTrial& t) { return t.mu == r.mu; });
    ASSERT_NE(chosen, tried.end());
    EXPECT_NEAR(r.errors.max, chosen->max_error, 1e-15);
    // far closer to the data than mu* alone, and no farther than plain least squares (the
    // sweep's limit mu -> 0)
    EXPECT_LT(r.errors.max, 0.5 * tried.front().max_error);
    FitOptions plain = grid(m, m);
    plain.smoothing = 0.0;
    EXPECT_LE(r.errors.max, fit_surface(s.points, s.params, plain).errors.max * (1 + 1e-9)) << m;
  }
}

TEST(Fit, AutomaticSmoothingDecreasesMuUntilTheToleranceHolds) {
  const Samples s = franke_samples(400, 10);
  FitOptions o = grid(12, 12);
  const double tol = 0.01;
  o.tolerance = tol;
  const FitResult r = fit_surface(s.points, s.params, o);
  ASSERT_FALSE(r.smoothing_tried.empty());
  EXPECT_DOUBLE_EQ(r.smoothing_tried.front().mu, r.mu_star);
  for (std::size_t i = 0; i + 1 < r.smoothing_tried.size(); ++i) {
    EXPECT_NEAR(r.smoothing_tried[i + 1].mu, r.smoothing_tried[i].mu / 10, 1e-12 * r.mu_star);
    EXPECT_GT(r.smoothing_tried[i].max_error, tol);
  }
  EXPECT_TRUE(r.tolerance_met);
  EXPECT_LE(r.errors.max, tol);
  EXPECT_DOUBLE_EQ(r.mu, r.smoothing_tried.back().mu);
  EXPECT_NEAR(r.errors.max, r.smoothing_tried.back().max_error, 1e-15);
}

// ----------------------------------------------------------- Chebyshev and IRLS (4.3.5, 4.3.6)

double max_z_error(const FitResult& r, const Samples& s) {
  double e = 0;
  for (std::size_t i = 0; i < s.points.size(); ++i)
    e = std::max(
        e, std::abs(evaluate(r.surface, s.params[i].x(), s.params[i].y()).z() - s.points[i].z()));
  return e;
}

TEST(Fit, ChebyshevMaxErrorIsBelowLeastSquaresOnFranke) {
  const Samples s = franke_samples(400, 11);
  for (int m : {6, 10}) {
    FitOptions o = grid(m, m);
    o.smoothing = 0.0;
    const FitResult l2 = fit_surface(s.points, s.params, o);
    o.norm = FitNorm::linf;
    const FitResult linf = fit_surface(s.points, s.params, o);
    EXPECT_EQ(linf.norm_used, FitNorm::linf);
    EXPECT_LT(linf.errors.max, l2.errors.max) << m << "x" << m;
    EXPECT_LT(linf.errors.max, 0.8 * l2.errors.max) << m << "x" << m;  // Table 4.5: 0.54, 0.67
  }
}

TEST(Fit, ChebyshevOptimumMatchesAnIndependentDenseDualSolve) {
  // LP duality: min_c ||B c - z||_inf = max over vertices lambda of {B^T lambda = 0,
  // ||lambda||_1 <= 1} of lambda^T z; a vertex is the left null vector of k + 1 rows of B
  const int n = 20, k = 16;
  Samples s = franke_samples(n, 12);
  FitOptions o = grid(4, 4);
  o.norm = FitNorm::linf;
  const FitResult r = fit_surface(s.points, s.params, o);
  const double lp = max_z_error(r, s);
  EXPECT_NEAR(r.errors.max, lp, 1e-9);  // x and y are reproduced (linear precision)

  Eigen::MatrixXd b(n, k);
  BSplineSurface unit = r.surface;
  for (int c = 0; c < k; ++c) {
    std::fill(unit.control_points.begin(), unit.control_points.end(), Vec3::Zero());
    unit.control_points[c] = Vec3(0, 0, 1);
    for (int i = 0; i < n; ++i) b(i, c) = evaluate(unit, s.params[i].x(), s.params[i].y()).z();
  }
  double dual = 0;
  std::vector<int> drop = {0, 1, 2};  // the k + 1 = 17 rows kept are all but three
  for (drop[0] = 0; drop[0] < n; ++drop[0])
    for (drop[1] = drop[0] + 1; drop[1] < n; ++drop[1])
      for (drop[2] = drop[1] + 1; drop[2] < n; ++drop[2]) {
        Eigen::MatrixXd bs(k + 1, k);
        Eigen::VectorXd zs(k + 1);
        for (int i = 0, row = 0; i < n; ++i)
          if (i != drop[0] && i != drop[1] && i != drop[2])
            bs.row(row) = b.row(i), zs(row++) = s.points[i].z();
        const Eigen::JacobiSVD<Eigen::MatrixXd> svd(bs.transpose(), Eigen::ComputeFullV);
        if (svd.singularValues()(k - 1) < 1e-9 * svd.singularValues()(0)) continue;
        const Eigen::VectorXd lambda = svd.matrixV().col(k);
        dual = std::max(dual, std::abs(lambda.dot(zs)) / lambda.lpNorm<1>());
      }
  EXPECT_NEAR(lp, dual, 1e-9);
}

TEST(Fit, ChebyshevActiveSetReachesTheFullLpOptimumWithADualCertificate) {
  // 3000 points, 8x8: the LP runs on a subset; its result is optimal for all points when the
  // extremal points carry lambda >= 0, sum lambda = 1, sum lambda_i s_i B_i = 0 (LP duality:
  // then every c' has max error >= sum lambda_i |e_i| = t)
  const Samples s = franke_samples(3000, 21);
  FitOptions o = grid(8, 8);
  o.norm = FitNorm::linf;
  const FitResult r = fit_surface(s.points, s.params, o);
  EXPECT_LT(r.chebyshev.points_used, 3000 / 2);
  EXPECT_GE(r.chebyshev.rounds, 1);
  const double t = max_z_error(r, s);
  const int k = 64;
  BSplineSurface unit = r.surface;
  std::vector<int> extremal;
  std::vector<double> sign;
  for (int i = 0; i < 3000; ++i) {
    const double e = evaluate(r.surface, s.params[i].x(), s.params[i].y()).z() - s.points[i].z();
    if (std::abs(e) >= t - 1e-9 * t) extremal.push_back(i), sign.push_back(e > 0 ? 1 : -1);
  }
  ASSERT_EQ(static_cast<int>(extremal.size()), k + 1);  // a non-degenerate vertex
  Eigen::MatrixXd m(k, k + 1);
  for (int c = 0; c < k; ++c) {
    std::fill(unit.control_points.begin(), unit.control_points.end(), Vec3::Zero());
    unit.control_points[c] = Vec3(0, 0, 1);
    for (int j = 0; j <= k; ++j) {
      const Vec2& p = s.params[extremal[j]];
      m(c, j) = sign[j] * evaluate(unit, p.x(), p.y()).z();
    }
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(m, Eigen::ComputeFullV);
  Eigen::VectorXd lambda = svd.matrixV().col(k);
  lambda /= lambda.sum();
  EXPECT_LT((m * lambda).norm(), 1e-10);
  EXPECT_GE(lambda.minCoeff(), -1e-12);  // dual feasible: the LP optimum is t
}

TEST(Fit, ChebyshevInteriorPointMatchesTheExactSimplexOptimum) {
  // the same LP (1500 points, 14x14) by Clp's simplex (exact vertex) and by the interior-point
  // method: no surface has a max error below the simplex's optimum, and the interior point is
  // within 1e-5 of it
  const Samples s = franke_samples(1500, 23);
  FitOptions o = grid(14, 14);
  o.norm = FitNorm::linf;
  o.chebyshev_simplex_max_unknowns = 196;
  const FitResult simplex = fit_surface(s.points, s.params, o);
  o.chebyshev_simplex_max_unknowns = 0;
  const FitResult ipm = fit_surface(s.points, s.params, o);
  EXPECT_FALSE(simplex.chebyshev.interior_point);
  EXPECT_TRUE(ipm.chebyshev.interior_point);
  const double exact = max_z_error(simplex, s), inner = max_z_error(ipm, s);
  EXPECT_GE(inner, exact * (1 - 1e-9));
  EXPECT_LE(inner, exact * (1 + 1e-5)) << (inner / exact - 1);  // measured 1.3e-6
  o.smoothing = 0.0;
  o.norm = FitNorm::l2;
  EXPECT_LT(inner, 0.8 * max_z_error(fit_surface(s.points, s.params, o), s));
}

TEST(Fit, SmoothChebyshevQpTradesMaxErrorForSmoothnessAndIsOptimal) {
  const Samples s = franke_samples(150, 22);
  FitOptions o = grid(6, 6);
  o.norm = FitNorm::linf;
  const FitResult lp = fit_surface(s.points, s.params, o);
  const SmoothingFunctional thin = SmoothingFunctional::thin_plate();
  double previous_error = max_z_error(lp, s), previous_j = smoothness_energy(lp.surface, thin);
  for (double mu : {1e-5, 1e-4}) {
    o.smoothing = mu;
    const FitResult qp = fit_surface(s.points, s.params, o);
    const double error = max_z_error(qp, s), j = smoothness_energy(qp.surface, thin);
    EXPECT_GE(error, previous_error - 1e-9) << mu;  // the K_{mu,inf} trade-off of 4.3.5
    EXPECT_LE(j, previous_j * (1 + 1e-9)) << mu;
    // optimality of mu J + E_inf against the LP's surface and random perturbations of it
    const auto k = [&](const BSplineSurface& f) {
      FitResult x;
      x.surface = f;
      return mu * smoothness_energy(f, thin) + max_z_error(x, s);
    };
    const double best = k(qp.surface);
    EXPECT_LE(best, k(lp.surface) + 1e-9);
    std::mt19937 rng(3);
    std::normal_distribution<double> d(0, 1e-3);
    for (int trial = 0; trial < 20; ++trial) {
      BSplineSurface f = qp.surface;
      for (Vec3& c : f.control_points) c.z() += d(rng);
      EXPECT_GE(k(f), best - 1e-9) << mu;
    }
    previous_error = error, previous_j = j;
  }
}

TEST(Fit, IrlsLowersTheMaxErrorWithinFourIterationsAndTendsToChebyshev) {
  const Samples s = franke_samples(400, 13);
  FitOptions o = grid(6, 6);
  o.smoothing = 0.0;
  const FitResult l2 = fit_surface(s.points, s.params, o);
  o.norm = FitNorm::linf;
  const double cheb = fit_surface(s.points, s.params, o).errors.max;
  o.norm = FitNorm::irls;
  o.irls_iterations = 4;
  const FitResult irls4 = fit_surface(s.points, s.params, o);
  ASSERT_EQ(irls4.irls.size(), 5u);
  EXPECT_NEAR(irls4.irls[0].max_error, l2.errors.max, 1e-12);
  EXPECT_LT(irls4.errors.max, l2.errors.max);
  o.irls_iterations = 150;
  const FitResult irls = fit_surface(s.points, s.params, o);
  for (const IrlsIteration& it : irls.irls) EXPECT_GE(it.max_error, cheb - 1e-9);  // LP optimal
  EXPECT_LT(irls.errors.max, 1.02 * cheb);
  EXPECT_GT(irls.irls.back().zero_weights, irls.irls[4].zero_weights);  // Fig. 4.19: they grow
  EXPECT_LE(irls.irls.back().zero_weights, 400 - 36);  // a fit needs k non-zero weights
}

TEST(Fit, DefaultFitHasALowerMaxErrorThanLeastSquaresOnFranke) {
  // the default: l2 at the automatic mu, then Lawson steps (4.3.6) on the same smoothed system,
  // the iterate of least max error; strictly below mu = 0 least squares (= FITPACK's
  // LSQBivariateSpline on the same knots) and the l2 fit at the same mu, at a bounded RMS
  const Samples s = franke_samples(400, 11);
  for (int m : {6, 10}) {
    const FitResult fit = fit_surface(s.points, s.params, default_grid(m, m));
    FitOptions plain = grid(m, m);
    const FitResult l2_auto = fit_surface(s.points, s.params, plain);
    plain.smoothing = 0.0;
    const FitResult l2 = fit_surface(s.points, s.params, plain);
    EXPECT_LT(fit.errors.max, l2.errors.max) << m;
    EXPECT_LT(fit.errors.max, l2_auto.errors.max) << m;
    EXPECT_LT(fit.errors.rms, 2 * l2.errors.rms) << m;
    // what was chosen: the automatic mu of the l2 sweep, the kept IRLS iterate's errors
    EXPECT_EQ(fit.mu, l2_auto.mu);
    EXPECT_EQ(fit.norm_used, FitNorm::irls);
    ASSERT_EQ(fit.irls.size(), static_cast<std::size_t>(FitOptions{}.irls_iterations) + 1);
    EXPECT_NEAR(fit.irls[0].max_error, l2_auto.errors.max, 1e-12);
    ASSERT_GE(fit.irls_kept, 1);
    EXPECT_NEAR(fit.irls[fit.irls_kept].max_error, fit.errors.max, 1e-15);
    for (const IrlsIteration& it : fit.irls) EXPECT_GE(it.max_error, fit.errors.max);
  }
}

// ---------------------------------------------------------------- parameter correction (4.3.1)

TEST(Fit, CorrectParametersFindsTheFootPointOnTheSurface) {
  const BSplineSurface s = random_surface(6, 6, 14);
  const Samples exact = sample_surface(s, 50, 15);
  std::mt19937 rng(16);
  std::normal_distribution<double> noise(0, 0.01);
  std::vector<Vec2> start;
  for (std::size_t i = 4; i < exact.params.size(); ++i)  // interior points
    start.push_back(exact.params[i] + Vec2(noise(rng), noise(rng)));
  const std::vector<Vec3> points(exact.points.begin() + 4, exact.points.end());
  const std::vector<Vec2> corrected = correct_parameters(s, points, start, 20);
  int found = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double before = (evaluate(s, start[i].x(), start[i].y()) - points[i]).norm();
    const double after = (evaluate(s, corrected[i].x(), corrected[i].y()) - points[i]).norm();
    EXPECT_LE(after, before);
    found += after < 1e-9;
  }
  EXPECT_GE(found,
            static_cast<int>(points.size()) - 2);  // near the domain edge a clamp may stop it
}

TEST(Fit, ParameterCorrectionLowersTheError) {
  // a parametric patch sampled at distorted parameters: correction moves them to foot points
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> d(0, 1);
  Samples s;
  for (int i = 0; i < 500; ++i) {
    const double x = d(rng), y = d(rng);
    s.points.emplace_back(std::cos(2 * x), std::sin(2 * x), y + 0.3 * x * x);
    s.params.emplace_back(x + 0.05 * std::sin(7 * y), y + 0.05 * std::cos(5 * x));
  }
  FitOptions o = grid(8, 8);
  const FitResult plain = fit_surface(s.points, s.params, o);
  o.corrections = 4;
  const FitResult corrected = fit_surface(s.points, s.params, o);
  ASSERT_EQ(corrected.corrections.size(), 4u);
  EXPECT_LT(corrected.errors.rms, plain.errors.rms);
  EXPECT_LT(corrected.errors.max, plain.errors.max);
}

// ------------------------------------------------------------------------------------- throws

TEST(Fit, EqualizeParametersIsTheEmpiricalDistributionPerAxisWithTies) {
  const std::vector<Vec2> p = {{3, 0}, {1, 0}, {2, 5}, {1, 9}};
  const std::vector<Vec2> e = equalize_parameters(p);
  // u: 1, 1 share ranks 0, 1 -> (0.5 + 0.5) / 4; 2 -> 2.5 / 4; 3 -> 3.5 / 4
  EXPECT_DOUBLE_EQ(e[1].x(), 0.25);
  EXPECT_DOUBLE_EQ(e[3].x(), 0.25);
  EXPECT_DOUBLE_EQ(e[2].x(), 0.625);
  EXPECT_DOUBLE_EQ(e[0].x(), 0.875);
  // v: 0, 0 -> 0.25; 5 -> 0.625; 9 -> 0.875
  EXPECT_DOUBLE_EQ(e[0].y(), 0.25);
  EXPECT_DOUBLE_EQ(e[1].y(), 0.25);
  EXPECT_DOUBLE_EQ(e[2].y(), 0.625);
  EXPECT_DOUBLE_EQ(e[3].y(), 0.875);
  EXPECT_THROW((void)equalize_parameters(std::vector<Vec2>{{std::nan(""), 0}}), InputError);
}

TEST(Fit, EqualizedParametersFitLionHeadFarCloserThanItsCrowdedParameterization) {
  // lion-head's short boundary crowds the shape-preserving parameters into the middle: 90% of
  // them lie within 0.16 of the centre of [0,1]^2, where a uniform 30x30 lattice is too coarse
  const ReadMeshResult read = read_mesh(testing::mesh_path("lion-head.off"));
  const Parameterization param = parameterize_linear(read.mesh, {});
  std::vector<Vec3> points;
  for (Vertex v : read.mesh.vertices()) {
    const Point3& q = read.mesh.point(v);
    points.emplace_back(q.x(), q.y(), q.z());
  }
  const FitResult plain = fit_surface(points, param.uv, grid(30, 30));
  const std::vector<Vec2> equalized = equalize_parameters(param.uv);
  const FitResult even = fit_surface(points, equalized, grid(30, 30));
  EXPECT_LT(even.errors.max, 0.5 * plain.errors.max);
  EXPECT_LT(even.errors.rms, 0.5 * plain.errors.rms);
  // a monotone map of each axis: the order of the u (and v) values is kept
  for (std::size_t i = 1; i < points.size(); ++i) {
    EXPECT_EQ(param.uv[i].x() < param.uv[0].x(), equalized[i].x() < equalized[0].x());
    EXPECT_EQ(param.uv[i].y() < param.uv[0].y(), equalized[i].y() < equalized[0].y());
  }
}

TEST(Fit, AutomaticSmoothingStopsBeforeASingularWeight) {
  // 60 points under 400 control points: small mu leaves the normal equations singular; the
  // automatic choice keeps the weights that solve instead of failing
  const Samples s = franke_samples(60, 31);
  const FitResult r = fit_surface(s.points, s.params, grid(20, 20));
  ASSERT_GE(r.smoothing_tried.size(), 2u);
  EXPECT_GT(r.mu, 0);
  EXPECT_LE(r.errors.max, r.smoothing_tried.front().max_error);
  FitOptions zero = grid(20, 20);
  zero.smoothing = 0.0;
  EXPECT_THROW((void)fit_surface(s.points, s.params, zero), SolverError);
}

TEST(Fit, BadInputThrows) {
  const Samples s = franke_samples(30, 18);
  const std::vector<Vec2> short_params(s.params.begin(), s.params.begin() + 29);
  EXPECT_THROW((void)fit_surface(s.points, short_params), InputError);
  const std::vector<Vec3> few(s.points.begin(), s.points.begin() + 15);
  const std::vector<Vec2> few_p(s.params.begin(), s.params.begin() + 15);
  EXPECT_THROW((void)fit_surface(few, few_p), InputError);
  Samples nan = s;
  nan.points[3].y() = std::nan("");
  EXPECT_THROW((void)fit_surface(nan.points, nan.params), InputError);
  Samples line = s;
  for (Vec2& p : line.params) p.y() = 0.5;
  EXPECT_THROW((void)fit_surface(line.points, line.params), InputError);
  EXPECT_THROW((void)fit_surface(s.points, s.params, grid(3, 8)), InputError);
  FitOptions neg;
  neg.smoothing = -1.0;
  EXPECT_THROW((void)fit_surface(s.points, s.params, neg), InputError);
  neg = {};
  neg.tolerance = -0.1;
  EXPECT_THROW((void)fit_surface(s.points, s.params, neg), InputError);
  FitOptions singular = grid(20, 20);  // 400 control points, 30 points, no smoothing
  singular.smoothing = 0.0;
  EXPECT_THROW((void)fit_surface(s.points, s.params, singular), SolverError);
}

}  // namespace
}  // namespace mercator
