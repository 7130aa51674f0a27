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
  bicg,          //!< biconjugate gradients (non-symmetric)
  bicgstab,      //!< stabilized BiCG (van der Vorst)
};

//! Name as used on the command line ("gauss-seidel", ...); and the inverse.
[[nodiscard]] std::string to_string(SolverKind kind);
//! \throw InputError listing the valid names.
[[nodiscard]] SolverKind solver_kind_from_string(const std::string& name);

//! One iteration's convergence sample (thesis Fig. 1.19-1.23).
struct ConvergenceSample {
  int iteration = 0;
  double residual = 0.0;  //!< ||B - A X||_F / ||B||_F
  double error = 0.0;     //!< e(k)/e(0) against `reference` (mean row distance), NaN without one
};

struct SolverOptions {
  SolverKind kind = SolverKind::direct;
  bool symmetric = false;          //!< A is symmetric positive definite (enables CHOLMOD, CG, PCG)
  double omega = 1.9;              //!< SOR relaxation, 0 < omega < 2 (thesis: 2 - eps)
  double tolerance = 1e-10;        //!< iterative: stop when the relative residual is below this
  int max_iterations = 100000;     //!< iterative: give up after this many iterations
  bool record_trace = false;       //!< fill SolveStats::trace, one sample per iteration
  const Eigen::MatrixXd* reference = nullptr;  //!< exact solution for the normalized error e(k)/e(0)
  std::function<void(int iteration, double residual)> progress;  //!< optional, every iteration
};

struct SolveStats {
  std::string method;  //!< "cholmod-supernodal", "umfpack", "pcg", ...
  int iterations = 0;  //!< 1 for a direct solve
  double residual = 0.0;
  bool converged = false;
  double seconds_factorize = 0.0;  //!< symbolic + numeric factorization (direct)
  double seconds_solve = 0.0;      //!< triangular solves or iterations
  std::vector<ConvergenceSample> trace;
};

struct LinearSolveResult {
  Eigen::MatrixXd x;  //!< rows(A) x cols(B)
  SolveStats stats;
};

//! Solves A X = B. `x0` is the starting guess of the iterative methods (zero if null).
//! Non-convergence is reported in stats, not thrown.
//! \throw InputError on mismatched sizes or invalid options (cg on a non-symmetric system,
//!        omega outside (0, 2)); SolverError when a direct factorization fails (singular A).
[[nodiscard]] LinearSolveResult solve_linear(const SparseMatrix& A, const Eigen::MatrixXd& B,
                                             const SolverOptions& options = {},
                                             const Eigen::MatrixXd* x0 = nullptr);

}  // namespace mercator
