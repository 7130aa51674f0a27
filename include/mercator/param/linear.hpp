//! \file linear.hpp
//! Linear parameterizations of disc-like triangulations (thesis section 1.2).
#pragma once

#include <mercator/core/flat_mesh.hpp>
#include <mercator/core/surface_mesh.hpp>
#include <mercator/numerics/linear_solver.hpp>
#include <mercator/param/boundary.hpp>
#include <mercator/param/weights.hpp>

#include <functional>
#include <span>
#include <string>
#include <vector>

namespace mercator {

struct LinearParamOptions {
  Weights weights = Weights::shape_preserving;  //!< thesis 1.2.4
  BoundaryMap boundary = BoundaryMap::circle;   //!< thesis 1.2.5
  CornerRule corner_rule = CornerRule::angle;   //!< square / rectangle only
  std::vector<int> corners{};  //!< square / rectangle: four boundary vertex ids, overrides the rule
  SolverOptions solver{};      //!< thesis 1.2.6; `symmetric` is set by the method
  //! Iterative solvers: also compute the direct solution to trace the error e(k)/e(0).
  bool trace_error = false;
};

struct Parameterization {
  std::vector<Vec2> uv;  //!< one per vertex, indexed like the mesh
  SolveStats stats;
  std::vector<std::string> warnings;  //!< degenerate faces, clamped weights, ...
  //! square / rectangle: the corner vertices mapped to (0,0), (a,0), (a,b), (0,b); else empty.
  std::vector<int> corners;
  double seconds_assembly = 0.0;  //!< weights + matrix
  double seconds_weights = 0.0;   //!< the weights alone (part of seconds_assembly)
  //! topology check, flat arrays, boundary loop and its map (parameterize_linear only)
  double seconds_setup = 0.0;
  //! the whole solve_linear call (stats.seconds_factorize + seconds_solve + the solver's set-up)
  double seconds_solver = 0.0;
  double seconds_total = 0.0;  //!< mesh in memory to uv
};

//! Maps a disc-like mesh into the plane: boundary map (1.2.5), weights (1.2.2-1.2.4), one sparse
//! solve for u and v (1.2.6). Bijective for convex-combination weights and a convex boundary
//! (Thm. 1.6); harmonic weights may flip triangles (reported by metrics, never thrown). With the
//! `project` boundary, harmonic, shape_preserving and mean_value reproduce a planar mesh up to a
//! rigid motion (Thm. 1.4, 1.7). A square / rectangle whose corners put a chord on one straight
//! side breaks Cor. 1.3: a warning names it (split_straight_side_chords removes it).
//! \throw TopologyError if the mesh is not a disc (the message says loops, genus, and what to do);
//!        InputError for invalid options (corners not on the boundary, cg / pcg with
//!        non-symmetric weights, ...) or non-finite coordinates; SolverError if the
//!        factorization fails or the solution is not finite.
[[nodiscard]] Parameterization parameterize_linear(const SurfaceMesh& mesh,
                                                   const LinearParamOptions& options = {});

//! What split_straight_side_chords did.
struct ChordSplit {
  int split_edges = 0;       //!< chords split (one new interior vertex each)
  std::vector<int> corners;  //!< square / rectangle: the corner vertices (kept by the split)
};

//! Makes a square / rectangle map satisfy Cor. 1.3: every chord on a straight side
//! (straight_side_chords: an edge between two boundary vertices that the corners put on one side
//! of the polygon) is split at its midpoint by a new interior vertex joined to the two opposite
//! vertices. The new vertex is a convex combination that includes those opposite vertices, so
//! no triangle keeps three collinear images and convex-combination weights give a bijection.
//! The boundary loop, its inner angles and arc lengths are unchanged, so the corners (chosen by
//! options.corner_rule, or options.corners) are the same before and after; pass the returned
//! corners to parameterize_linear to keep them. New vertices are appended (old ids are kept).
//! Does nothing for the circle and project maps.
//! \throw TopologyError if the mesh is not a disc; InputError as map_boundary.
[[nodiscard]] ChordSplit split_straight_side_chords(SurfaceMesh& mesh,
                                                    const LinearParamOptions& options);

//! Solves the linear system of given weights with given fixed positions: for every free vertex v
//! (eq. 1.4 / 1.14)
//!   psi(v) sum_w weights(v, w) - sum_{w free} weights(v, w) psi(w) = sum_{w fixed} weights(v, w)
//!   psi(w).
//! The matrix is assembled column by column (CSC) with the fixed columns moved to the right-hand
//! side; it is solved as symmetric (CHOLMOD / CG) when weights.symmetric, which then must
//! mean weight(v, w) == weight(w, v) (each column is read from its own row, no transpose search).
//! Iterative solvers start from the orthogonal projection of the free vertices into the
//! least-squares plane of the fixed ones (thesis 1.2.6), mapped by the similarity that best fits
//! the fixed vertices' projections to their given positions.
//! \param fixed vertex ids (usually the boundary loop), fixed_uv their positions.
//! \param trace_error iterative solvers: also solve directly and pass the result as the
//!        reference of the convergence trace (e(k)/e(0)).
//! \return uv for all vertices; seconds_assembly covers the matrix only.
//! \throw InputError on mismatched sizes, an out-of-range or repeated fixed vertex, no fixed
//!        vertex, a free vertex whose weight row sums to zero or is not finite, or cg / pcg with
//!        non-symmetric weights; SolverError as solve_linear, or when the solution is not finite.
[[nodiscard]] Parameterization solve_linear_map(const FlatMesh& mesh, const WeightRows& weights,
                                                std::span<const int> fixed,
                                                std::span<const Vec2> fixed_uv,
                                                const SolverOptions& solver = {},
                                                bool trace_error = false);

}  // namespace mercator
