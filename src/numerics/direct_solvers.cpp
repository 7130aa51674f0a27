// Direct solvers: CHOLMOD supernodal Cholesky (symmetric positive definite) and UMFPACK LU with
// an Eigen::SparseLU fallback (general). One factorization serves all right-hand-side columns.
#include <mercator/error.hpp>
#include <mercator/numerics/ordering.hpp>
#include <mercator/numerics/sparse_cholesky.hpp>

#include "numerics/solver_detail.hpp"
#include "numerics/sparse_lu.hpp"

#include <cholmod.h>
#include <sys/mman.h>
#include <umfpack.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

namespace mercator::numerics_detail {

//! Size of a transparent huge page (x86-64, aarch64 with 4k pages).
constexpr size_t kHugePage = size_t{2} << 20;

void advise_huge_pages(void* p, size_t bytes) {
#ifdef MADV_HUGEPAGE
  const auto begin = (reinterpret_cast<uintptr_t>(p) + kHugePage - 1) & ~(kHugePage - 1);
  const auto end = (reinterpret_cast<uintptr_t>(p) + bytes) & ~(kHugePage - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#endif
}

// The large blocks of our own factors (SupernodalLu's panels), aligned to huge pages so that the
// advice covers the whole block. An ordinary heap block: std::free releases it.
void* huge_page_malloc(size_t size) {
  if (size < kHugePage) return std::malloc(size);
  void* p = nullptr;
  if (posix_memalign(&p, kHugePage, size) != 0) return nullptr;
  advise_huge_pages(p, size);
  return p;
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

//! Direct solves count as converged below this relative residual (or the tolerance, if larger).
constexpr double kDirectResidual = 1e-8;

//! A direct solution whose relative residual exceeds this has no correct digit: A is singular
//! to working precision (a pivot of rounding-error size that the factorization did not catch).
//! Regular mesh Laplacians give residuals near 1e-15.
constexpr double kSingularResidual = 1e-6;

//! Systems from this many unknowns on are ordered by our nested dissection, smaller ones by
//! AMD. On the lion-head Laplacians (bench/solver_bench.cpp `order` mode, nnz(L) / flops):
//! 33k unknowns ND 1.20e6 / 1.54e8 vs AMD 1.23e6 / 1.51e8 (no gain, ordering 2x AMD's cost);
//! 133k ND 5.6e6 / 1.07e9 vs AMD 6.7e6 / 1.58e9; 533k ND 2.7e7 / 8.8e9 vs AMD 3.4e7 / 1.56e10.
constexpr Eigen::Index kNestedDissectionMin = 60000;

//! Whether A is ordered by our nested dissection: forced either way by `choice.ordering`,
//! otherwise from kNestedDissectionMin unknowns on.
bool wants_nested_dissection(const SparseMatrix& A, const DirectSolverChoice& choice) {
  switch (choice.ordering) {
    case DirectOrdering::amd:
      return false;
    case DirectOrdering::nested_dissection:
      return true;
    case DirectOrdering::automatic:
      break;
  }
  return A.rows() >= kNestedDissectionMin;
}

//! Our ordering for A, whose pattern is symmetric, or empty for the solver's default (AMD).
std::vector<int> fill_reducing_ordering(const SparseMatrix& A, const DirectSolverChoice& choice) {
  if (!wants_nested_dissection(A, choice)) return {};
  NestedDissectionOptions options;
  options.symmetric_pattern = true;
  return nested_dissection_ordering(A, options);
}

//! Symmetric systems from this many unknowns on are solved by the two-way split of
//! SparseCholesky (both sides on two threads). Ordering, analysis and numeric factorization of
//! the lion-head Laplacians (a driver, 2026-12-17): 33k unknowns 0.086-0.099 s split (one
//! bisection, minimum degree on each side) against 0.104-0.118 s whole with AMD; 133k 0.46-0.59
//! s split against 0.60-0.66 s split with full nested dissection (and 1.08-1.25 s whole on
//! 2026-12-16); 534k 3.3-3.8 s split against 4.3-4.7 s whole (2026-12-16).
constexpr Eigen::Index kSplitMin = 30000;

//! Below this many unknowns a split bisects once and orders each side by constrained minimum
//! degree (CAMD, the separator last); from it on, each side is dissected further. Minimum degree
//! on the sides gives more flops (133k: 1.74e9 against 1.12e9; 534k: 1.72e10 against 8.8e9) but
//! larger supernodes and a far cheaper ordering: at 133k the factorization is 0.1-0.2 s faster,
//! at 534k no faster and L a quarter larger.
constexpr Eigen::Index kFullDissectionMin = 300000;

//! The split's smaller side has at least this share (the dissection's first split otherwise
//! follows the cheapest separator: on lion-head-loop3 409k against 123k unknowns).
constexpr double kSplitMinShare = 0.4;

//! How solve_cholmod orders A: `choice` forces AMD (whole, no split unless asked) or full nested
//! dissection, and the split on or off; otherwise by size (kSplitMin, kNestedDissectionMin,
//! kFullDissectionMin).
struct CholeskyPlan {
  bool dissect = false;  //!< our nested dissection, else AMD
  bool split = false;
  int leaf_size = NestedDissectionOptions{}.leaf_size;
};

CholeskyPlan cholesky_plan(const SparseMatrix& A, const DirectSolverChoice& choice) {
  const Eigen::Index n = A.rows();
  const bool amd = choice.ordering == DirectOrdering::amd;
  const bool nd = choice.ordering == DirectOrdering::nested_dissection;
  CholeskyPlan plan;
  plan.split = choice.split == DirectSplit::on ||
               (choice.split == DirectSplit::automatic && !amd && n >= kSplitMin);
  plan.dissect = plan.split || wants_nested_dissection(A, choice);
  if (plan.split && !nd && n < kFullDissectionMin)
    plan.leaf_size = std::max(1, static_cast<int>(n) - 1);  // each side of the bisection a leaf
  return plan;
}

//! The order of cholesky_plan for A, whose pattern is symmetric (empty perm: AMD; the first
//! split only when the plan splits).
NestedDissection planned_order(const SparseMatrix& A, const DirectSolverChoice& choice) {
  NestedDissection order;
  const CholeskyPlan plan = cholesky_plan(A, choice);
  if (!plan.dissect) return order;
  NestedDissectionOptions options;
  options.symmetric_pattern = true;
  options.leaf_size = plan.leaf_size;
  if (plan.split) options.first_split_min_share = kSplitMinShare;
  order = nested_dissection(A, options);
  if (!plan.split) order.part_a = order.part_b = 0;
  return order;
}

LinearSolveResult solve_cholmod(const SparseMatrix& A, const Eigen::MatrixXd& B,
                                const DirectSolverChoice& choice) {
  const auto t0 = std::chrono::steady_clock::now();
  const NestedDissection order = planned_order(A, choice);  // solve_linear checked A = A^T
  std::vector<double> values;
  SparseCholesky cholesky(lower_pattern(A, &values), order);
  if (!cholesky.factorize(values.data())) {
    std::ostringstream msg;
    msg << "the symmetric matrix is singular or not positive definite (Cholesky pivot of row "
        << cholesky.failed_unknown() << " is not positive); fix every boundary vertex or a row "
        << "with a positive diagonal, or pass symmetric = false to use LU";
    throw SolverError(msg.str());
  }
  LinearSolveResult result;
  result.stats.method = cholesky.is_split() ? "cholmod-supernodal-split" : "cholmod-supernodal";
  result.stats.seconds_factorize = seconds_since(t0);
  const auto t1 = std::chrono::steady_clock::now();
  result.x = cholesky.solve(B);
  result.stats.seconds_solve = seconds_since(t1);
  return result;
}

//! UMFPACK symbolic/numeric objects, released on every path.
struct Umfpack {
  void* symbolic = nullptr;
  void* numeric = nullptr;
  ~Umfpack() {
    if (symbolic) umfpack_di_free_symbolic(&symbolic);
    if (numeric) umfpack_di_free_numeric(&numeric);
  }
};

[[noreturn]] void throw_singular_lu(const SparseMatrix& A, const std::string& detail) {
  throw SolverError("the " + std::to_string(A.rows()) + "x" + std::to_string(A.cols()) +
                    " matrix is singular (" + detail +
                    "); the system has no unique solution: fix at least one vertex (a boundary "
                    "condition) in every connected component");
}

//! A solve by UMFPACK whose relative residual exceeds this is redone with iterative refinement.
constexpr double kRefineAbove = 1e-12;

//! UMFPACK LU; returns false (result untouched) when UMFPACK itself fails, e.g. out of memory.
bool solve_umfpack(const SparseMatrix& A, const Eigen::MatrixXd& B, bool structurally_symmetric,
                   const DirectSolverChoice& choice, LinearSolveResult& result, double& rcond) {
  double control[UMFPACK_CONTROL];
  double info[UMFPACK_INFO];
  umfpack_di_defaults(control);
  control[UMFPACK_PRL] = 0;
  const int n = static_cast<int>(A.rows());
  const int* ap = A.outerIndexPtr();
  const int* ai = A.innerIndexPtr();
  const double* ax = A.valuePtr();
  Umfpack um;

  auto t0 = std::chrono::steady_clock::now();
  int status = UMFPACK_OK;
  std::vector<int> perm;
  if (structurally_symmetric) perm = fill_reducing_ordering(A, choice);
  if (!perm.empty()) {
    // Symmetric strategy: the column order is taken as given and pivots are sought on the
    // diagonal first, so the LU keeps the fill of the symmetric ordering.
    control[UMFPACK_STRATEGY] = UMFPACK_STRATEGY_SYMMETRIC;
    control[UMFPACK_ORDERING] = UMFPACK_ORDERING_GIVEN;
    status = umfpack_di_qsymbolic(n, n, ap, ai, ax, perm.data(), &um.symbolic, control, info);
  } else {
    status = umfpack_di_symbolic(n, n, ap, ai, ax, &um.symbolic, control, info);
  }
  if (status != UMFPACK_OK) return false;
  status = umfpack_di_numeric(ap, ai, ax, um.symbolic, &um.numeric, control, info);
  if (status == UMFPACK_WARNING_singular_matrix) throw_singular_lu(A, "UMFPACK found a zero pivot");
  if (status != UMFPACK_OK) return false;
  rcond = info[UMFPACK_RCOND];
  const double seconds_factorize = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  Eigen::MatrixXd x(B.rows(), B.cols());
  std::vector<int> wi(static_cast<size_t>(n));
  std::vector<double> w(static_cast<size_t>(5) * static_cast<size_t>(n));
  // Without UMFPACK's iterative refinement first (by default up to two steps, each with a
  // residual and a backward-error estimate): the convex-combination systems need none (lion-head
  // loop2, mean value: relative residual 4.4e-15 against 2.3e-15, solve 0.06 s against 0.30 s).
  // A column whose residual is not small is solved again with refinement.
  const double default_refinement = control[UMFPACK_IRSTEP];
  for (Eigen::Index c = 0; c < B.cols(); ++c) {
    for (const double steps : {0.0, default_refinement}) {
      control[UMFPACK_IRSTEP] = steps;
      status = umfpack_di_wsolve(UMFPACK_A, ap, ai, ax, x.col(c).data(), B.col(c).data(),
                                 um.numeric, control, info, wi.data(), w.data());
      if (status == UMFPACK_WARNING_singular_matrix)
        throw_singular_lu(A, "UMFPACK found a zero pivot");
      if (status != UMFPACK_OK) return false;
      if (steps > 0.0 ||
          (B.col(c) - A * x.col(c)).norm() <= kRefineAbove * (B.col(c).norm() + 1e-300))
        break;
    }
  }
  result.x = std::move(x);
  result.stats.method = "umfpack";
  result.stats.seconds_factorize = seconds_factorize;
  result.stats.seconds_solve = seconds_since(t0);
  return true;
}

//! Structurally symmetric LU systems below this many unknowns are ordered by AMD on the whole
//! matrix: there the Cholesky plan's bisection and CAMD on its sides cost more than they save
//! in the factorization (measured on lion-head clouds' shape-preserving systems of 50k, 100k
//! and 190k points: AMD wins at the first two; commit 536d6d5).
constexpr Eigen::Index kLuAmdBelow = 150000;

//! SupernodalLu's order: AMD (empty) below kLuAmdBelow unknowns unless `choice` forces an
//! ordering or the split, else the order of cholesky_plan (its balanced first split gives the
//! two threads equal subtrees).
std::vector<int> lu_order(const SparseMatrix& A, const DirectSolverChoice& choice) {
  if (choice.ordering == DirectOrdering::automatic && choice.split == DirectSplit::automatic &&
      A.rows() < kLuAmdBelow)
    return {};
  return planned_order(A, choice).perm;
}

//! SupernodalLu's solution in lu_order, refined once where its residual is not small; false
//! (result untouched) when a pivot was too small for elimination without pivoting.
bool solve_supernodal_lu(const SparseMatrix& A, const Eigen::MatrixXd& B, std::vector<int> mirror,
                         const DirectSolverChoice& choice, LinearSolveResult& result) {
  auto t0 = std::chrono::steady_clock::now();
  SupernodalLu lu(A, lu_order(A, choice), std::move(mirror));
  if (!lu.factorize(A)) return false;
  result.stats.seconds_factorize = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  result.x = lu.solve(B);
  const Eigen::MatrixXd residual = B - A * result.x;
  if (residual.norm() > kRefineAbove * B.norm()) result.x += lu.solve(residual);
  result.stats.method = "supernodal-lu";
  result.stats.seconds_solve = seconds_since(t0);
  return true;
}

void solve_sparselu(const SparseMatrix& A, const Eigen::MatrixXd& B, LinearSolveResult& result) {
  result.stats.method = "sparselu";
  auto t0 = std::chrono::steady_clock::now();
  Eigen::SparseLU<SparseMatrix, Eigen::COLAMDOrdering<int>> lu;
  lu.analyzePattern(A);
  lu.factorize(A);
  if (lu.info() != Eigen::Success) throw_singular_lu(A, "SparseLU: " + lu.lastErrorMessage());
  result.stats.seconds_factorize = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  result.x = lu.solve(B);
  if (lu.info() != Eigen::Success)
    throw SolverError("SparseLU solve failed: " + lu.lastErrorMessage());
  result.stats.seconds_solve = seconds_since(t0);
}

}  // namespace

LinearSolveResult solve_direct(const SparseMatrix& A, const Eigen::MatrixXd& B,
                               const SolverOptions& options) {
  LinearSolveResult result;
  double rcond = kNaN;  // reciprocal condition estimate of the factorization, for messages
  if (options.symmetric) {
    result = solve_cholmod(A, B, options.direct);
  } else {
    // The transpose of each entry: found once, for the LU's assembly, and it tells whether
    // A's pattern is symmetric (what UMFPACK's ordering needs).
    std::optional<std::vector<int>> mirror = mirror_positions(A);
    const bool structurally_symmetric = mirror.has_value();
    // Structurally symmetric systems are first solved by SupernodalLu (no pivoting) at every
    // size (lion-head, 8k unknowns: 0.026-0.027 s against UMFPACK's 0.035-0.043 s).
    const bool solved = structurally_symmetric && options.direct.pivot_free_lu &&
                        solve_supernodal_lu(A, B, std::move(*mirror), options.direct, result);
    if (!solved && !solve_umfpack(A, B, structurally_symmetric, options.direct, result, rcond))
      solve_sparselu(A, B, result);
  }
  result.stats.iterations = 1;
  result.stats.residual = relative_residual(A, B, result.x, options.symmetric);
  if (!(result.stats.residual <= kSingularResidual)) {
    std::ostringstream msg;
    msg << "the " << A.rows() << "x" << A.cols() << " matrix is singular to working precision ("
        << result.stats.method << " solution has relative residual " << result.stats.residual;
    if (!std::isnan(rcond)) msg << ", reciprocal condition estimate " << rcond;
    msg << "); the system has no unique solution: fix at least one vertex (a boundary condition) "
           "in every connected component";
    throw SolverError(msg.str());
  }
  result.stats.converged = result.stats.residual <= std::max(options.tolerance, kDirectResidual);
  return result;
}

}  // namespace mercator::numerics_detail
