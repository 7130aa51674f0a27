//! \file ordering.hpp
//! Fill-reducing orderings for the sparse Cholesky / LU factorizations of linear_solver.hpp.
#pragma once

#include <mercator/numerics/linear_solver.hpp>

#include <vector>

namespace mercator {

//! Nested-dissection ordering of the graph of a structurally symmetric matrix (the pattern of
//! A + A^T without the diagonal): recursive bisection by BFS level structures rooted at a
//! pseudo-peripheral vertex; each separator (the vertices of the middle level that touch the
//! far side) is ordered after both halves, down to blocks of at most `leaf_size` vertices, which
//! keep their BFS order. Linear-time per level, O(n log n) in all; on 2D-manifold meshes its fill
//! is close to METIS' at a small fraction of its cost.
//! \return perm with perm[k] = the row/column eliminated k-th (the CHOLMOD / UMFPACK convention).
//! \throw InputError if A is not square or leaf_size < 1.
[[nodiscard]] std::vector<int> nested_dissection_ordering(const SparseMatrix& A,
                                                          int leaf_size = 64);

}  // namespace mercator
