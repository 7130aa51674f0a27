// Entry point of the linear solvers: names, precondition checks, dispatch (thesis 1.2.6).
#include <mercator/error.hpp>
#include <mercator/numerics/linear_solver.hpp>

#include "core/parallel.hpp"
#include "numerics/amg.hpp"
#include "numerics/solver_detail.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <functional>
#include <sstream>
#include <utility>

namespace mercator {

using core_detail::for_range;
using core_detail::keep_least;
using core_detail::reduce_range;
using core_detail::sum_range;

namespace {

constexpr std::array<std::pair<SolverKind, const char*>, 9> kSolverNames = {{
    {SolverKind::direct, "direct"},
    {SolverKind::jacobi, "jacobi"},
    {SolverKind::gauss_seidel, "gauss-seidel"},
    {SolverKind::sor, "sor"},
    {SolverKind::cg, "cg"},
    {SolverKind::pcg, "pcg"},
    {SolverKind::bicg, "bicg"},
    {SolverKind::bicgstab, "bicgstab"},
    {SolverKind::amg, "amg"},
}};

//! True when the row indices of every column are strictly ascending.
bool has_sorted_columns(const SparseMatrix& A) {
  const int* ptr = A.outerIndexPtr();
  const int* idx = A.innerIndexPtr();
  for (Eigen::Index j = 0; j < A.outerSize(); ++j)
    for (int p = ptr[j] + 1; p < ptr[j + 1]; ++p)
      if (idx[p] <= idx[p - 1]) return false;
  return true;
}

void check_finite(const SparseMatrix& A) {
  for (Eigen::Index j = 0; j < A.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(A, j); it; ++it)
      if (!std::isfinite(it.value())) {
        std::ostringstream msg;
        msg << "solve_linear: A(" << it.row() << ", " << it.col() << ") = " << it.value()
            << " is not finite; check the weights that assembled the matrix";
        throw InputError(msg.str());
      }
}

void check_finite(const Eigen::MatrixXd& M, const char* name) {
  for (Eigen::Index c = 0; c < M.cols(); ++c)
    for (Eigen::Index r = 0; r < M.rows(); ++r)
      if (!std::isfinite(M(r, c))) {
        std::ostringstream msg;
        msg << "solve_linear: " << name << "(" << r << ", " << c << ") = " << M(r, c)
            << " is not finite";
        throw InputError(msg.str());
      }
}

//! a_ji for the entry p = (i, j) of A (columns sorted): found by binary search in column i, 0 if
//! column i has no row j.
double mirrored_value(const SparseMatrix& A, int j, int p) {
  const int i = A.innerIndexPtr()[p];
  const int* begin = A.innerIndexPtr() + A.outerIndexPtr()[i];
  const int* end = A.innerIndexPtr() + A.outerIndexPtr()[i + 1];
  const int* at = std::lower_bound(begin, end, j);
  return at != end && *at == j ? A.valuePtr()[at - A.innerIndexPtr()] : 0.0;
}

//! Every a_ij equals a_ji to 1e-12 of max |a_ij| (an entry missing on one side counts as zero);
//! else InputError naming the first such pair by column. Each entry's mirror is found by
//! binary search in its row's column, in parallel over the columns: no transposed copy (at
//! 534k unknowns that copy took 0.15 s).
void check_symmetric(const SparseMatrix& A) {
  const int n = static_cast<int>(A.cols());
  const int* ptr = A.outerIndexPtr();
  const double* val = A.valuePtr();
  const double max_abs = reduce_range(
      A.nonZeros(), 0.0,
      [&](const tbb::blocked_range<Eigen::Index>& r, double m) {
        for (Eigen::Index p = r.begin(); p < r.end(); ++p) m = std::max(m, std::abs(val[p]));
        return m;
      },
      [](double a, double b) { return std::max(a, b); }, Eigen::Index{1 << 16});
  const double tol = 1e-12 * max_abs;
  auto column_is_symmetric = [&](int j) {
    for (int p = ptr[j]; p < ptr[j + 1]; ++p)
      if (std::abs(val[p] - mirrored_value(A, j, p)) > tol) return false;
    return true;
  };
  std::atomic<int> first_bad{n};
  for_range(
      n,
      [&](const tbb::blocked_range<int>& r) {
        for (int j = r.begin(); j < r.end() && j < first_bad.load(std::memory_order_relaxed); ++j)
          if (!column_is_symmetric(j)) {
            keep_least(first_bad, j);
            return;
          }
      },
      2048);
  const int j = first_bad.load();
  if (j == n) return;
  for (int p = ptr[j]; p < ptr[j + 1]; ++p) {
    const double a_ij = val[p], a_ji = mirrored_value(A, j, p);
    if (std::abs(a_ij - a_ji) <= tol) continue;
    std::ostringstream msg;
    msg.precision(17);
    msg << "solve_linear: symmetric = true but A(" << A.innerIndexPtr()[p] << ", " << j
        << ") = " << a_ij << " differs from A(" << j << ", " << A.innerIndexPtr()[p]
        << ") = " << a_ji << "; pass symmetric = false (and use direct, bicg or bicgstab)";
    throw InputError(msg.str());
  }
}

bool is_iterative(SolverKind kind) {
  return kind != SolverKind::direct;
}

}  // namespace

std::string to_string(SolverKind kind) {
  for (const auto& [k, name] : kSolverNames)
    if (k == kind) return name;
  throw InputError("to_string: unknown SolverKind value " + std::to_string(static_cast<int>(kind)));
}

SolverKind solver_kind_from_string(const std::string& name) {
  for (const auto& [k, n] : kSolverNames)
    if (name == n) return k;
  std::string valid;
  for (const auto& [k, n] : kSolverNames) valid += std::string(valid.empty() ? "" : ", ") + n;
  throw InputError("unknown solver '" + name + "'; valid solvers: " + valid);
}

LinearSolveResult solve_linear(const SparseMatrix& A_in, const Eigen::MatrixXd& B,
                               const SolverOptions& options, const Eigen::MatrixXd* x0) {
  // ---- preconditions (release builds too)
  if (A_in.rows() != A_in.cols())
    throw InputError("solve_linear: A is " + std::to_string(A_in.rows()) + " x " +
                     std::to_string(A_in.cols()) + "; the matrix must be square");
  const Eigen::Index n = A_in.rows();
  if (B.rows() != n)
    throw InputError("solve_linear: B has " + std::to_string(B.rows()) + " rows but A has " +
                     std::to_string(n) + "; they must match");
  if (x0 && (x0->rows() != n || x0->cols() != B.cols()))
    throw InputError("solve_linear: x0 is " + std::to_string(x0->rows()) + " x " +
                     std::to_string(x0->cols()) + " but must be " + std::to_string(n) + " x " +
                     std::to_string(B.cols()) + " like the solution");
  if (options.reference &&
      (options.reference->rows() != n || options.reference->cols() != B.cols()))
    throw InputError("solve_linear: reference is " + std::to_string(options.reference->rows()) +
                     " x " + std::to_string(options.reference->cols()) + " but must be " +
                     std::to_string(n) + " x " + std::to_string(B.cols()) + " like the solution");
  if (options.kind == SolverKind::sor && !(options.omega > 0.0 && options.omega < 2.0))
    throw InputError("solve_linear: SOR relaxation omega = " + std::to_string(options.omega) +
                     " is outside (0, 2), where SOR cannot converge (thesis 1.2.6)");
  if ((options.kind == SolverKind::cg || options.kind == SolverKind::pcg) && !options.symmetric)
    throw InputError("solve_linear: cg needs a symmetric system; use bicg or bicgstab");
  if (is_iterative(options.kind)) {
    if (!(options.tolerance > 0.0) || !std::isfinite(options.tolerance))
      throw InputError("solve_linear: tolerance = " + std::to_string(options.tolerance) +
                       " must be positive and finite");
    if (options.max_iterations < 0)
      throw InputError("solve_linear: max_iterations = " + std::to_string(options.max_iterations) +
                       " must be >= 0");
  }
  if (n > 0 && options.kind != SolverKind::direct && A_in.nonZeros() == 0)
    throw InputError("solve_linear: A has no entries");

  // ---- compressed, sorted storage (a copy only when the caller's matrix is not)
  SparseMatrix copy;
  const SparseMatrix* A = &A_in;
  if (!A_in.isCompressed() || !has_sorted_columns(A_in)) {
    numerics_detail::RowMajorMatrix t = A_in;  // storage-order conversion sorts
    copy = t;
    A = &copy;
  }
  check_finite(*A);
  check_finite(B, "B");
  if (x0) check_finite(*x0, "x0");
  if (options.reference) check_finite(*options.reference, "reference");

  if (B.cols() == 0 || n == 0) {
    LinearSolveResult result;
    result.x = Eigen::MatrixXd::Zero(n, B.cols());
    result.stats.method = options.kind == SolverKind::direct
                              ? (options.symmetric ? "cholmod-supernodal" : "umfpack")
                              : to_string(options.kind);
    result.stats.converged = true;
    return result;
  }

  if (options.symmetric) check_symmetric(*A);
  if (options.kind == SolverKind::direct) return numerics_detail::solve_direct(*A, B, options);
  const numerics_detail::RowMajorMatrix rows = *A;
  if (options.kind == SolverKind::amg) return numerics_detail::solve_amg(*A, rows, B, options, x0);
  return numerics_detail::solve_iterative(*A, rows, B, options, x0);
}

namespace numerics_detail {

double relative_residual(const SparseMatrix& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& X,
                         bool symmetric) {
  const double bnorm = B.norm();
  double rnorm = 0.0;
  if (!symmetric) {
    rnorm = (B - A * X).norm();
  } else {  // A X = A^T X: row r of it is column r of A dotted with X, in parallel over r
    const int* ptr = A.outerIndexPtr();
    const int* idx = A.innerIndexPtr();
    const double* val = A.valuePtr();
    rnorm = std::sqrt(sum_range(
        A.cols(),
        [&](const tbb::blocked_range<Eigen::Index>& range, double sum) {
          for (Eigen::Index c = 0; c < X.cols(); ++c)
            for (Eigen::Index r = range.begin(); r < range.end(); ++r) {
              double ax = 0.0;
              for (int p = ptr[r]; p < ptr[r + 1]; ++p) ax += val[p] * X(idx[p], c);
              const double d = B(r, c) - ax;
              sum += d * d;
            }
          return sum;
        },
        Eigen::Index{4096}));
  }
  return bnorm > 0.0 ? rnorm / bnorm : rnorm;
}

std::vector<double> residual_thresholds2(const Eigen::MatrixXd& B, double tolerance) {
  const double bnorm = B.norm() > 0.0 ? B.norm() : 1.0;
  std::vector<double> t2(static_cast<std::size_t>(B.cols()));
  for (Eigen::Index c = 0; c < B.cols(); ++c) {
    const double bc = B.col(c).norm();
    const double t = tolerance * (bc > 0.0 ? bc : bnorm);
    t2[static_cast<std::size_t>(c)] = t * t;
  }
  return t2;
}

void check_iterative_solution(const SparseMatrix& A, const Eigen::MatrixXd& B,
                              const Eigen::MatrixXd& X, const std::vector<double>& thresholds2,
                              SolveStats& stats) {
  double sum = 0.0;
  bool converged = true;
  for (Eigen::Index c = 0; c < B.cols(); ++c) {
    const double rc2 = (B.col(c) - A * X.col(c)).squaredNorm();
    sum += rc2;
    converged = converged && rc2 <= thresholds2[static_cast<std::size_t>(c)];
  }
  const double bnorm = B.norm() > 0.0 ? B.norm() : 1.0;
  stats.residual = std::sqrt(sum) / bnorm;
  stats.converged = converged && std::isfinite(sum);
}

}  // namespace numerics_detail

}  // namespace mercator
