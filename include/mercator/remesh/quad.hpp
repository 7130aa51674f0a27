//! \file quad.hpp
//! Remeshing a disc with a regular quadrilateral mesh of dimension (m, n) (thesis 3.3, Fig. 3.20).
#pragma once

#include <mercator/core/surface_mesh.hpp>
#include <mercator/remesh/options.hpp>

#include <functional>
#include <string>
#include <vector>

namespace mercator {

struct QuadRemeshOptions {
  int base_u = 1, base_v = 1;  //!< base grid (m0, n0)
  int levels = 4;              //!< J dyadic refinements: m = base_u * 2^J, n = base_v * 2^J
  std::vector<int> corners{};  //!< four boundary vertex ids; empty: the angle rule (1.2.5)
  //! Interior vertices: uniform weights 1/4 or area weights with rho = 4 / 2 / 1 at corners /
  //! boundary / inside (thesis 3.3), iterated nested over the levels (AreaIterationOptions).
  //! Lion-head loop1, 256 x 256 quads: Hausdorff 0.44% / 0.47% of the diagonal with area
  //! weights, 3.1% / 3.5% with uniform ones, in about the same CPU time (bench_remesh).
  RemeshWeights weights = RemeshWeights::area;
  //! Boundary vertices evenly spaced in arc length along the surface's boundary (spatial) or
  //! along the parameter rectangle (planar).
  RemeshSpace space = RemeshSpace::spatial;
  //! The map phi: the boundary goes to a rectangle with these corners (side lengths the mean
  //! arc lengths of opposite sides); the interior by param.weights, then MIPS if param.mips.
  RemeshParamOptions param{};
  AreaIterationOptions area_iteration{};
  //! Refuse (InputError) before allocating when the remesh would need more memory than this.
  double max_memory_bytes = 8e9;
  //! Optional: called with the stage ("param", "level k", "lift") and the fraction done.
  std::function<void(const std::string& stage, double fraction)> progress;
};

struct QuadRemesh {
  int m = 0, n = 0;          //!< quads in u and v
  std::vector<Vec3> points;  //!< (m+1)*(n+1) vertices on the surface, points[r * (n + 1) + s]
  std::vector<Vec2> uv;      //!< their parameter points, same order
  std::vector<std::string> warnings;
  std::vector<int> corners;  //!< the input vertex ids at (0,0), (m,0), (m,n), (0,n)
  int iterations = 0;        //!< solves of (3.1) plus sweeps, all levels: 1 for uniform weights
  bool converged = true;     //!< area weights: every level settled (AreaIterationOptions)
  double seconds_param = 0.0, seconds_solve = 0.0, seconds_lift = 0.0, seconds_total = 0.0;

  //! The grid as a mesh of quads (r, s), (r+1, s), (r+1, s+1), (r, s+1).
  [[nodiscard]] SurfaceMesh mesh() const;
};

//! Parameterizes the disc over a rectangle with four corners, places a regular (m, n) grid in
//! it (boundary by arc length, interior by (3.1)) and lifts it onto the surface with phi.
//! \throw TopologyError if the mesh is not a disc; InputError for base_u, base_v < 1, levels
//!        outside 0..12, corners that are not four boundary vertices, a remesh larger than
//!        max_memory_bytes; SolverError if a solve fails.
[[nodiscard]] QuadRemesh remesh_quad(const SurfaceMesh& mesh,
                                     const QuadRemeshOptions& options = {});

}  // namespace mercator
