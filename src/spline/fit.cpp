// Scattered-data B-spline fitting (thesis 4.3): smoothing weight, least squares, interpolation,
// Chebyshev, IRLS and parameter correction around the linear algebra of fit_system.cpp.
#include <mercator/error.hpp>
#include <mercator/spline/fit.hpp>

#include "spline/detail/fit_system.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

namespace mercator {

using spline_detail::Collocation;
using spline_detail::point_errors;
using spline_detail::StencilMatrix;
using spline_detail::summarize;

SmoothingFunctional SmoothingFunctional::order2(double a11, double a12, double a22, double b11,
                                                double b12, double b22) {
  SmoothingFunctional f;
  f.a11 = a11, f.a12 = a12, f.a22 = a22, f.b11 = b11, f.b12 = b12, f.b22 = b22;
  return f;
}

SmoothingFunctional SmoothingFunctional::order3(double alpha, double beta, double gamma,
                                                double delta) {
  SmoothingFunctional f;
  f.c30 = alpha, f.c21 = beta, f.c12 = gamma, f.c03 = delta;
  return f;
}

namespace {

constexpr double kMuRange = 1e-12;     // the automatic choice stops below mu* * kMuRange
constexpr double kReproduced = 1e-13;  // max error / diagonal of data the space reproduces

//! Out of line: GCC 12 at -O3 warns falsely (-Warray-bounds) on an inlined literal push_back.
[[gnu::noinline]] void add_warning(std::vector<std::string>& list, const char* message) {
  list.emplace_back(message);
}

double bbox_diagonal(std::span<const Vec3> points) {
  Vec3 lo = points[0], hi = points[0];
  for (const Vec3& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return (hi - lo).norm();
}

void check_input(std::span<const Vec3> points, std::span<const Vec2> params, const FitOptions& o) {
  if (points.size() != params.size())
    throw InputError("B-spline fit: " + std::to_string(points.size()) + " points but " +
                     std::to_string(params.size()) + " parameter values; give one per point");
  if (points.size() < 16)
    throw InputError("B-spline fit: " + std::to_string(points.size()) +
                     " points are too few; a bicubic fit needs at least 16");
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite() || !params[i].allFinite())
      throw InputError("B-spline fit: point " + std::to_string(i) +
                       " has a NaN or infinite coordinate or parameter; remove it");
  if (o.smoothing && !(*o.smoothing >= 0 && std::isfinite(*o.smoothing)))
    throw InputError("B-spline fit: the smoothing weight must be finite and >= 0");
  if (o.tolerance && !(*o.tolerance >= 0 && std::isfinite(*o.tolerance)))
    throw InputError("B-spline fit: the tolerance must be finite and >= 0");
  if (o.corrections < 0 || o.newton_steps < 0 || o.irls_iterations < 0)
    throw InputError("B-spline fit: corrections, Newton steps and IRLS iterations must be >= 0");
  if (!(o.irls_zero_threshold >= 0 && o.irls_zero_threshold < 1))
    throw InputError("B-spline fit: the IRLS zero-weight threshold must be in [0, 1)");
  if (!(o.auto_weight_floor >= 0 && o.auto_weight_floor < 1))
    throw InputError("B-spline fit: the automatic norm's weight floor must be in [0, 1)");
}

//! The uniform space over the parameters' bounding box (thesis 4.2).
BSplineSurface space_of(std::span<const Vec2> params, const FitOptions& o) {
  Vec2 lo = params[0], hi = params[0];
  for (const Vec2& p : params) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double scale = std::max({1.0, lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff()});
  if (hi.x() - lo.x() <= 1e-12 * scale || hi.y() - lo.y() <= 1e-12 * scale)
    throw InputError("B-spline fit: the parameter values span a degenerate box [" +
                     std::to_string(lo.x()) + ", " + std::to_string(hi.x()) + "] x [" +
                     std::to_string(lo.y()) + ", " + std::to_string(hi.y()) +
                     "]; the points need parameters spread in both directions");
  return make_uniform_bspline(o.size_u, o.size_v, lo.x(), hi.x(), lo.y(), hi.y());
}

void set_controls(BSplineSurface& s, const Eigen::MatrixXd& c) {
  for (int r = 0; r < c.rows(); ++r) s.control_points[r] = c.row(r).transpose();
}

//! One fit for fixed parameters: the pieces shared by every method.
struct FitProblem {
  BSplineSurface space;
  std::span<const Vec3> points;
  std::vector<Vec2> params;
  Collocation b;
  StencilMatrix a;
  StencilMatrix btb;
  double diagonal = 1;
};

FitProblem make_problem(const BSplineSurface& space, std::span<const Vec3> points,
                        std::vector<Vec2> params, const StencilMatrix& a, double diagonal) {
  FitProblem f{space, points, std::move(params), {}, a, {}, diagonal};
  f.b = spline_detail::collocation(space, f.params);
  f.btb = spline_detail::normal_matrix(space, f.b, {});
  return f;
}

BSplineSurface solve_weighted(const FitProblem& f, double mu, std::span<const double> weights) {
  const StencilMatrix btwb =
      weights.empty() ? f.btb : spline_detail::normal_matrix(f.space, f.b, weights);
  BSplineSurface s = f.space;
  set_controls(s, spline_detail::solve_spd(spline_detail::to_sparse(btwb, 1.0, &f.a, mu),
                                           spline_detail::normal_rhs(f.b, f.points, weights)));
  return s;
}

//! Lawson's product-of-errors update w_i <- w_i e_i (thesis 4.3.6), rescaled to mean 1 (keeps w
//! from underflowing and the data term's weight against mu J as in iteration 0). A weight below
//! `zero_threshold` of the largest becomes 0; with floor > 0, none falls below floor times the
//! largest instead. Returns the number of zero weights (-1: every error is zero).
int reweight(std::vector<double>& w, const std::vector<double>& e, double zero_threshold,
             double floor) {
  double w_max = 0;
  for (std::size_t i = 0; i < w.size(); ++i) w[i] *= e[i], w_max = std::max(w_max, w[i]);
  if (w_max == 0) return -1;
  double w_sum = 0;
  for (double& x : w) {
    if (floor > 0)
      x = std::max(x, floor * w_max);
    else if (x < zero_threshold * w_max)
      x = 0;
    w_sum += x;
  }
  int zeros = 0;
  const double scale = static_cast<double>(w.size()) / w_sum;
  for (double& x : w) x *= scale, zeros += x == 0;
  return zeros;
}

//! Lawson's algorithm (thesis 4.3.6) from the least-squares fit at mu; returns the iterate of
//! least max error and records every iteration. The automatic norm floors the weights
//! (FitOptions::auto_weight_floor) instead of zeroing them.
BSplineSurface fit_irls(const FitProblem& f, double mu, const FitOptions& o, FitResult& result) {
  const double floor = o.norm == FitNorm::automatic ? o.auto_weight_floor : 0.0;
  std::vector<double> w(f.points.size(), 1.0);
  BSplineSurface best = solve_weighted(f, mu, {});
  std::vector<double> e = point_errors(best, f.points, f.params);
  FitErrors best_errors = summarize(e, f.diagonal);
  result.irls.push_back({best_errors.max, best_errors.rms, 0});
  for (int r = 1; r <= o.irls_iterations; ++r) {
    // data the space reproduces: reweighting rounding errors only loosens the control points
    if (best_errors.max <= kReproduced * f.diagonal) break;
    const int zeros = reweight(w, e, o.irls_zero_threshold, floor);
    if (zeros < 0) break;  // every error zero: interpolated
    BSplineSurface s;
    try {
      s = solve_weighted(f, mu, w);
    } catch (const SolverError&) {
      result.warnings.push_back("IRLS stopped at iteration " + std::to_string(r) +
                                ": the weighted normal equations are singular");
      break;
    }
    e = point_errors(s, f.points, f.params);
    const FitErrors errs = summarize(e, f.diagonal);
    result.irls.push_back({errs.max, errs.rms, zeros});
    if (errs.max < best_errors.max) {
      best = std::move(s), best_errors = errs;
      result.irls_kept = r;
    }
    if (o.progress) o.progress("irls", static_cast<double>(r) / o.irls_iterations);
  }
  return best;
}

BSplineSurface fit_once(const FitProblem& f, double mu, const FitOptions& o, FitResult& result) {
  if (result.interpolated && f.b.points() > f.b.unknowns)  // more conditions than unknowns:
    return solve_weighted(f, 0.0, {});  // interpolation only where the data lies in the space
  if (result.interpolated) {
    BSplineSurface s = f.space;
    set_controls(s, spline_detail::solve_interpolation(
                        spline_detail::to_sparse(f.a, 1.0, nullptr, 0), f.b, f.points));
    return s;
  }
  if (o.norm == FitNorm::linf) {  // the LP, or with mu > 0 the smooth Chebyshev QP (4.3.5)
    result.norm_used = FitNorm::linf;
    BSplineSurface s = f.space;
    const spline_detail::Sparse a = spline_detail::to_sparse(f.a, 1.0, nullptr, 0);
    const BSplineSurface l2 = solve_weighted(f, std::max(mu, 1e-3 * result.mu_star), {});
    Eigen::MatrixXd start(f.b.unknowns, 3);
    for (int r = 0; r < f.b.unknowns; ++r) start.row(r) = l2.control_points[r].transpose();
    set_controls(
        s, spline_detail::solve_chebyshev(f.b, f.points, start, mu > 0 ? &a : nullptr, mu,
                                          o.chebyshev_simplex_max_unknowns, result.chebyshev));
    return s;
  }
  if (o.norm == FitNorm::irls || o.norm == FitNorm::automatic) {
    result.irls.clear();
    result.irls_kept = 0;
    BSplineSurface s = fit_irls(f, mu, o, result);
    result.norm_used =
        o.norm == FitNorm::automatic && result.irls_kept == 0 ? FitNorm::l2 : FitNorm::irls;
    return s;
  }
  return solve_weighted(f, mu, {});
}

//! The fit for mu and its errors, appended to the trials; false when the normal equations are
//! singular (too little smoothing for control points without data under their support).
bool try_mu(const FitProblem& f, double mu, FitResult& result) {
  BSplineSurface s;
  try {
    s = solve_weighted(f, mu, {});
  } catch (const SolverError&) {
    if (result.smoothing_tried.empty()) throw;
    return false;
  }
  const FitErrors e = summarize(point_errors(s, f.points, f.params), f.diagonal);
  result.smoothing_tried.push_back({mu, e.max, e.rms});
  return true;
}

double least_max_error_mu(const std::vector<SmoothingTrial>& tried) {
  return std::min_element(tried.begin(), tried.end(),
                          [](const SmoothingTrial& x, const SmoothingTrial& y) {
                            return x.max_error < y.max_error;
                          })
      ->mu;
}

//! mu* and then mu* / 10^j until the tolerance holds (thesis 4.3.2). Without a tolerance, the
//! whole sweep down to mu* kMuRange (or the first singular mu, or three decades on which the max
//! error changes by less than 1e-6) and then half decades around the best: the mu of least max
//! error (ties: the larger), never above the sweep's smallest mu, the least-squares limit.
double choose_mu(const FitProblem& f, const FitOptions& o, FitResult& result) {
  const double norm_a = spline_detail::frobenius_norm(f.a);
  result.mu_star = norm_a > 0 ? spline_detail::frobenius_norm(f.btb) / norm_a : 0.0;
  if (o.smoothing) return *o.smoothing;
  if (o.norm == FitNorm::linf || result.interpolated) return 0.0;
  auto& tried = result.smoothing_tried;
  for (double mu = result.mu_star; mu >= result.mu_star * kMuRange; mu /= 10) {
    if (!try_mu(f, mu, result)) break;
    if (o.progress)
      o.progress("smoothing", std::log10(result.mu_star / mu) / -std::log10(kMuRange));
    if (o.tolerance && tried.back().max_error <= *o.tolerance) return mu;
    const std::size_t t = tried.size();
    if (t >= 4 &&
        std::abs(tried[t - 1].max_error - tried[t - 4].max_error) <= 1e-6 * tried[t - 1].max_error)
      break;  // the least-squares plateau
  }
  if (o.tolerance) return least_max_error_mu(tried);  // not met: the closest
  const double best = least_max_error_mu(tried);
  const double half = std::sqrt(10.0);
  (void)try_mu(f, best * half, result);
  (void)try_mu(f, best / half, result);
  return least_max_error_mu(tried);
}

}  // namespace

FitResult fit_surface(std::span<const Vec3> points, std::span<const Vec2> parameters,
                      const FitOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  check_input(points, parameters, options);
  const BSplineSurface space = space_of(parameters, options);
  const StencilMatrix a = spline_detail::smoothness_matrix(space, options.functional);
  FitResult result;
  result.interpolated = options.tolerance && *options.tolerance == 0;
  if (result.interpolated && options.norm != FitNorm::l2 && options.norm != FitNorm::automatic)
    add_warning(result.warnings, "tolerance 0 asks for interpolation; the norm is not used");

  FitProblem problem =
      make_problem(space, points, {parameters.begin(), parameters.end()}, a, bbox_diagonal(points));
  result.mu = choose_mu(problem, options, result);
  result.surface = fit_once(problem, result.mu, options, result);
  for (int round = 1; round <= options.corrections; ++round) {
    std::vector<Vec2> corrected =
        correct_parameters(result.surface, points, problem.params, options.newton_steps);
    problem = make_problem(space, points, std::move(corrected), a, problem.diagonal);
    result.surface = fit_once(problem, result.mu, options, result);
    result.corrections.push_back(
        summarize(point_errors(result.surface, points, problem.params), problem.diagonal));
    if (options.progress)
      options.progress("correction", static_cast<double>(round) / options.corrections);
  }
  result.errors = summarize(point_errors(result.surface, points, problem.params), problem.diagonal);
  result.parameters = std::move(problem.params);
  if (options.tolerance) {
    const double slack = result.interpolated ? 1e-9 * std::max(problem.diagonal, 1e-300) : 0.0;
    result.tolerance_met = result.errors.max <= *options.tolerance + slack;
    if (!result.tolerance_met)
      result.warnings.push_back("the tolerance " + std::to_string(*options.tolerance) +
                                " is not met (max error " + std::to_string(result.errors.max) +
                                "); use a larger --grid");
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

double smoothness_energy(const BSplineSurface& surface, const SmoothingFunctional& functional) {
  const spline_detail::Sparse a = spline_detail::to_sparse(
      spline_detail::smoothness_matrix(surface, functional), 1.0, nullptr, 0);
  Eigen::MatrixXd c(surface.control_points.size(), 3);
  for (std::size_t i = 0; i < surface.control_points.size(); ++i)
    c.row(static_cast<Eigen::Index>(i)) = surface.control_points[i].transpose();
  return (c.transpose() * (a * c)).trace();
}

FitErrors fit_errors(const BSplineSurface& surface, std::span<const Vec3> points,
                     std::span<const Vec2> parameters) {
  if (points.size() != parameters.size() || points.empty())
    throw InputError("fit_errors: give one parameter value per point, at least one point");
  return summarize(point_errors(surface, points, parameters), bbox_diagonal(points));
}

namespace {

//! The empirical distribution function of x at each x: (rank + 1/2) / n, averaged over ties.
std::vector<double> empirical_distribution(const std::vector<double>& x) {
  const std::size_t n = x.size();
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  std::vector<double> f(n);
  for (std::size_t lo = 0; lo < n;) {
    std::size_t hi = lo;
    while (hi + 1 < n && x[order[hi + 1]] == x[order[lo]]) ++hi;
    const double value = (0.5 * static_cast<double>(lo + hi) + 0.5) / static_cast<double>(n);
    for (std::size_t k = lo; k <= hi; ++k) f[order[k]] = value;
    lo = hi + 1;
  }
  return f;
}

}  // namespace

std::vector<Vec2> equalize_parameters(std::span<const Vec2> parameters) {
  std::vector<double> u, v;
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    if (!parameters[i].allFinite())
      throw InputError("equalize_parameters: parameter " + std::to_string(i) +
                       " is NaN or infinite; remove the point");
    u.push_back(parameters[i].x()), v.push_back(parameters[i].y());
  }
  const std::vector<double> fu = empirical_distribution(u), fv = empirical_distribution(v);
  std::vector<Vec2> out;
  out.reserve(parameters.size());
  for (std::size_t i = 0; i < parameters.size(); ++i) out.emplace_back(fu[i], fv[i]);
  return out;
}

std::vector<Vec2> correct_parameters(const BSplineSurface& surface, std::span<const Vec3> points,
                                     std::span<const Vec2> parameters, int newton_steps) {
  const Vec2 lo(surface.u_min(), surface.v_min()), hi(surface.u_max(), surface.v_max());
  std::vector<Vec2> out(parameters.begin(), parameters.end());
  for (std::size_t i = 0; i < out.size(); ++i) {
    Vec2 p = out[i].cwiseMax(lo).cwiseMin(hi);
    double dist = (evaluate(surface, p.x(), p.y()) - points[i]).squaredNorm();
    for (int step = 0; step < newton_steps; ++step) {
      // Newton on |F(p) - P|^2 (thesis 4.3.1 uses its Gauss-Newton part, the 2x2 system of F_u,
      // F_v)
      const SurfacePoint f = evaluate_derivatives(surface, p.x(), p.y());
      const Vec3 q = points[i] - f.f;
      Eigen::Matrix2d h;
      h << f.f_u.dot(f.f_u) - q.dot(f.f_uu), f.f_u.dot(f.f_v) - q.dot(f.f_uv),
          f.f_u.dot(f.f_v) - q.dot(f.f_uv), f.f_v.dot(f.f_v) - q.dot(f.f_vv);
      const Vec2 g(q.dot(f.f_u), q.dot(f.f_v));
      if (!(h.determinant() > 0 && h.trace() > 0)) {  // not convex here: Gauss-Newton
        h << f.f_u.dot(f.f_u), f.f_u.dot(f.f_v), f.f_u.dot(f.f_v), f.f_v.dot(f.f_v);
        if (!(h.determinant() > 1e-300)) break;
      }
      Vec2 delta = h.ldlt().solve(g);
      bool improved = false;
      for (int halving = 0; halving < 4 && !improved; ++halving, delta *= 0.5) {
        const Vec2 trial = (p + delta).cwiseMax(lo).cwiseMin(hi);
        const double d = (evaluate(surface, trial.x(), trial.y()) - points[i]).squaredNorm();
        if (d < dist) p = trial, dist = d, improved = true;
      }
      if (!improved) break;
    }
    out[i] = p;
  }
  return out;
}

namespace spline_detail {

std::vector<double> point_errors(const BSplineSurface& s, std::span<const Vec3> points,
                                 std::span<const Vec2> params) {
  std::vector<double> e(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    e[i] = (evaluate(s, params[i].x(), params[i].y()) - points[i]).norm();
  return e;
}

FitErrors summarize(const std::vector<double>& e, double diagonal) {
  FitErrors r;
  double sum = 0;
  for (double x : e) r.max = std::max(r.max, x), sum += x * x;
  r.rms = std::sqrt(sum / static_cast<double>(e.size()));
  const double d = diagonal > 0 ? diagonal : 1.0;
  r.max_relative = r.max / d;
  r.rms_relative = r.rms / d;
  return r;
}

}  // namespace spline_detail

}  // namespace mercator
