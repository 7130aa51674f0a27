//! \file solver_detail.hpp
//! Internals shared by the direct and the iterative solvers of linear_solver.hpp (not public).
#pragma once

#include "core/stopwatch.hpp"

#include <mercator/numerics/linear_solver.hpp>
#include <mercator/numerics/ordering.hpp>

#include <chrono>

namespace mercator::numerics_detail {

//! Most right-hand-side columns an iterative solve iterates together.
constexpr int kMaxIterativeColumns = 64;

//! Row-major matrix (compressed sparse rows) borrowed from an Eigen matrix; rows sorted.
struct CsrView {
  int n = 0;
  const int* ptr = nullptr;     //!< n + 1 row starts
  const int* idx = nullptr;     //!< column of each entry, ascending within a row
  const double* val = nullptr;  //!< value of each entry
};

using RowMajorMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

//! Advises the kernel to back the 2 MB-aligned part of [p, p + bytes) with transparent huge
//! pages (the first touch of each 4k page costs a trap on the virtual machines the benchmarks
//! run on). Advice only: failure is harmless.
void advise_huge_pages(void* p, size_t bytes);

//! malloc for large blocks (our own factors): from 2 MB on aligned to huge pages and advised to
//! use them. Released by std::free.
void* huge_page_malloc(size_t size);

//! ||B - A X||_F / ||B||_F (||B||_F replaced by 1 when B = 0). symmetric: A = A^T, so A X is
//! formed row by row from A's columns, in parallel.
[[nodiscard]] double relative_residual(const SparseMatrix& A, const Eigen::MatrixXd& B,
                                       const Eigen::MatrixXd& X, bool symmetric = false);

//! Per column c: (tolerance * (||b_c||, or ||B||_F for a zero column, or 1 when B = 0))^2, the
//! squared residual an iterative solve must reach.
[[nodiscard]] std::vector<double> residual_thresholds2(const Eigen::MatrixXd& B, double tolerance);

//! The true residual of an iterative solution X into stats: residual = ||B - A X||_F / ||B||_F,
//! converged = every column within its threshold (residual_thresholds2) and all finite.
void check_iterative_solution(const SparseMatrix& A, const Eigen::MatrixXd& B,
                              const Eigen::MatrixXd& X, const std::vector<double>& thresholds2,
                              SolveStats& stats);

//! Direct solve (CHOLMOD supernodal Cholesky when options.symmetric, else UMFPACK with an
//! Eigen::SparseLU fallback). A is compressed with sorted columns.
//! \throw SolverError when A is singular (or, when symmetric, not positive definite).
[[nodiscard]] LinearSolveResult solve_direct(const SparseMatrix& A, const Eigen::MatrixXd& B,
                                             const SolverOptions& options);

//! Iterative solve of thesis 1.2.6. A is compressed with sorted columns; `rows` is the same
//! matrix stored by rows; options are validated.
[[nodiscard]] LinearSolveResult solve_iterative(const SparseMatrix& A, const RowMajorMatrix& rows,
                                                const Eigen::MatrixXd& B,
                                                const SolverOptions& options,
                                                const Eigen::MatrixXd* x0);

}  // namespace mercator::numerics_detail
