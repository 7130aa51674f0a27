//! \file hierarchical.hpp
//! Hierarchical surface fitting (thesis 4.3.4, Fig. 4.12): a least-squares fit F_0 on a coarse
//! lattice, then per level overlay patches of B-splines on a lattice of half the knot spacing,
//! placed where the error exceeds the tolerance and fitted in the affine subspace F_{l-1} + T.
#pragma once

#include <mercator/spline/fit.hpp>

#include <optional>
#include <span>
#include <string>
#include <vector>

namespace mercator {

struct HierarchicalFitOptions {
  //! Level 0: grid, functional, smoothing (scaled per level by mu*_l / mu*_0), corrections,
  //! progress. `tolerance` is the error above which a
  //! point asks for an overlay; empty: half the current max error on each level. Norm l2 (automatic
  //! means l2 here).
  FitOptions base{};
  int levels = 2;               //!< refinement levels above the base, 1..8
  bool compare_global = false;  //!< also fit in the globally refined space of the finest level
};

//! One overlay patch G_k of a level: control points [first_u, first_u + size_u) x
//! [first_v, first_v + size_v) of that level's lattice.
struct OverlayPatch {
  int first_u = 0, first_v = 0;
  int size_u = 0, size_v = 0;
  //! G_k alone as a B-spline: the patch padded by 3 zero control points on each side, so its
  //! domain is the patch's support (G_k is 0 on its border with its first and second derivatives).
  BSplineSurface surface;
};

struct HierarchyLevel {
  int grid_u = 0, grid_v = 0;  //!< the level's whole lattice (knot spacing h_0 / 2^level)
  double threshold = 0;        //!< the error above which a point flagged this level's patches
  //! The smoothing weight of this level: the base's mu times mu*_level / mu*_0 (Floater's
  //! ||B^T B||_F / ||A||_F on each lattice), the same balance of data and smoothness per level.
  double mu = 0;
  int flagged_points = 0;             //!< points above the threshold (level 0: none)
  std::vector<OverlayPatch> patches;  //!< level 0: empty (F_0 is the whole lattice)
  int control_points = 0;             //!< level 0: grid_u * grid_v; then the patches' sum
  FitErrors errors;                   //!< of F_level at the data
  double seconds = 0;
};

//! The same problem in the globally refined space of the finest level, for comparison.
struct GlobalComparison {
  int grid_u = 0, grid_v = 0;
  FitErrors errors;
  double seconds = 0;
};

struct HierarchicalFit {
  FitResult base;                      //!< F_0, with the smoothing weight used on every level
  std::vector<HierarchyLevel> levels;  //!< levels[0] is F_0; the loop stops early when met
  //! F_L = F_0 + sum of all overlays as one B-spline on the finest knots (exact: a hierarchical
  //! B-spline is a B-spline of the finest lattice; what STEP and IGES receive).
  BSplineSurface surface;
  FitErrors errors;
  int control_points = 0;  //!< sum over the levels
  bool tolerance_met = true;
  std::optional<GlobalComparison> global;
  double seconds = 0;
  std::vector<std::string> warnings;
};

//! Fits F_0 with fit_surface(points, parameters, options.base), then for each level refines the
//! lattice, flags the knot spans that hold a point with error above the threshold, frees the
//! control points whose support meets a flagged span (merged into disjoint rectangles: the
//! patches) and minimizes K_mu(F + G) over G in their span (thesis 4.3.4).
//! \throw InputError as fit_surface, and if levels is outside 1..8, the norm is not l2, or the
//!        tolerance is 0. \throw SolverError if a patch's normal equations are singular (a
//!        smoothing weight of 0 with patch control points without data: use --smoothing auto).
[[nodiscard]] HierarchicalFit fit_hierarchical(std::span<const Vec3> points,
                                               std::span<const Vec2> parameters,
                                               const HierarchicalFitOptions& options = {});

}  // namespace mercator
