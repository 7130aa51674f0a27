// Internal: the meshless parameterization of one disc-like patch (thesis 2.2.2), shared by the
// disc triangulation and the spherical one (2.2.3, each patch is a disc).
#pragma once

#include <mercator/numerics/linear_solver.hpp>
#include <mercator/param/boundary.hpp>
#include <mercator/param/weights.hpp>
#include <mercator/points/neighbourhoods.hpp>

#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace mercator::points_detail {

struct PatchTriangulation {
  //! Global point ids, counter-clockwise in the parameter plane where `boundary` runs
  //! counter-clockwise; every id of `patch` appears, every boundary edge is an edge.
  std::vector<std::array<int, 3>> triangles;
  std::vector<Vec2> uv;  //!< parameter point of patch[i] (same order as `patch`)
  std::vector<std::string> warnings;
  double seconds_parameterize = 0.0;  //!< rings, weights, boundary map and the solve (1.15)
  double seconds_delaunay = 0.0;      //!< the constrained 2D Delaunay triangulation
};

//! Triangulates the points `patch` (global ids into `points`) as a disc whose boundary is the
//! closed loop `boundary` (ordered global ids, a subset of `patch`): the boundary on a circle by
//! chord length, the other points by the sparse system (1.15) with `weights` over the
//! neighbourhoods of E restricted to the patch, then the 2D Delaunay triangulation of the
//! parameter points (CGAL). Coinciding parameter points are repaired or reported in warnings.
//! \throw TopologyError if a patch point has no path in E to the boundary inside the patch.
[[nodiscard]] PatchTriangulation triangulate_disc_patch(std::span<const Vec3> points,
                                                        const Neighbourhoods& graph,
                                                        std::span<const int> patch,
                                                        std::span<const int> boundary,
                                                        Weights weights);

//! As above with another boundary map of param (thesis 1.2.5): square / rectangle take their
//! corners by arc length (CornerRule::distance) unless `boundary_map.corners` (global ids) are
//! given; `project` may give a non-convex boundary: the Delaunay triangulation is then
//! constrained to the loop, and a parameter point outside it is a TopologyError.
[[nodiscard]] PatchTriangulation triangulate_disc_patch(
    std::span<const Vec3> points, const Neighbourhoods& graph, std::span<const int> patch,
    std::span<const int> boundary, Weights weights, const BoundaryOptions& boundary_map);

//! As above with the solver of (1.15) given (the overloads above take patch_solver()).
[[nodiscard]] PatchTriangulation triangulate_disc_patch(
    std::span<const Vec3> points, const Neighbourhoods& graph, std::span<const int> patch,
    std::span<const int> boundary, Weights weights, const BoundaryOptions& boundary_map,
    const SolverOptions& solver);

//! Patches of at least this many interior points are solved by AMG (patch_solver).
inline constexpr int kIterativeFrom = 200000;

//! The solver of (1.15) for a patch of `free_points` interior points: the direct factorization
//! below kIterativeFrom; from there on (the factorization's fill grows faster than n) CG /
//! BiCGSTAB preconditioned by smoothed-aggregation AMG to a relative residual of 1e-6, which
//! moves the parameter points by far less than their spacing (1M lion sample: by at most 1.1e-4
//! on the unit circle, ~1/20 of the spacing; 1038 of its 2M Delaunay triangles differ from the
//! direct solve's; 1e-5 would change 6815, 1e-4 92806). A solve that does not converge is
//! redone directly.
[[nodiscard]] SolverOptions patch_solver(int free_points);

struct HeightFieldTriangulation {
  std::vector<std::array<int, 3>> triangles;  //!< point ids, counter-clockwise in uv
  std::vector<Vec2> uv;                       //!< every point projected
  std::vector<int> loop;                      //!< the boundary, counter-clockwise in uv
};

//! The cloud as a height field over the plane of its boundary loop (normal: the loop's vector
//! area): every point projected into that plane, the loop ordered by angle around its centroid
//! (each step must be an edge of E), the constrained 2D Delaunay triangulation of the
//! projections lifted to the points. Returns nullopt unless it is a valid disc of every point
//! without a fold (two neighbouring triangles more than 120 degrees apart), i.e. unless the
//! projection is plausibly one-to-one on the surface.
[[nodiscard]] std::optional<HeightFieldTriangulation> triangulate_height_field(
    std::span<const Vec3> points, const Neighbourhoods& graph, std::span<const int> loop);

}  // namespace mercator::points_detail
