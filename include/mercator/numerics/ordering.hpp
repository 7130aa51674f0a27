//! \file ordering.hpp
//! Fill-reducing orderings for the sparse Cholesky / LU factorizations of linear_solver.hpp.
#pragma once

#include <mercator/numerics/linear_solver.hpp>

#include <vector>

namespace mercator {

struct NestedDissectionOptions {
  //! Parts of at most this many vertices are not split further (they are leaves).
  int leaf_size = 512;
  //! Fiduccia-Mattheyses passes that shrink each separator (0: the level separator as found).
  int refinement_passes = 4;
  //! Order the leaves and, within each, the separators by constrained approximate minimum
  //! degree (SuiteSparse CAMD with the dissection tree as constraint sets); false: leaves in
  //! BFS order, separators in the order found.
  bool minimum_degree_leaves = true;
  //! The smaller side of the first split has at least this share of the two sides' vertices
  //! (in (0, 0.5]); every later split at least 0.1. The two-way split solver asks for 0.4, so
  //! that its two threads get about the same work.
  double first_split_min_share = 0.1;
  //! A's pattern is known to equal A^T's (a symmetric matrix, or one found structurally
  //! symmetric): the graph is read from A's columns directly instead of forming A + A^T.
  bool symmetric_pattern = false;
};

//! Nested-dissection ordering of the graph of a structurally symmetric matrix (the pattern of
//! A + A^T without the diagonal). Each part is bisected at two far-apart vertices r and s
//! (pseudo-peripheral, by breadth-first search): the separator is the cheaper of a level of the
//! BFS from r (George & Liu's level structure) and a level of d_r - d_s (the "bisector" of r and
//! s), for size over balance, then shrunk by Fiduccia-Mattheyses moves of separator vertices.
//! Separators are ordered after the parts they separate. Three BFS and a refinement pass per
//! part: O(n log n). On 2D-manifold meshes the flops of the Cholesky factorization grow like
//! n^1.5, below AMD's.
//! \return perm with perm[k] = the row/column eliminated k-th (the CHOLMOD / UMFPACK convention).
//! \throw InputError if A is not square, leaf_size < 1, refinement_passes < 0 or
//!        first_split_min_share outside (0, 0.5].
[[nodiscard]] std::vector<int> nested_dissection_ordering(
    const SparseMatrix& A, const NestedDissectionOptions& options = {});

//! The ordering of nested_dissection_ordering with its first split: perm lists the part_a
//! vertices of one side, then the part_b vertices of the other, then the separators above them;
//! no entry of A joins the two sides. part_a = part_b = 0 when the graph was not split (a leaf,
//! or nearly a clique). A graph of several components may be split with an empty separator.
struct NestedDissection {
  std::vector<int> perm;
  int part_a = 0;
  int part_b = 0;
};

//! nested_dissection_ordering, with the first split (see NestedDissection).
[[nodiscard]] NestedDissection nested_dissection(const SparseMatrix& A,
                                                 const NestedDissectionOptions& options = {});

//! nested_dissection_ordering with only the leaf size given.
[[nodiscard]] std::vector<int> nested_dissection_ordering(const SparseMatrix& A, int leaf_size);

}  // namespace mercator
