//! \file edge_swap.hpp
//! Optimizing a triangulation of fixed vertices by greedy edge swaps that lower a discrete
//! smoothness functional (thesis 2.3.2).
#pragma once

#include <mercator/core/surface_mesh.hpp>
#include <mercator/optimize/curvature.hpp>

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace mercator {

//! The discrete smoothness functionals of thesis 2.3.2, sums over the vertices of (2.1)'s values.
enum class SmoothnessFunctional {
  mean_curvature_l2,   //!< F1 = ||H||_2^2 (thesis 2.3.2)
  mean_curvature_l1,   //!< F2 = ||H||_1
  gauss_curvature_l1,  //!< F3 = ||kappa||_1
};

//! "F1" "F2" "F3".
[[nodiscard]] std::string to_string(SmoothnessFunctional f);
//! F1|F2|F3 (also f1|f2|f3). \throw InputError naming the choices otherwise.
[[nodiscard]] SmoothnessFunctional functional_from_string(const std::string& name);

struct EdgeSwapOptions {
  SmoothnessFunctional functional = SmoothnessFunctional::mean_curvature_l1;
  std::size_t max_swaps = 0;               //!< 0: until no swap lowers the functional
  std::function<void(double)> progress{};  //!< fraction done, optional
};

struct EdgeSwapResult {
  double functional_before = 0, functional_after = 0;
  std::size_t swaps = 0, evaluations = 0;
  double seconds = 0;
  std::vector<std::string> warnings;
};

//! Swaps edges of `mesh` in place while a swap lowers the functional (thesis 2.3.2).
//! Greedy, in parallel rounds: each round swaps every edge whose gain is the largest at the four
//! vertices of its quad (ties by edge id), swaps without a common vertex, then updates the swap
//! values on their butterflies (F2) or 2-neighbourhoods (F1, F3) (Fig. 2.18). The swaps are the
//! same on any number of threads. Never swapped:
//! boundary edges, edges at a vertex of valence 3 or less, edges whose swap would create an edge
//! that already exists, and swaps that would create a zero-area triangle. Vertices, their
//! indices and the boundary are unchanged; the functional never increases. Works on flat arrays
//! and writes the swaps back into `mesh` at the end (edge indices are kept).
//! \throw InputError if the mesh has removed elements (call collect_garbage() first), a face
//!        that is not a triangle, or a non-finite coordinate.
[[nodiscard]] EdgeSwapResult optimize_edge_swaps(SurfaceMesh& mesh,
                                                 const EdgeSwapOptions& options = {});

//! F1 = Σ_v |H̄_v|² / S_v, F2 = Σ_v |H̄_v|, F3 = Σ_v 2|H̄_v| (K̄_v >= 0 or v on the boundary) or
//! 2 sqrt(|H̄_v|² - S_v K̄_v) (thesis 2.3.2). Vertices with S_v = 0 add 0 to F1.
[[nodiscard]] double smoothness_functional(const DiscreteCurvatures& curvatures,
                                           SmoothnessFunctional f);
//! The functional of a mesh: smoothness_functional(discrete_curvatures(mesh), f).
[[nodiscard]] double smoothness_functional(const SurfaceMesh& mesh, SmoothnessFunctional f);

}  // namespace mercator
