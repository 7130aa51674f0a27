// Chebyshev (l_inf) B-spline fits as sparse linear programs solved by COIN-OR Clp (thesis 4.3.5).
#include <mercator/error.hpp>

#include "spline/detail/fit_system.hpp"

#include <Eigen/SparseQR>

#include <ClpSimplex.hpp>
#include <CoinPackedMatrix.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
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
    if (quadratic_) {
      model_.primal();
    } else if (first_) {
      model_.dual();
    } else {
      model_.dual();
    }
    first_ = false;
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
  bool first_ = true, quadratic_ = false;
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
Eigen::VectorXd chebyshev_coordinate(ActiveSetLp& lp, const Collocation& b,
                                     std::span<const Vec3> points, int d,
                                     const Eigen::VectorXd& start, ChebyshevStats& stats) {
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
                                ChebyshevStats& stats) {
  Eigen::MatrixXd c(b.unknowns, 3);
  for (int d = 0; d < 3; ++d) {
    ActiveSetLp lp(b, points, d, a, mu);
    const Eigen::VectorXd x = chebyshev_coordinate(lp, b, points, d, start.col(d), stats);
    c.col(d) =
        a && mu > 0 ? Eigen::VectorXd(x.head(b.unknowns)) : polish(b, points, d, lp.active(), x);
  }
  return c;
}

}  // namespace mercator::spline_detail
