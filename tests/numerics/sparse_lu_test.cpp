// SupernodalLu: multifrontal LU without pivoting, against Eigen's SparseLU (partial pivoting) on
// row-diagonally dominant non-symmetric matrices, and solve_direct's fallback to UMFPACK where
// elimination without pivoting fails.
#include <mercator/error.hpp>
#include <mercator/numerics/linear_solver.hpp>
#include <mercator/numerics/ordering.hpp>

#include "numerics/numerics_test_util.hpp"
#include "numerics/sparse_lu.hpp"

#include <gtest/gtest.h>

#include <Eigen/SparseLU>

#include <cstdlib>
#include <random>
#include <string>
#include <vector>

namespace {

using mercator::SparseMatrix;
using mercator::numerics_detail::SupernodalLu;
using mercator::test::random_matrix;
using mercator::test::triangulated_grid;

//! The grid's pattern with a random positive weight per directed edge: row i is
//! (sum_j w_ij + extra) x_i - sum_j w_ij x_j, weakly diagonally dominant and not symmetric
//! (a convex-combination system, thesis eq. 1.15, scaled by the row sums).
SparseMatrix dominant_matrix(int m, double extra, unsigned seed) {
  const SparseMatrix grid = triangulated_grid(m);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> weight(0.1, 2.0);
  std::vector<Eigen::Triplet<double>> t;
  std::vector<double> diagonal(static_cast<size_t>(grid.rows()), extra);
  for (int j = 0; j < grid.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(grid, j); it; ++it) {
      if (it.row() == j) continue;
      const double w = weight(rng);
      t.emplace_back(static_cast<int>(it.row()), j, -w);
      diagonal[static_cast<size_t>(it.row())] += w;
    }
  for (int i = 0; i < grid.rows(); ++i) t.emplace_back(i, i, diagonal[static_cast<size_t>(i)]);
  SparseMatrix A(grid.rows(), grid.cols());
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

Eigen::MatrixXd sparse_lu_solve(const SparseMatrix& A, const Eigen::MatrixXd& B) {
  Eigen::SparseLU<SparseMatrix> lu;
  lu.compute(A);
  return lu.solve(B);
}

double relative_difference(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
  return (x - y).norm() / y.norm();
}

TEST(SupernodalLu, SolvesDominantSystemsLikePivotingLu) {
  // 60 x 60 in CHOLMOD's AMD order; 160 x 160 (25,600 unknowns) in nested dissection order, whose
  // subtrees are factored as separate tasks.
  for (const int m : {60, 160}) {
    const SparseMatrix A = dominant_matrix(m, 0.01, 7u);
    ASSERT_FALSE(A.isApprox(SparseMatrix(A.transpose())));
    const std::vector<int> perm =
        m > 100 ? mercator::nested_dissection_ordering(A) : std::vector<int>{};
    SupernodalLu lu(A, perm);
    ASSERT_TRUE(lu.factorize(A));
    const Eigen::MatrixXd B = random_matrix(A.rows(), 2, 3u);
    const Eigen::MatrixXd x = lu.solve(B);
    EXPECT_LT((B - A * x).norm() / B.norm(), 1e-13) << m;
    EXPECT_LT(relative_difference(x, sparse_lu_solve(A, B)), 1e-11) << m;
    EXPECT_GT(lu.flops(), 0.0);
    // A second factorization of other values on the same pattern.
    const SparseMatrix A2 = dominant_matrix(m, 0.5, 8u);
    ASSERT_TRUE(lu.factorize(A2));
    const Eigen::MatrixXd x2 = lu.solve(B);
    EXPECT_LT((B - A2 * x2).norm() / B.norm(), 1e-13) << m;
    EXPECT_LT(relative_difference(x2, sparse_lu_solve(A2, B)), 1e-11) << m;
  }
}

TEST(SupernodalLu, ZeroPivotIsReportedNotDividedBy) {
  // [[0, 1], [1, 0]]: non-singular, but its first pivot is zero without pivoting.
  SparseMatrix A(2, 2);
  A.insert(0, 1) = 1.0;
  A.insert(1, 0) = 1.0;
  A.insert(1, 1) = 0.0;
  A.insert(0, 0) = 0.0;
  A.makeCompressed();
  SupernodalLu lu(A, {0, 1});
  EXPECT_FALSE(lu.factorize(A));
  EXPECT_THROW((void)lu.solve(Eigen::MatrixXd::Ones(2, 1)), std::logic_error);
}

TEST(SupernodalLu, RejectsAnUnsymmetricPattern) {
  SparseMatrix A(2, 2);
  A.insert(0, 0) = 1.0;
  A.insert(1, 1) = 1.0;
  A.insert(0, 1) = 0.5;
  A.makeCompressed();
  try {
    SupernodalLu lu(A, {});
    FAIL() << "no InputError";
  } catch (const mercator::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "SupernodalLu: A(0, 1) is stored but A(1, 0) is not; the pattern must be symmetric");
  }
  int missing = -1;
  EXPECT_FALSE(mercator::numerics_detail::mirror_positions(A, &missing).has_value());
  EXPECT_EQ(missing, 1);  // column 1 stores (0, 1), then (1, 1)
}

TEST(SupernodalLu, MirrorPositionsPairEachEntryWithItsTranspose) {
  const SparseMatrix A = dominant_matrix(12, 0.0, 3u);
  const auto mirror = mercator::numerics_detail::mirror_positions(A);
  ASSERT_TRUE(mirror.has_value());
  ASSERT_EQ(mirror->size(), static_cast<size_t>(A.nonZeros()));
  for (int j = 0; j < A.cols(); ++j)
    for (int p = A.outerIndexPtr()[j]; p < A.outerIndexPtr()[j + 1]; ++p) {
      const int q = (*mirror)[static_cast<size_t>(p)];
      EXPECT_EQ((*mirror)[static_cast<size_t>(q)], p);
      EXPECT_EQ(A.innerIndexPtr()[q], j);  // the transpose of (i, j) is (j, i)
      EXPECT_GE(q, A.outerIndexPtr()[A.innerIndexPtr()[p]]);
      EXPECT_LT(q, A.outerIndexPtr()[A.innerIndexPtr()[p] + 1]);
    }
}

TEST(SupernodalLu, SolveDirectFallsBackToUmfpackWhereAPivotVanishes) {
  mercator::SolverOptions options;
  options.symmetric = false;
  // Dominant: solved without pivoting.
  const SparseMatrix A = dominant_matrix(40, 0.01, 11u);
  const Eigen::MatrixXd B = random_matrix(A.rows(), 2, 5u);
  const mercator::LinearSolveResult dominant = mercator::solve_linear(A, B, options);
  EXPECT_EQ(dominant.stats.method, "supernodal-lu");
  EXPECT_LT(relative_difference(dominant.x, sparse_lu_solve(A, B)), 1e-11);
  // The same matrix with a separate 2 x 2 block [[0, 1], [1, 0]] appended: non-singular, but
  // whichever of its unknowns comes first has a zero pivot without pivoting.
  const int n = static_cast<int>(A.rows());
  std::vector<Eigen::Triplet<double>> t;
  for (int j = 0; j < n; ++j)
    for (SparseMatrix::InnerIterator it(A, j); it; ++it)
      t.emplace_back(static_cast<int>(it.row()), j, it.value());
  t.emplace_back(n, n, 0.0);
  t.emplace_back(n + 1, n + 1, 0.0);
  t.emplace_back(n, n + 1, 1.0);
  t.emplace_back(n + 1, n, 1.0);
  SparseMatrix with_zero_pivots(n + 2, n + 2);
  with_zero_pivots.setFromTriplets(t.begin(), t.end());
  const Eigen::MatrixXd B2 = random_matrix(n + 2, 2, 5u);
  const mercator::LinearSolveResult fallback =
      mercator::solve_linear(with_zero_pivots, B2, options);
  EXPECT_EQ(fallback.stats.method, "umfpack");
  EXPECT_LT(relative_difference(fallback.x, sparse_lu_solve(with_zero_pivots, B2)), 1e-10);
}

}  // namespace
