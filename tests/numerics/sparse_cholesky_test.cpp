// SparseCholesky: repeated factorizations of one pattern, whole and split at the first separator
// of a nested dissection, against an independent factorization (Eigen's simplicial LDLT).
#include <mercator/error.hpp>
#include <mercator/numerics/ordering.hpp>
#include <mercator/numerics/sparse_cholesky.hpp>

#include "numerics/numerics_test_util.hpp"

#include <gtest/gtest.h>

#include <Eigen/SparseCholesky>

#include <cstdlib>
#include <stdexcept>
#include <vector>

namespace {

using mercator::LowerPattern;
using mercator::NestedDissection;
using mercator::SparseCholesky;
using mercator::SparseMatrix;
using mercator::test::random_matrix;
using mercator::test::triangulated_grid;

//! The grid Laplacian-plus-identity with a 2 x 2 block [[2 s, c], [c, 1]] per entry (a Newton
//! Hessian's shape: two variables per vertex), SPD for |c| < sqrt(2 s) since the blocks are.
SparseMatrix block_matrix(const SparseMatrix& grid, double s, double c) {
  std::vector<Eigen::Triplet<double>> t;
  const Eigen::Matrix2d block = (Eigen::Matrix2d() << 2.0 * s, c, c, 1.0).finished();
  for (int k = 0; k < grid.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(grid, k); it; ++it)
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
          t.emplace_back(2 * static_cast<int>(it.row()) + a, 2 * k + b, it.value() * block(a, b));
  SparseMatrix A(2 * grid.rows(), 2 * grid.cols());
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

//! The vertices' dissection with a balanced first split, expanded to both variables of each.
NestedDissection block_order(const SparseMatrix& grid, bool split) {
  mercator::NestedDissectionOptions options;
  options.first_split_min_share = 0.4;
  const NestedDissection vertices = mercator::nested_dissection(grid, options);
  NestedDissection order;
  for (const int v : vertices.perm) {
    order.perm.push_back(2 * v);
    order.perm.push_back(2 * v + 1);
  }
  if (split) {
    order.part_a = 2 * vertices.part_a;
    order.part_b = 2 * vertices.part_b;
  }
  return order;
}

//! (A + shift I)^-1 B by Eigen's simplicial LDLT.
Eigen::MatrixXd reference_solve(const SparseMatrix& A, double shift, const Eigen::MatrixXd& B) {
  SparseMatrix I(A.rows(), A.cols());
  I.setIdentity();
  const SparseMatrix shifted = A + shift * I;
  Eigen::SimplicialLDLT<SparseMatrix> ldlt(shifted);
  EXPECT_EQ(ldlt.info(), Eigen::Success);
  return ldlt.solve(B);
}

int grid_size() {
  return std::getenv("MERCATOR_SANITIZED") ? 40 : 80;
}

// Both ways of factoring (whole, split) solve A + shift I to rounding, for several values on the
// same pattern (the symbolic analysis reused), and survive a failed factorization; solve needs
// a successful one and a right-hand side of the matrix's size.
TEST(SparseCholesky, SplitAndWholeSolveEveryRefactorization) {
  const SparseMatrix grid = triangulated_grid(grid_size());
  const Eigen::MatrixXd B = random_matrix(2 * grid.rows(), 2, 5);
  for (const bool split : {false, true}) {
    SCOPED_TRACE(split ? "split" : "whole");
    const SparseMatrix first = block_matrix(grid, 1.0, 0.3);
    SparseCholesky cholesky(mercator::lower_pattern(first, nullptr), block_order(grid, split));
    EXPECT_EQ(cholesky.is_split(), split);
    EXPECT_GT(cholesky.flops(), 0.0);
    EXPECT_THROW((void)cholesky.solve(B), std::logic_error);  // nothing factored yet
    for (const auto& [s, c, shift] :
         {std::tuple{1.0, 0.3, 0.0}, std::tuple{3.0, -1.2, 0.5}, std::tuple{0.6, 1.0, 1e-3}}) {
      const SparseMatrix A = block_matrix(grid, s, c);
      std::vector<double> values;
      (void)mercator::lower_pattern(A, &values);
      ASSERT_TRUE(cholesky.factorize(values.data(), shift));
      const Eigen::MatrixXd X = cholesky.solve(B);
      const Eigen::MatrixXd expected = reference_solve(A, shift, B);
      EXPECT_LT((X - expected).norm(), 1e-10 * expected.norm());
      // A shift that makes the matrix indefinite is refused and names an unknown; the next
      // factorization works again.
      EXPECT_FALSE(cholesky.factorize(values.data(), -100.0));
      EXPECT_GE(cholesky.failed_unknown(), 0);
      EXPECT_LT(cholesky.failed_unknown(), A.rows());
      EXPECT_THROW((void)cholesky.solve(B), std::logic_error);  // no factor to solve with
      ASSERT_TRUE(cholesky.factorize(values.data(), shift));
      EXPECT_LT((cholesky.solve(B) - expected).norm(), 1e-10 * expected.norm());
      EXPECT_THROW((void)cholesky.solve(B.topRows(3)), std::logic_error);
    }
  }
}

// Without an order CHOLMOD's AMD orders the matrix; a split too unbalanced is not used.
TEST(SparseCholesky, DefaultOrderAndUnbalancedSplitFactorWhole) {
  const SparseMatrix A = triangulated_grid(30);
  const Eigen::MatrixXd B = random_matrix(A.rows(), 1, 9);
  std::vector<double> values;
  const LowerPattern pattern = mercator::lower_pattern(A, &values);
  SparseCholesky amd(pattern, NestedDissection{});
  EXPECT_FALSE(amd.is_split());
  ASSERT_TRUE(amd.factorize(values.data()));
  EXPECT_LT((amd.solve(B) - reference_solve(A, 0.0, B)).norm(), 1e-10 * B.norm());
  NestedDissection lopsided = mercator::nested_dissection(A);
  lopsided.part_b += lopsided.part_a - 1;  // a side of one unknown: not worth a thread
  lopsided.part_a = 1;
  SparseCholesky whole(pattern, lopsided);
  EXPECT_FALSE(whole.is_split());
}

TEST(SparseCholesky, RejectsMalformedPatternsAndOrders) {
  const SparseMatrix A = triangulated_grid(6);
  LowerPattern pattern = mercator::lower_pattern(A, nullptr);
  NestedDissection bad;
  bad.perm.assign(static_cast<size_t>(pattern.n), 0);  // not a permutation
  EXPECT_THROW(SparseCholesky(pattern, bad), mercator::InputError);
  LowerPattern no_diagonal = pattern;
  no_diagonal.row_index[0] = 1;  // column 0 must start with its diagonal
  EXPECT_THROW(SparseCholesky(no_diagonal, NestedDissection{}), mercator::InputError);
  LowerPattern short_columns = pattern;
  short_columns.col_start.pop_back();
  EXPECT_THROW(SparseCholesky(short_columns, NestedDissection{}), mercator::InputError);
}

// lower_pattern stores a structural zero on the diagonal explicitly (SparseCholesky needs every
// diagonal entry), and keeps the lower triangle's values in order.
TEST(SparseCholesky, LowerPatternAddsMissingDiagonals) {
  SparseMatrix A(3, 3);
  std::vector<Eigen::Triplet<double>> t = {{0, 0, 4.0}, {1, 0, 1.0}, {0, 1, 1.0},
                                           {2, 1, 2.0}, {1, 2, 2.0}, {2, 2, 5.0}};
  A.setFromTriplets(t.begin(), t.end());
  std::vector<double> values;
  const LowerPattern p = mercator::lower_pattern(A, &values);
  EXPECT_EQ(p.col_start, (std::vector<int>{0, 2, 4, 5}));
  EXPECT_EQ(p.row_index, (std::vector<int>{0, 1, 1, 2, 2}));
  EXPECT_EQ(values, (std::vector<double>{4.0, 1.0, 0.0, 2.0, 5.0}));
}

}  // namespace
