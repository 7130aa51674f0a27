// Chebyshev (l_inf) B-spline fits as sparse linear programs solved by COIN-OR Clp (thesis 4.3.5).
#include <mercator/error.hpp>

#include "spline/detail/fit_system.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseQR>

#include <ClpSimplex.hpp>
#include <CoinPackedMatrix.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

namespace mercator::spline_detail {

namespace {

double max_residual(const Collocation& b, std::span<const Vec3> points, int d,
                    const Eigen::VectorXd& c) {
  double m = 0;
  for (int p = 0; p < b.points(); ++p) {
    double f = 0;
    for (int r = 0; r < 16; ++r) f += b.value[p * 16 + r] * c[b.column(p, r)];
    m = std::max(m, std::abs(f - points[p][d]));
  }
  return m;
}

//! Clp stops within its tolerances (1e-10 on the rows, but control points of an ill-conditioned
//! B move more); the optimal vertex solves its active rows exactly, (B c)_i -+ t = P_i, so they
//! are solved again by sparse QR and the result kept when its max error is not larger.
//! An active constraint: (B c)_p - t = P_p (side 0) or (B c)_p + t = P_p (side 1).
struct Active {
  int point, side;
};

Eigen::VectorXd polish(const Collocation& b, std::span<const Vec3> points, int d,
                       const std::vector<Active>& active, const Eigen::VectorXd& x) {
  const int k = b.unknowns;
  std::vector<Eigen::Triplet<double>> entries;
  std::vector<double> rhs;
  for (const auto [p, side] : active) {
    const int row = static_cast<int>(rhs.size());
    for (int r = 0; r < 16; ++r) entries.emplace_back(row, b.column(p, r), b.value[p * 16 + r]);
    entries.emplace_back(row, k, side == 0 ? -1.0 : 1.0);
    rhs.push_back(points[p][d]);
  }
  const Eigen::VectorXd lp = x.head(k);
  if (static_cast<int>(rhs.size()) < k + 1) return lp;
  Sparse a(static_cast<int>(rhs.size()), k + 1);
  a.setFromTriplets(entries.begin(), entries.end());
  a.makeCompressed();
  Eigen::SparseQR<Sparse, Eigen::COLAMDOrdering<int>> qr(a);
  if (qr.info() != Eigen::Success || qr.rank() < k + 1) return lp;
  const Eigen::VectorXd y = qr.solve(Eigen::Map<const Eigen::VectorXd>(rhs.data(), rhs.size()));
  if (!y.allFinite()) return lp;
  const Eigen::VectorXd c = y.head(k);
  return max_residual(b, points, d, c) <= max_residual(b, points, d, lp) ? c : lp;
}

constexpr double kInf = std::numeric_limits<double>::max();

//! The LP (or, with mu > 0, the QP of 4.3.5) on a subset of the points' constraint pairs, grown
//! by the points that violate the current optimum (an active-set / cutting-plane method): the
//! subset's optimum t_S bounds the full optimum from below, so once no point has an error above
//! t_S the subset's solution is the optimum of the full problem.
class ActiveSetLp {
 public:
  ActiveSetLp(const Collocation& b, std::span<const Vec3> points, int d, const Sparse* a, double mu)
      : b_(b), points_(points), d_(d), k_(b.unknowns) {
    model_.setLogLevel(0);
    std::vector<double> col_lb(k_ + 1, -kInf), col_ub(k_ + 1, kInf), objective(k_ + 1, 0.0);
    col_lb[k_] = 0;
    objective[k_] = 1;
    CoinPackedMatrix matrix;
    matrix.setDimensions(0, k_ + 1);
    model_.loadProblem(matrix, col_lb.data(), col_ub.data(), objective.data(), nullptr, nullptr);
    if (a && mu > 0) load_smoothing(*a, mu);
    model_.scaling(0);  // Clp scales wrongly once rows are added to a loaded model
    model_.setPrimalTolerance(1e-10);
    model_.setDualTolerance(1e-10);
  }

  //! Adds the two rows (B c)_p - t <= P_p and (B c)_p + t >= P_p of each point.
  void add(const std::vector<int>& add) {
    std::vector<CoinBigIndex> starts{0};
    std::vector<int> columns;
    std::vector<double> elements, lower, upper;
    for (int p : add) {
      const double target = points_[p][d_];
      for (int side = 0; side < 2; ++side) {
        for (int r = 0; r < 16; ++r) {
          if (b_.value[p * 16 + r] == 0) continue;
          columns.push_back(b_.column(p, r));
          elements.push_back(b_.value[p * 16 + r]);
        }
        columns.push_back(k_);
        elements.push_back(side == 0 ? -1.0 : 1.0);
        starts.push_back(static_cast<CoinBigIndex>(columns.size()));
        lower.push_back(side == 0 ? -kInf : target);
        upper.push_back(side == 0 ? target : kInf);
      }
      rows_point_.push_back(p);
    }
    model_.addRows(static_cast<int>(lower.size()), lower.data(), upper.data(), starts.data(),
                   columns.data(), elements.data());
  }

  //! Solves (dual simplex, warm from the previous basis: added rows keep it dual feasible).
  Eigen::VectorXd solve() {
    if (quadratic_)
      model_.primal();
    else
      model_.dual();
    if (!model_.isProvenOptimal())
      throw SolverError("Chebyshev fit: COIN-OR Clp stopped with status " +
                        std::to_string(model_.status()) + " on coordinate " + std::to_string(d_) +
                        "; use --norm irls:K instead");
    return Eigen::Map<const Eigen::VectorXd>(model_.primalColumnSolution(), k_ + 1);
  }

  [[nodiscard]] int points() const { return static_cast<int>(rows_point_.size()); }

  //! The rows at a bound: the constraints the optimal vertex satisfies with equality.
  [[nodiscard]] std::vector<Active> active() {
    std::vector<Active> out;
    for (std::size_t q = 0; q < rows_point_.size(); ++q)
      for (int side = 0; side < 2; ++side) {
        const ClpSimplex::Status st = model_.getRowStatus(static_cast<int>(2 * q) + side);
        if (st == ClpSimplex::atUpperBound || st == ClpSimplex::atLowerBound ||
            st == ClpSimplex::isFixed)
          out.push_back({rows_point_[q], side});
      }
    return out;
  }

 private:
  //! mu c^T A c: Clp minimizes c^T x + 1/2 x^T Q x with one triangle of Q given, Q = 2 mu A.
  void load_smoothing(const Sparse& a, double mu) {
    std::vector<int> rows, cols;
    std::vector<double> values;
    for (int c = 0; c < a.outerSize(); ++c)
      for (Sparse::InnerIterator it(a, c); it; ++it) {
        if (it.row() > it.col()) continue;
        rows.push_back(static_cast<int>(it.col()));
        cols.push_back(static_cast<int>(it.row()));
        values.push_back(2 * mu * it.value());
      }
    CoinPackedMatrix q(true, rows.data(), cols.data(), values.data(),
                       static_cast<CoinBigIndex>(values.size()));
    q.setDimensions(k_ + 1, k_ + 1);
    model_.loadQuadraticObjective(q);
    quadratic_ = true;
  }

  const Collocation& b_;
  std::span<const Vec3> points_;
  int d_, k_;
  ClpSimplex model_;
  std::vector<int> rows_point_;
  bool quadratic_ = false;
};

std::vector<double> residuals(const Collocation& b, std::span<const Vec3> points, int d,
                              const Eigen::VectorXd& c) {
  std::vector<double> e(points.size());
  for (int p = 0; p < b.points(); ++p) {
    double f = 0;
    for (int r = 0; r < 16; ++r) f += b.value[p * 16 + r] * c[b.column(p, r)];
    e[p] = f - points[p][d];
  }
  return e;
}

//! The Chebyshev LP min t s.t. -t <= (B c)_i - z_i <= t over all points, by a feasible
//! primal-dual interior-point method with Mehrotra's predictor-corrector: G x <= h with
//! x = (c, t), rows (B_i, -1) x <= z_i and (-B_i, -1) x <= -z_i, slacks s = h - G x > 0 and
//! multipliers y > 0 with G^T y = -(0, 1). Each Newton step solves G^T D G dx = rhs with
//! D = Y S^-1: its c block is B^T W B on the fit's 7x7-neighbour pattern (W = d+ + d-, sparse
//! Cholesky), bordered by one dense row and column for t (a Schur complement).
class ChebyshevIpm {
 public:
  ChebyshevIpm(const Collocation& b, std::span<const Vec3> points, int d)
      : b_(b), points_(points), d_(d), n_(b.points()), k_(b.unknowns) {
    grid_.size_v = b.size_v;
    grid_.size_u = b.unknowns / b.size_v;
  }

  //! Returns (c, t) once the duality gap s^T y is below 1e-12 t (or after 100 iterations),
  //! nothing when the Newton systems fail.
  std::optional<Eigen::VectorXd> solve(const Eigen::VectorXd& start, int& iterations) {
    c_ = start;
    const std::vector<double> e = residuals(b_, points_, d_, c_);
    t_ = 0;
    for (double x : e) t_ = std::max(t_, std::abs(x));
    t_ = 1.5 * t_ + 1e-300;
    sp_.resize(n_), sm_.resize(n_);
    for (int i = 0; i < n_; ++i) sp_[i] = t_ - e[i], sm_[i] = t_ + e[i];
    yp_.assign(n_, 0.5 / n_), ym_.assign(n_, 0.5 / n_);  // G^T y = -(0, 1)
    for (iterations = 0; iterations < 100; ++iterations) {
      const double gap = dot(sp_, yp_) + dot(sm_, ym_);  // = t - dual objective
      if (!std::isfinite(gap) || !factor()) return std::nullopt;
      if (gap <= 1e-12 * t_) break;
      if (!step(gap / (2.0 * n_))) return std::nullopt;
    }
    Eigen::VectorXd x(k_ + 1);
    x.head(k_) = c_;
    x[k_] = t_;
    return x;
  }

  //! The rows whose multiplier exceeds its slack (strict complementarity: the active set),
  //! at most k + 1 of them, of largest y / s.
  [[nodiscard]] std::vector<Active> active() const {
    std::vector<std::pair<double, Active>> rows;
    for (int i = 0; i < n_; ++i) {
      if (yp_[i] > sp_[i]) rows.push_back({yp_[i] / sp_[i], {i, 0}});
      if (ym_[i] > sm_[i]) rows.push_back({ym_[i] / sm_[i], {i, 1}});
    }
    std::sort(rows.begin(), rows.end(),
              [](const auto& x, const auto& y) { return x.first > y.first; });
    std::vector<Active> out;
    for (std::size_t q = 0; q < rows.size() && q <= static_cast<std::size_t>(k_); ++q)
      out.push_back(rows[q].second);
    return out;
  }

 private:
  struct Direction {
    Eigen::VectorXd c;
    double t = 0;
    std::vector<double> sp, sm, yp, ym;
  };

  static double dot(const std::vector<double>& x, const std::vector<double>& y) {
    double s = 0;
    for (std::size_t i = 0; i < x.size(); ++i) s += x[i] * y[i];
    return s;
  }

  double row_times(int p, const Eigen::VectorXd& c) const {
    double f = 0;
    for (int r = 0; r < 16; ++r) f += b_.value[p * 16 + r] * c[b_.column(p, r)];
    return f;
  }

  //! Factors G^T D G for the current s, y.
  bool factor() {
    std::vector<double> w(n_);
    border_ = Eigen::VectorXd::Zero(k_);
    corner_ = 0;
    dual_residual_c_ = Eigen::VectorXd::Zero(k_);  // G^T y + (0, 1), zero up to rounding
    dual_residual_t_ = 1;
    for (int i = 0; i < n_; ++i) {
      const double dp = yp_[i] / sp_[i], dm = ym_[i] / sm_[i];
      w[i] = dp + dm;
      corner_ += w[i];
      dual_residual_t_ -= yp_[i] + ym_[i];
      for (int r = 0; r < 16; ++r) {
        border_[b_.column(i, r)] += (dm - dp) * b_.value[i * 16 + r];
        dual_residual_c_[b_.column(i, r)] += (yp_[i] - ym_[i]) * b_.value[i * 16 + r];
      }
    }
    Sparse m = to_sparse(normal_matrix(grid_, b_, w), 1.0, nullptr, 0);
    // control points without data under their support: any value is optimal; a tiny ridge
    // keeps the factorization defined
    const double ridge = 1e-12 * std::max(m.diagonal().maxCoeff(), 1e-300);
    for (int j = 0; j < k_; ++j) m.coeffRef(j, j) += ridge;
    llt_.compute(m);
    if (llt_.info() != Eigen::Success) return false;
    a_border_ = llt_.solve(border_);
    schur_ = corner_ - border_.dot(a_border_);
    return llt_.info() == Eigen::Success && schur_ > 0 && a_border_.allFinite();
  }

  //! The Newton direction for the complementarity residuals (rp, rm) (S dy + Y ds = r).
  Direction newton(const std::vector<double>& rp, const std::vector<double>& rm) const {
    Eigen::VectorXd gc = dual_residual_c_;
    double gt = dual_residual_t_;
    for (int i = 0; i < n_; ++i) {
      const double up = rp[i] / sp_[i], um = rm[i] / sm_[i];
      for (int r = 0; r < 16; ++r) gc[b_.column(i, r)] += (up - um) * b_.value[i * 16 + r];
      gt -= up + um;
    }
    Direction dx;  // G^T D G dx = -(G^T y + q) - G^T S^-1 r
    const Eigen::VectorXd a_rhs = llt_.solve(-gc);
    dx.t = (-gt - border_.dot(a_rhs)) / schur_;
    dx.c = a_rhs - a_border_ * dx.t;
    dx.sp.resize(n_), dx.sm.resize(n_), dx.yp.resize(n_), dx.ym.resize(n_);
    for (int i = 0; i < n_; ++i) {
      const double bd = row_times(i, dx.c);
      dx.sp[i] = dx.t - bd;  // ds = -G dx
      dx.sm[i] = dx.t + bd;
      dx.yp[i] = (rp[i] - yp_[i] * dx.sp[i]) / sp_[i];
      dx.ym[i] = (rm[i] - ym_[i] * dx.sm[i]) / sm_[i];
    }
    return dx;
  }

  static double max_step(const std::vector<double>& x, const std::vector<double>& dx,
                         const std::vector<double>& y, const std::vector<double>& dy) {
    double a = 1;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (dx[i] < 0) a = std::min(a, -x[i] / dx[i]);
      if (dy[i] < 0) a = std::min(a, -y[i] / dy[i]);
    }
    return a;
  }

  //! One predictor-corrector step from the factored system.
  bool step(double mu) {
    std::vector<double> rp(n_), rm(n_);
    for (int i = 0; i < n_; ++i) rp[i] = -sp_[i] * yp_[i], rm[i] = -sm_[i] * ym_[i];
    const Direction aff = newton(rp, rm);
    const double ap = max_step(sp_, aff.sp, sm_, aff.sm), ad = max_step(yp_, aff.yp, ym_, aff.ym);
    double mu_aff = 0;
    for (int i = 0; i < n_; ++i)
      mu_aff += (sp_[i] + ap * aff.sp[i]) * (yp_[i] + ad * aff.yp[i]) +
                (sm_[i] + ap * aff.sm[i]) * (ym_[i] + ad * aff.ym[i]);
    mu_aff /= 2.0 * n_;
    const double sigma = std::pow(std::clamp(mu_aff / mu, 0.0, 1.0), 3);
    for (int i = 0; i < n_; ++i) {
      rp[i] += sigma * mu - aff.sp[i] * aff.yp[i];
      rm[i] += sigma * mu - aff.sm[i] * aff.ym[i];
    }
    const Direction dx = newton(rp, rm);
    const double p = std::min(1.0, 0.995 * max_step(sp_, dx.sp, sm_, dx.sm));
    const double q = std::min(1.0, 0.995 * max_step(yp_, dx.yp, ym_, dx.ym));
    if (!dx.c.allFinite() || !std::isfinite(dx.t)) return false;
    c_ += p * dx.c;
    t_ += p * dx.t;
    for (int i = 0; i < n_; ++i) {
      sp_[i] += p * dx.sp[i], sm_[i] += p * dx.sm[i];
      yp_[i] += q * dx.yp[i], ym_[i] += q * dx.ym[i];
    }
    return true;
  }

  const Collocation& b_;
  std::span<const Vec3> points_;
  int d_, n_, k_;
  BSplineSurface grid_;
  Eigen::VectorXd c_;
  double t_ = 0;
  std::vector<double> sp_, sm_, yp_, ym_;
  Eigen::SimplicialLLT<Sparse> llt_;
  Eigen::VectorXd border_, a_border_, dual_residual_c_;
  double corner_ = 0, schur_ = 0, dual_residual_t_ = 0;
};

//! Per knot span (the index of its first basis function), the `per_span` points of largest
//! positive `score` and the `per_span` of most negative score, each only where its score's
//! magnitude exceeds `floor`.
std::vector<int> extremes_per_span(const Collocation& b, const std::vector<double>& score,
                                   const std::vector<char>& skip, double floor, int per_span) {
  const int q = per_span;
  std::vector<int> best(static_cast<std::size_t>(b.unknowns) * 2 * q, -1);
  for (int p = 0; p < b.points(); ++p) {
    if (skip[p] || !(std::abs(score[p]) > floor)) continue;
    int* slot = best.data() + (static_cast<std::size_t>(b.first[p]) * 2 + (score[p] < 0)) * q;
    int candidate = p;  // insertion into the span's descending list of |score|
    for (int j = 0; j < q && candidate >= 0; ++j)
      if (slot[j] < 0 || std::abs(score[candidate]) > std::abs(score[slot[j]]))
        std::swap(slot[j], candidate);
  }
  std::vector<int> out;
  for (int p : best)
    if (p >= 0) out.push_back(p);
  return out;
}

//! One coordinate of the Chebyshev fit on a growing active set: it starts with the points of
//! largest error of either sign of the starting fit in every knot span; each round adds, per
//! span and sign, the point of largest error above the current optimum t_S (beyond Clp's
//! tolerance), until none is left: then t_S, a lower bound of the full problem's optimum, is
//! attained by a surface feasible for all points, the optimum.
template <class Lp>
Eigen::VectorXd chebyshev_coordinate(Lp& lp, const Collocation& b, std::span<const Vec3> points,
                                     int d, const Eigen::VectorXd& start, ChebyshevStats& stats) {
  const int k = b.unknowns, n = b.points();
  std::vector<char> in(static_cast<std::size_t>(n), 0);
  double scale = 1;
  for (int p = 0; p < n; ++p) scale = std::max(scale, std::abs(points[p][d]));
  std::vector<int> add = extremes_per_span(b, residuals(b, points, d, start), in, -1, 1);
  Eigen::VectorXd x;
  for (int round = 1; !add.empty(); ++round) {
    for (int p : add) in[p] = 1;
    lp.add(add);
    x = lp.solve();
    stats.rounds = std::max(stats.rounds, round);
    const double bound = x[k] * (1 + 1e-9) + 1e-12 * scale;
    add = extremes_per_span(b, residuals(b, points, d, x), in, bound, 1);
  }
  stats.points_used = std::max(stats.points_used, lp.points());
  return x;
}

}  // namespace

Eigen::MatrixXd solve_chebyshev(const Collocation& b, std::span<const Vec3> points,
                                const Eigen::MatrixXd& start, const Sparse* a, double mu,
                                int simplex_max_unknowns, ChebyshevStats& stats) {
  Eigen::MatrixXd c(b.unknowns, 3);
  for (int d = 0; d < 3; ++d) {
    double scale = 1;
    for (const Vec3& p : points) scale = std::max(scale, std::abs(p[d]));
    if (max_residual(b, points, d, start.col(d)) <= 1e-13 * scale) {  // reproduced (x, y of
      c.col(d) = start.col(d);  // --param xy): the optimum t = 0 up to rounding
      continue;
    }
    if (a && mu > 0) {  // the smooth Chebyshev QP
      ActiveSetLp qp(b, points, d, a, mu);
      c.col(d) = chebyshev_coordinate(qp, b, points, d, start.col(d), stats).head(b.unknowns);
      continue;
    }
    ChebyshevIpm ipm(b, points, d);
    int iterations = 0;
    std::optional<Eigen::VectorXd> x;
    if (b.unknowns > simplex_max_unknowns) x = ipm.solve(start.col(d), iterations);
    if (x) {
      const std::vector<Active> active = ipm.active();
      stats.interior_point = true;
      stats.rounds = std::max(stats.rounds, iterations);
      stats.points_used = std::max(stats.points_used, static_cast<int>(active.size()));
      c.col(d) = polish(b, points, d, active, *x);
    } else {  // the simplex on a growing active set
      ActiveSetLp lp(b, points, d, nullptr, 0.0);
      const Eigen::VectorXd y = chebyshev_coordinate(lp, b, points, d, start.col(d), stats);
      c.col(d) = polish(b, points, d, lp.active(), y);
    }
  }
  return c;
}

}  // namespace mercator::spline_detail
