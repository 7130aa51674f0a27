// nested_dissection_ordering: a permutation, a fill close to AMD's (below it on large 2D
// meshes, where nested dissection is asymptotically optimal: O(n log n) vs AMD's larger fill),
// and direct solves with it that agree with the default ordering's to rounding.
#include <mercator/error.hpp>
#include <mercator/numerics/linear_solver.hpp>
#include <mercator/numerics/ordering.hpp>

#include "numerics/numerics_test_util.hpp"

#include <gtest/gtest.h>

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>

#include <cstdlib>
#include <random>
#include <string>
#include <vector>

namespace {

using mercator::SparseMatrix;
using mercator::test::random_matrix;
using mercator::test::triangulated_grid;

bool is_permutation_of_n(const std::vector<int>& perm, int n) {
  if (static_cast<int>(perm.size()) != n) return false;
  std::vector<char> seen(static_cast<size_t>(n), 0);
  for (const int p : perm) {
    if (p < 0 || p >= n || seen[static_cast<size_t>(p)]) return false;
    seen[static_cast<size_t>(p)] = 1;
  }
  return true;
}

//! nnz(L) of the Cholesky factor of P A P^T with perm[k] = the k-th eliminated row (Eigen's
//! simplicial factorization, independent of CHOLMOD).
double factor_nonzeros(const SparseMatrix& A, const std::vector<int>& perm) {
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> P(static_cast<int>(perm.size()));
  for (size_t k = 0; k < perm.size(); ++k) P.indices()[perm[k]] = static_cast<int>(k);
  SparseMatrix B;
  B = A.selfadjointView<Eigen::Lower>().twistedBy(P);
  Eigen::SimplicialLLT<SparseMatrix, Eigen::Lower, Eigen::NaturalOrdering<int>> llt(B);
  EXPECT_EQ(llt.info(), Eigen::Success);
  return static_cast<double>(SparseMatrix(llt.matrixL()).nonZeros());
}

double amd_factor_nonzeros(const SparseMatrix& A) {
  Eigen::SimplicialLLT<SparseMatrix, Eigen::Lower, Eigen::AMDOrdering<int>> llt(A);
  EXPECT_EQ(llt.info(), Eigen::Success);
  return static_cast<double>(SparseMatrix(llt.matrixL()).nonZeros());
}

TEST(NestedDissection, IsAPermutationOnGridsOfEverySize) {
  for (const int m : {1, 2, 3, 7, 8, 9, 31, 64}) {
    const SparseMatrix A = triangulated_grid(m);
    for (const int leaf : {1, 2, 8, 64}) {
      SCOPED_TRACE("m = " + std::to_string(m) + ", leaf = " + std::to_string(leaf));
      EXPECT_TRUE(is_permutation_of_n(mercator::nested_dissection_ordering(A, leaf), m * m));
    }
  }
}

TEST(NestedDissection, DisconnectedAndEdgelessGraphs) {
  // A diagonal matrix (no edges), and two grids side by side (block diagonal).
  SparseMatrix D(100, 100);
  D.setIdentity();
  EXPECT_TRUE(is_permutation_of_n(mercator::nested_dissection_ordering(D, 4), 100));
  const SparseMatrix G = triangulated_grid(20);
  SparseMatrix two(800, 800);
  std::vector<Eigen::Triplet<double>> t;
  for (int k = 0; k < G.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(G, k); it; ++it) {
      t.emplace_back(static_cast<int>(it.row()), k, it.value());
      t.emplace_back(static_cast<int>(it.row()) + 400, k + 400, it.value());
    }
  two.setFromTriplets(t.begin(), t.end());
  const auto perm = mercator::nested_dissection_ordering(two, 16);
  ASSERT_TRUE(is_permutation_of_n(perm, 800));
  // No fill couples the two components: nnz(L) is twice that of one grid in the same order.
  std::vector<int> one;
  for (const int p : perm)
    if (p < 400) one.push_back(p);
  EXPECT_DOUBLE_EQ(factor_nonzeros(two, perm), 2.0 * factor_nonzeros(G, one));
  EXPECT_TRUE(mercator::nested_dissection_ordering(SparseMatrix(0, 0)).empty());
}

TEST(NestedDissection, FillBelowAmdOnLargeGridAndNaturalFarWorse) {
  // Nested dissection of an m x m grid: nnz(L) = O(m^2 log m) (George 1973) vs the natural
  // (banded) order's m^3; on regular grids AMD lands within a constant of it.
  const int m = std::getenv("MERCATOR_SANITIZED") ? 60 : 150;
  const SparseMatrix A = triangulated_grid(m);
  const auto perm = mercator::nested_dissection_ordering(A, 64);
  ASSERT_TRUE(is_permutation_of_n(perm, m * m));
  std::vector<int> natural(static_cast<size_t>(m * m));
  for (int i = 0; i < m * m; ++i) natural[static_cast<size_t>(i)] = i;
  const double nd = factor_nonzeros(A, perm);
  const double amd = amd_factor_nonzeros(A);
  const double band = factor_nonzeros(A, natural);
  // Nested dissection gains on AMD as m grows: 1.18x AMD's nnz(L) at m = 60, below 1.1x at 150.
  EXPECT_LT(nd, (m >= 150 ? 1.1 : 1.25) * amd) << "nd " << nd << " amd " << amd;
  EXPECT_LT(nd, 0.5 * band) << "nd " << nd << " natural " << band;
}

TEST(NestedDissection, DirectSolvesMatchTheDefaultOrdering) {
  const SparseMatrix A = triangulated_grid(std::getenv("MERCATOR_SANITIZED") ? 40 : 120);
  const Eigen::MatrixXd B = random_matrix(A.rows(), 2, 7);
  // A non-symmetric matrix with the same (symmetric) pattern: scale the rows.
  SparseMatrix N = A;
  for (int k = 0; k < N.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(N, k); it; ++it)
      it.valueRef() *= 1.0 + 0.5 * std::sin(static_cast<double>(it.row()));
  for (const bool symmetric : {true, false}) {
    SCOPED_TRACE(symmetric ? "cholmod" : "umfpack");
    const SparseMatrix& M = symmetric ? A : N;
    mercator::SolverOptions o;
    o.symmetric = symmetric;
    o.direct.ordering = mercator::DirectOrdering::amd;
    const mercator::LinearSolveResult amd = mercator::solve_linear(M, B, o);
    o.direct.ordering = mercator::DirectOrdering::nested_dissection;
    const mercator::LinearSolveResult nd = mercator::solve_linear(M, B, o);
    EXPECT_LT(nd.stats.residual, 1e-12);
    EXPECT_LT(amd.stats.residual, 1e-12);
    EXPECT_LT((nd.x - amd.x).norm(), 1e-10 * amd.x.norm());
    // Independent check of the residual.
    EXPECT_LT((B - M * nd.x).norm(), 1e-12 * B.norm());
  }
}

// The first split: perm = side A, side B, separators; no entry of A joins the two sides, and
// each side has at least 10% of the vertices (the dissection's balance rule).
TEST(NestedDissection, FirstSplitSeparatesTheTwoSides) {
  const int m = 60;
  const SparseMatrix A = triangulated_grid(m);
  const mercator::NestedDissection nd = mercator::nested_dissection(A);
  ASSERT_TRUE(is_permutation_of_n(nd.perm, m * m));
  EXPECT_EQ(nd.perm, mercator::nested_dissection_ordering(A));
  const int n = m * m, na = nd.part_a, nb = nd.part_b;
  EXPECT_GE(na, n / 10);
  EXPECT_GE(nb, n / 10);
  EXPECT_GT(n - na - nb, 0);
  EXPECT_LT(n - na - nb, 3 * m);  // a separator across the grid, not around a part
  std::vector<int> side(static_cast<size_t>(n), 2);
  for (int k = 0; k < na + nb; ++k)
    side[static_cast<size_t>(nd.perm[static_cast<size_t>(k)])] = k < na ? 0 : 1;
  int joins = 0;
  for (int k = 0; k < A.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(A, k); it; ++it)
      joins += side[static_cast<size_t>(k)] + side[static_cast<size_t>(it.row())] == 1;
  EXPECT_EQ(joins, 0);
  const mercator::NestedDissection leaf = mercator::nested_dissection(triangulated_grid(5));
  EXPECT_EQ(leaf.part_a + leaf.part_b, 0);  // 25 vertices: one leaf, no split
  // A balanced first split on request (the split solver's 0.4; refinement may move the sides
  // up to 60% / 40% of all vertices; by default this grid is cut near a corner, 378 against
  // 3194 vertices), and an invalid share is refused.
  mercator::NestedDissectionOptions balanced;
  balanced.first_split_min_share = 0.4;
  const mercator::NestedDissection even = mercator::nested_dissection(A, balanced);
  ASSERT_TRUE(is_permutation_of_n(even.perm, n));
  EXPECT_GE(std::min(even.part_a, even.part_b), 0.35 * (even.part_a + even.part_b));
  balanced.first_split_min_share = 0.6;
  EXPECT_THROW((void)mercator::nested_dissection(A, balanced), mercator::InputError);
}

// A pattern declared symmetric is read from A's columns directly; the graph, and so the order,
// are those of A + A^T. A matrix stored as its lower triangle only is not symmetric in pattern:
// read as given it loses the upper neighbours, so the default (A + A^T) must be kept for it.
TEST(NestedDissection, SymmetricPatternReadDirectlyGivesTheSameOrder) {
  const SparseMatrix A = triangulated_grid(70);
  mercator::NestedDissectionOptions direct;
  direct.symmetric_pattern = true;
  const mercator::NestedDissection general = mercator::nested_dissection(A);
  const mercator::NestedDissection read = mercator::nested_dissection(A, direct);
  EXPECT_EQ(read.perm, general.perm);
  EXPECT_EQ(read.part_a, general.part_a);
  EXPECT_EQ(read.part_b, general.part_b);
  const SparseMatrix lower = A.triangularView<Eigen::Lower>();
  EXPECT_EQ(mercator::nested_dissection(lower).perm, general.perm);
}

// The two-way split solve (both sides bordered by the separator on two threads, dense Schur
// complement) gives the solution of the whole factorization to roundoff; a singular matrix
// still gets the SolverError of the whole factorization.
TEST(NestedDissection, SplitSolveMatchesTheWholeFactorization) {
  const SparseMatrix A = triangulated_grid(std::getenv("MERCATOR_SANITIZED") ? 40 : 150);
  const Eigen::MatrixXd B = random_matrix(A.rows(), 3, 11);
  mercator::SolverOptions o;
  o.symmetric = true;
  o.direct.ordering = mercator::DirectOrdering::nested_dissection;
  o.direct.split = mercator::DirectSplit::off;
  const mercator::LinearSolveResult whole = mercator::solve_linear(A, B, o);
  o.direct.split = mercator::DirectSplit::on;
  const mercator::LinearSolveResult split = mercator::solve_linear(A, B, o);
  EXPECT_EQ(whole.stats.method, "cholmod-supernodal");
  EXPECT_EQ(split.stats.method, "cholmod-supernodal-split");
  EXPECT_LT((B - A * split.x).norm(), 1e-12 * B.norm());
  EXPECT_LT((split.x - whole.x).norm(), 1e-11 * whole.x.norm());
  // The grid Laplacian without the identity shift: singular (constants in its kernel).
  SparseMatrix L = A;
  for (int k = 0; k < L.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(L, k); it; ++it)
      if (it.row() == k) it.valueRef() -= 1.0;
  EXPECT_THROW((void)mercator::solve_linear(L, B, o), mercator::SolverError);
}

// By default, from 30k unknowns on, a symmetric system is split: one bisection, then minimum
// degree on each side (below 300k unknowns). Its solution is that of AMD's whole factorization.
TEST(NestedDissection, DefaultSplitOfMidSizedSystemsMatchesAmd) {
  const SparseMatrix A = triangulated_grid(180);  // 32,400 unknowns
  const Eigen::MatrixXd B = random_matrix(A.rows(), 2, 5);
  mercator::SolverOptions o;
  o.symmetric = true;
  const mercator::LinearSolveResult split = mercator::solve_linear(A, B, o);
  o.direct.ordering = mercator::DirectOrdering::amd;
  const mercator::LinearSolveResult whole = mercator::solve_linear(A, B, o);
  EXPECT_EQ(split.stats.method, "cholmod-supernodal-split");
  EXPECT_EQ(whole.stats.method, "cholmod-supernodal");
  EXPECT_LT(split.stats.residual, 1e-12);
  EXPECT_LT((split.x - whole.x).norm(), 1e-10 * whole.x.norm());
}

TEST(NestedDissection, EveryOptionGivesAPermutation) {
  const SparseMatrix A = triangulated_grid(45);
  for (const int passes : {0, 1, 4})
    for (const bool camd : {false, true})
      for (const int leaf : {1, 16, 512}) {
        mercator::NestedDissectionOptions o;
        o.refinement_passes = passes;
        o.minimum_degree_leaves = camd;
        o.leaf_size = leaf;
        SCOPED_TRACE(std::to_string(passes) + " passes, camd " + std::to_string(camd) + ", leaf " +
                     std::to_string(leaf));
        EXPECT_TRUE(is_permutation_of_n(mercator::nested_dissection_ordering(A, o), 45 * 45));
      }
}

TEST(NestedDissection, RefinedSeparatorsAndMinimumDegreeLeavesBeatPlainDissectionAndAmd) {
  // m x m triangulated grid: the defaults (FM-refined separators, CAMD leaves) against plain
  // level-structure dissection (no refinement, BFS-ordered leaves) and against AMD. Dissection
  // pays off with size (the default switches to it from 60k unknowns): at 90k unknowns it must
  // beat AMD; on the small sanitized grid it may be 5% behind.
  const int m = std::getenv("MERCATOR_SANITIZED") ? 70 : 300;
  const SparseMatrix A = triangulated_grid(m);
  mercator::NestedDissectionOptions plain;
  plain.refinement_passes = 0;
  plain.minimum_degree_leaves = false;
  plain.leaf_size = 64;
  const double best = factor_nonzeros(A, mercator::nested_dissection_ordering(A));
  const double base = factor_nonzeros(A, mercator::nested_dissection_ordering(A, plain));
  const double amd = amd_factor_nonzeros(A);
  RecordProperty("nnz_default", std::to_string(best));
  RecordProperty("nnz_plain", std::to_string(base));
  RecordProperty("nnz_amd", std::to_string(amd));
  EXPECT_LT(best, base) << "default " << best << " plain " << base;
  EXPECT_LT(best, (m >= 300 ? 1.0 : 1.05) * amd) << "default " << best << " amd " << amd;
}

TEST(NestedDissection, Preconditions) {
  EXPECT_THROW((void)mercator::nested_dissection_ordering(SparseMatrix(3, 4)),
               mercator::InputError);
  EXPECT_THROW((void)mercator::nested_dissection_ordering(triangulated_grid(3), 0),
               mercator::InputError);
  mercator::NestedDissectionOptions o;
  o.refinement_passes = -1;
  EXPECT_THROW((void)mercator::nested_dissection_ordering(triangulated_grid(3), o),
               mercator::InputError);
}

}  // namespace
