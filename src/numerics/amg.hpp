//! \file amg.hpp
//! Smoothed-aggregation algebraic multigrid (Vanek, Mandel & Brezina 1996), the preconditioner of
//! SolverKind::amg (beyond the thesis): CG for symmetric systems, BiCGSTAB otherwise. Not public.
#pragma once

#include "numerics/solver_detail.hpp"

#include <Eigen/LU>

#include <vector>

namespace mercator::numerics_detail {

//! The levels of A: each coarser matrix is R A P with the smoothed aggregation prolongator P
//! and R = P^T; the coarsest is factored densely. One V(1,1) cycle with a forward Gauss-Seidel
//! sweep before and a backward one after the coarse correction is the preconditioner: for a
//! symmetric A it is symmetric positive definite, as CG needs.
class AmgHierarchy {
 public:
  //! Per-level vectors of one V-cycle; one per concurrently solved column.
  struct Workspace {
    std::vector<std::vector<double>> x, b, r;
  };

  //! \pre A square, by rows, compressed with each row's columns ascending (the forward sweep
  //! stops at the diagonal), every diagonal entry non-zero; A outlives the hierarchy (its finest
  //! level, not copied: a temporary, or a copy of the hierarchy, would leave it dangling).
  explicit AmgHierarchy(const RowMajorMatrix& A);
  AmgHierarchy(RowMajorMatrix&&) = delete;
  AmgHierarchy(const AmgHierarchy&) = delete;
  AmgHierarchy& operator=(const AmgHierarchy&) = delete;

  //! z = M^{-1} r (one V-cycle from zero).
  void apply(const double* r, double* z, Workspace& w) const;
  [[nodiscard]] Workspace workspace() const;
  [[nodiscard]] int num_levels() const { return static_cast<int>(levels_.size()) + 1; }
  //! Sum of the non-zeros of all levels over those of A (operator complexity).
  [[nodiscard]] double operator_complexity() const { return complexity_; }

 private:
  struct Level {
    RowMajorMatrix a;  //!< this level's matrix (empty on level 0: *finest_)
    RowMajorMatrix p;  //!< prolongator to it from the next coarser level
    RowMajorMatrix r;  //!< P^T
    std::vector<double> inv_diag;
  };
  void cycle(int level, const double* b, double* x, Workspace& w) const;
  [[nodiscard]] const RowMajorMatrix& matrix(int level) const;

  const RowMajorMatrix* finest_;
  std::vector<Level> levels_;  //!< finest first; the coarsest matrix is in coarse_
  Eigen::PartialPivLU<Eigen::MatrixXd> coarse_;
  int coarse_n_ = 0;
  double complexity_ = 1.0;
};

//! Solves A X = B column by column with AMG-preconditioned CG (options.symmetric) or BiCGSTAB;
//! the columns run in parallel unless a trace or progress is asked for (then in lockstep, so
//! that each sample covers all columns). stats.seconds_factorize is the hierarchy's set-up.
[[nodiscard]] LinearSolveResult solve_amg(const SparseMatrix& A, const RowMajorMatrix& rows,
                                          const Eigen::MatrixXd& B, const SolverOptions& options,
                                          const Eigen::MatrixXd* x0);

}  // namespace mercator::numerics_detail
