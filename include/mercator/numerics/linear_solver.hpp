//! \file linear_solver.hpp
//! Sparse linear systems A X = B with several right-hand sides (u and v): the direct and the
//! iterative solvers of thesis section 1.2.6.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <functional>
#include <string>
#include <vector>

namespace mercator {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

//! thesis 1.2.6: direct factorization or one of the iterative methods.
enum class SolverKind {
  direct,        //!< CHOLMOD supernodal Cholesky if symmetric, else UMFPACK LU; one factorization
  jacobi,        //!< M = D
  gauss_seidel,  //!< M = D + L
  sor,           //!< M = D + omega L (successive over-relaxation)
  cg,            //!< conjugate gradients (symmetric positive definite only)
  pcg,           //!< CG with the diagonal preconditioner M = diag(A) (Prop. 1.4)
  bicg,          //!< biconjugate gradients (non-symmetric), M = diag(A) (identity for eq. 1.15)
  bicgstab,      //!< stabilized BiCG (van der Vorst), right-preconditioned with M = diag(A)
  //! beyond the thesis: CG (symmetric) or BiCGSTAB preconditioned by one V-cycle of smoothed
  //! aggregation algebraic multigrid (Vanek, Mandel & Brezina 1996)
  amg,
};

//! Name as used on the command line ("gauss-seidel", ...); and the inverse.
[[nodiscard]] std::string to_string(SolverKind kind);
//! \throw InputError listing the valid names.
[[nodiscard]] SolverKind solver_kind_from_string(const std::string& name);

//! One iteration's convergence sample (thesis Fig. 1.19-1.23).
struct ConvergenceSample {
  int iteration = 0;      //!< k; sample 0 is the starting guess
  double residual = 0.0;  //!< ||B - A X(k)||_F / ||B||_F (Krylov methods: their recursive residual)
  double error = 0.0;     //!< e(k)/e(0) against `reference` (mean row distance), NaN without one
};

//! How a direct solve orders and factors A. `automatic` chooses by size (ALGORITHMS.md
//! "Solvers"); the forced choices exist for benchmarks and tests.
enum class DirectOrdering {
  automatic,          //!< AMD below 60k unknowns (LU: 150k), our nested dissection from there on
  amd,                //!< AMD, and (symmetric) no split unless `split` is `on`
  nested_dissection,  //!< our nested dissection, fully dissected
};
enum class DirectSplit {
  automatic,  //!< symmetric systems from 30k unknowns on (unless `ordering` is `amd`)
  off,
  on,  //!< symmetric: both sides of the first separator factored at once, then the separator
};
struct DirectSolverChoice {
  DirectOrdering ordering = DirectOrdering::automatic;
  DirectSplit split = DirectSplit::automatic;
  //! A structurally symmetric, non-symmetric A is first factored without pivoting (SupernodalLu,
  //! UMFPACK when a pivot is too small); false: UMFPACK only.
  bool pivot_free_lu = true;
};

struct SolverOptions {
  SolverKind kind = SolverKind::direct;
  //! A is symmetric positive definite (enables CHOLMOD, CG, PCG); checked: A(i,j) and A(j,i)
  //! may differ by at most 1e-12 max|A|.
  bool symmetric = false;
  double omega = 1.9;  //!< SOR relaxation, 0 < omega < 2 (thesis: 2 - eps); checked for sor only
  //! Iterative: stop when every column c has ||b_c - A x_c|| <= tolerance ||b_c|| (||B||_F for a
  //! zero column). Direct: converged when the relative residual is below max(tolerance, 1e-8).
  double tolerance = 1e-10;
  int max_iterations = 100000;  //!< iterative: give up after this many iterations
  bool record_trace = false;    //!< fill SolveStats::trace, one sample per iteration (and k = 0)
  const Eigen::MatrixXd* reference =
      nullptr;                  //!< exact solution for the normalized error e(k)/e(0)
  DirectSolverChoice direct{};  //!< kind = direct: ordering, split and LU
  //! Optional, called with each trace sample (k = 0, 1, ...), whether or not it is recorded.
  std::function<void(int iteration, double residual)> progress;
};

struct SolveStats {
  std::string method;  //!< "cholmod-supernodal" (-split: two-way split), "umfpack", "sparselu", or
                       //!< to_string(kind)
  int iterations = 0;  //!< 1 for a direct solve; iterative: until the last column converged
  double residual = 0.0;  //!< true ||B - A X||_F / ||B||_F of the returned X
  bool converged = false;
  double seconds_factorize = 0.0;  //!< symbolic + numeric factorization (direct), set-up (amg)
  double seconds_solve = 0.0;      //!< triangular solves or iterations
  std::vector<ConvergenceSample> trace;
};

struct LinearSolveResult {
  Eigen::MatrixXd x;  //!< rows(A) x cols(B)
  SolveStats stats;
};

//! Solves A X = B (all columns of B at once: one factorization, or one sweep of the matrix per
//! iteration for all columns). `x0` is the starting guess of the iterative methods (zero if null).
//! Non-convergence of an iterative method is reported in stats, not thrown.
//! \pre A square, B.rows() == A.rows(), all entries finite.
//! \throw InputError on mismatched sizes, non-finite entries or invalid options: cg/pcg on a
//!        non-symmetric system, symmetric = true for a matrix that is not, omega outside (0, 2)
//!        for sor, tolerance <= 0, max_iterations < 0, a zero diagonal entry for jacobi /
//!        gauss_seidel / sor, a non-positive one for pcg, more than 64 columns in B for an
//!        iterative method.
//! \throw SolverError when a direct factorization fails: A singular (a zero pivot, not positive
//!        definite when symmetric, or singular to working precision: residual above 1e-6).
[[nodiscard]] LinearSolveResult solve_linear(const SparseMatrix& A, const Eigen::MatrixXd& B,
                                             const SolverOptions& options = {},
                                             const Eigen::MatrixXd* x0 = nullptr);

}  // namespace mercator
