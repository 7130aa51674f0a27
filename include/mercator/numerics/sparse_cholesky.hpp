//! \file sparse_cholesky.hpp
//! Repeated Cholesky factorizations of symmetric positive definite matrices of one fixed pattern
//! (Newton's method, or a single direct solve): the ordering and the symbolic analysis once, each
//! factorization numeric only, optionally split in two halves factored on two threads.
#pragma once

#include <mercator/numerics/linear_solver.hpp>
#include <mercator/numerics/ordering.hpp>

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace mercator {

//! The lower triangle of an n x n symmetric matrix in compressed columns: column j's entries are
//! row_index[col_start[j] .. col_start[j + 1]), rows sorted, the diagonal present in every column.
//! Values are passed to SparseCholesky::factorize in the same order.
struct LowerPattern {
  int n = 0;
  std::vector<int> col_start;  //!< n + 1 entries
  std::vector<int> row_index;
};

//! Supernodal Cholesky factorization (CHOLMOD) of A + shift I for a fixed pattern.
//!
//! The elimination order is the caller's `order.perm` (AMD when it is empty). When `order`
//! carries a first split (part_a, part_b > 0, no entry of A joining the sides), the factorization
//! is split there: A(P, P) = [A11 0 A13; 0 A22 A23; A31 A32 A33]. Each side bordered by the
//! separator, M_k = [Akk Ak3; A3k A33] = L_k L_k^T, is factored on its own thread; the last block
//! of L_k gives L_k33 L_k33^T = A33 - A3k Akk^-1 Ak3, so the separator's Schur complement is
//! S = L_133 L_133^T + L_233 L_233^T - A33, dense (a separator of a 2D mesh has O(sqrt n)
//! vertices), factored by LAPACK. CHOLMOD alone leaves the second of two cores idle (its BLAS
//! calls are too small to share). A split that is too unbalanced (a side under 10% of the
//! unknowns) or whose separator exceeds 6,000 unknowns is not used: the matrix is factored whole.
class SparseCholesky {
 public:
  //! Orders and analyzes the pattern (symbolic factorization).
  //! \throw InputError if the pattern is malformed or order.perm is not a permutation of n.
  //! \throw SolverError if CHOLMOD cannot analyze it (out of memory).
  SparseCholesky(LowerPattern pattern, const NestedDissection& order);
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  //! Factors A + shift I, A's lower-triangle values given in the pattern's order. Returns false
  //! when that matrix is not positive definite (failed_unknown() tells where).
  //! \throw SolverError when CHOLMOD fails otherwise (out of memory).
  [[nodiscard]] bool factorize(const double* values, double shift = 0.0);

  //! X = (A + shift I)^-1 B with the last factorization.
  //! \throw std::logic_error unless the last factorize returned true and B.rows() == n.
  [[nodiscard]] Eigen::MatrixXd solve(const Eigen::MatrixXd& B) const;

  //! Whether the factorization is split in two halves (see the class comment).
  [[nodiscard]] bool is_split() const;
  //! After a failed factorize: an unknown (original index) whose pivot was not positive.
  [[nodiscard]] int failed_unknown() const;
  //! Floating-point operations of one numeric factorization (CHOLMOD's count, both sides and
  //! the dense Schur complement when split).
  [[nodiscard]] double flops() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

//! The lower triangle of a compressed sorted symmetric matrix, both triangles stored (pattern and
//! values in the order SparseCholesky::factorize reads them).
[[nodiscard]] LowerPattern lower_pattern(const SparseMatrix& A, std::vector<double>* values);

}  // namespace mercator
