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
Eigen::VectorXd polish(const Collocation& b, std::span<const Vec3> points, int d, ClpSimplex& model,
                       const Eigen::VectorXd& x) {
  const int k = b.unknowns;
  std::vector<Eigen::Triplet<double>> entries;
  std::vector<double> rhs;
  for (int p = 0; p < b.points(); ++p)
    for (int side = 0; side < 2; ++side) {
      const ClpSimplex::Status st = model.getRowStatus(2 * p + side);
      if (st != ClpSimplex::atUpperBound && st != ClpSimplex::atLowerBound &&
          st != ClpSimplex::isFixed)
        continue;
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

//! min t s.t. P_i - t <= (B c)_i <= P_i + t: columns c_0..c_{k-1} (free) and t >= 0, rows
//! (B c)_i - t <= P_i and (B c)_i + t >= P_i.
Eigen::VectorXd chebyshev_coordinate(const Collocation& b, std::span<const Vec3> points, int d) {
  const int k = b.unknowns, n = b.points();
  const double inf = std::numeric_limits<double>::max();
  std::vector<int> rows, cols;
  std::vector<double> values;
  rows.reserve(34 * static_cast<std::size_t>(n));
  cols.reserve(rows.capacity());
  values.reserve(rows.capacity());
  for (int p = 0; p < n; ++p)
    for (int side = 0; side < 2; ++side) {
      const int row = 2 * p + side;
      for (int r = 0; r < 16; ++r) {
        if (b.value[p * 16 + r] == 0) continue;
        rows.push_back(row);
        cols.push_back(b.column(p, r));
        values.push_back(b.value[p * 16 + r]);
      }
      rows.push_back(row);
      cols.push_back(k);
      values.push_back(side == 0 ? -1.0 : 1.0);
    }
  const CoinPackedMatrix matrix(true, rows.data(), cols.data(), values.data(),
                                static_cast<CoinBigIndex>(values.size()));
  std::vector<double> col_lb(k + 1, -inf), col_ub(k + 1, inf), objective(k + 1, 0.0);
  col_lb[k] = 0;
  objective[k] = 1;
  std::vector<double> row_lb(2 * n), row_ub(2 * n);
  for (int p = 0; p < n; ++p) {
    row_lb[2 * p] = -inf;
    row_ub[2 * p] = points[p][d];
    row_lb[2 * p + 1] = points[p][d];
    row_ub[2 * p + 1] = inf;
  }
  ClpSimplex model;
  model.setLogLevel(0);
  model.loadProblem(matrix, col_lb.data(), col_ub.data(), objective.data(), row_lb.data(),
                    row_ub.data());
  model.setPrimalTolerance(1e-10);
  model.setDualTolerance(1e-10);
  model.initialSolve();
  if (!model.isProvenOptimal())
    throw SolverError("Chebyshev fit: COIN-OR Clp stopped with status " +
                      std::to_string(model.status()) + " on coordinate " + std::to_string(d) +
                      "; use --norm irls:K instead");
  const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(model.primalColumnSolution(), k + 1);
  return polish(b, points, d, model, x);
}

}  // namespace

Eigen::MatrixXd solve_chebyshev(const Collocation& b, std::span<const Vec3> points) {
  Eigen::MatrixXd c(b.unknowns, 3);
  for (int d = 0; d < 3; ++d) c.col(d) = chebyshev_coordinate(b, points, d);
  return c;
}

}  // namespace mercator::spline_detail
