//! \file fit_system.hpp
//! The linear algebra of the fits (thesis 4.3): the collocation matrix B (16 entries a row), the
//! normal matrix B^T W B and the smoothness matrix A on their common 7x7-neighbour pattern,
//! their solution, smooth interpolation (4.2) and the Chebyshev LP (4.3.5).
#pragma once

#include <mercator/spline/fit.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <span>
#include <vector>

namespace mercator::spline_detail {

using Sparse = Eigen::SparseMatrix<double>;

//! B: row i holds N_{a}(u_i) N_{b}(v_i) for the 16 basis functions non-zero at p_i.
struct Collocation {
  int unknowns = 0;  //!< k = size_u * size_v
  int size_v = 0;
  std::vector<int> first;     //!< per point: index of its first basis function (i * size_v + j)
  std::vector<double> value;  //!< per point: 16 values, a * 4 + b for N_{i+a} N_{j+b}

  [[nodiscard]] int points() const { return static_cast<int>(first.size()); }
  [[nodiscard]] int column(int point, int r) const {
    return first[point] + (r / 4) * size_v + (r % 4);
  }
};

//! A k x k matrix whose entry ((i, j), (i + di, j + dj)) is value[row * 49 + (di+3) * 7 + dj+3]
//! for |di|, |dj| <= 3: the pattern of every matrix of the fit (supports overlap).
struct StencilMatrix {
  int size_u = 0, size_v = 0;
  std::vector<double> value;
};

[[nodiscard]] Collocation collocation(const BSplineSurface& s, std::span<const Vec2> params);
//! B^T W B (W = identity when weights is empty).
[[nodiscard]] StencilMatrix normal_matrix(const BSplineSurface& s, const Collocation& b,
                                          std::span<const double> weights);
//! B^T W P, k x 3.
[[nodiscard]] Eigen::MatrixXd normal_rhs(const Collocation& b, std::span<const Vec3> points,
                                         std::span<const double> weights);
//! A of J(F) = sum over coordinates c^T A c, integrals exact by Gauss quadrature per knot span.
[[nodiscard]] StencilMatrix smoothness_matrix(const BSplineSurface& s,
                                              const SmoothingFunctional& functional);
[[nodiscard]] double frobenius_norm(const StencilMatrix& a);
//! alpha * a + beta * b as a compressed sparse matrix.
[[nodiscard]] Sparse to_sparse(const StencilMatrix& a, double alpha, const StencilMatrix* b,
                               double beta);
//! Solves the symmetric positive definite system. \throw SolverError if it is singular.
[[nodiscard]] Eigen::MatrixXd solve_spd(const Sparse& m, const Eigen::MatrixXd& rhs);
//! The smooth interpolant of (4.2): [A B^T; B 0] [c; lambda] = [0; P]. \throw SolverError if
//! the system is singular.
[[nodiscard]] Eigen::MatrixXd solve_interpolation(const Sparse& a, const Collocation& b,
                                                  std::span<const Vec3> points);
//! Chebyshev fit per coordinate: min mu c^T A c + t subject to -t <= (B c)_i - P_i <= t (thesis
//! 4.3.5; an LP when mu = 0 or a is null, else the smooth Chebyshev QP), by COIN-OR Clp on a
//! growing active set of points (exact: it stops when no point is above the subset's optimum).
//! `start` (k x 3 control points, e.g. a least-squares fit) picks the first points: the largest
//! errors of either sign per knot span. Rounds and points used go to stats (maxima over x, y, z).
//! \throw SolverError if Clp does not find the optimum.
[[nodiscard]] Eigen::MatrixXd solve_chebyshev(const Collocation& b, std::span<const Vec3> points,
                                              const Eigen::MatrixXd& start, const Sparse* a,
                                              double mu, int simplex_max_unknowns,
                                              ChebyshevStats& stats);

//! |F(u_i, v_i) - p_i| of every point.
[[nodiscard]] std::vector<double> point_errors(const BSplineSurface& s,
                                               std::span<const Vec3> points,
                                               std::span<const Vec2> params);
//! Max and RMS of the errors, absolute and relative to the diagonal (1 when it is 0).
[[nodiscard]] FitErrors summarize(const std::vector<double>& e, double diagonal);

}  // namespace mercator::spline_detail
