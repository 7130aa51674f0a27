//! \file linear.hpp
//! Linear parameterizations of disc-like triangulations (thesis section 1.2).
#pragma once

#include <mercator/core/surface_mesh.hpp>
#include <mercator/numerics/linear_solver.hpp>

#include <functional>
#include <string>
#include <vector>

namespace mercator {

//! Edge weights of the linear system (thesis 1.2.1-1.2.4, plus mean value).
enum class Weights {
  uniform,           //!< eq. 1.7 with p = 0 (Tutte)
  centripetal,       //!< eq. 1.7 with p = 1/2
  chord,             //!< eq. 1.7 with p = 1 (chord length)
  harmonic,          //!< eq. 1.10, cotangent weights (may be negative; map may flip, Fig. 1.11)
  shape_preserving,  //!< eq. 1.17, Floater's shape-preserving weights (Fig. 1.14)
  mean_value,        //!< Floater 2003 (beyond the thesis)
};

//! Boundary maps of thesis 1.2.5.
enum class BoundaryMap {
  circle,          //!< unit circle, chord-length spacing
  circle_uniform,  //!< unit circle, equal spacing
  square,          //!< unit square, four corners, chord-length along sides
  rectangle,       //!< rectangle with side lengths the mean arc lengths of opposite sides
  project,         //!< orthogonal projection into the boundary's least-squares plane (Prop. 1.3)
};

enum class CornerRule {
  angle,     //!< corners at the four boundary vertices with the smallest inner angles
  distance,  //!< corners at evenly distributed boundary arc length
};

[[nodiscard]] std::string to_string(Weights w);
[[nodiscard]] std::string to_string(BoundaryMap b);
[[nodiscard]] std::string to_string(CornerRule r);
//! \throw InputError listing the valid names.
[[nodiscard]] Weights weights_from_string(const std::string& name);
[[nodiscard]] BoundaryMap boundary_map_from_string(const std::string& name);
[[nodiscard]] CornerRule corner_rule_from_string(const std::string& name);

struct LinearParamOptions {
  Weights weights = Weights::shape_preserving;  //!< thesis 1.2.4
  BoundaryMap boundary = BoundaryMap::circle;   //!< thesis 1.2.5
  CornerRule corner_rule = CornerRule::angle;   //!< square / rectangle only
  std::vector<int> corners;  //!< square / rectangle: four boundary vertex ids, overrides the rule
  SolverOptions solver;      //!< thesis 1.2.6; `symmetric` is set by the method
  //! Iterative solvers: also compute the direct solution to trace the error e(k)/e(0).
  bool trace_error = false;
};

struct Parameterization {
  std::vector<Vec2> uv;  //!< one per vertex, indexed like the mesh
  SolveStats stats;
  std::vector<std::string> warnings;  //!< degenerate faces, clamped weights, ...
  double seconds_assembly = 0.0;      //!< weights + matrix
  double seconds_total = 0.0;         //!< mesh in memory to uv
};

//! Maps a disc-like mesh into the plane. Bijective for convex-combination weights and a convex
//! boundary (Thm. 1.6); harmonic weights may flip triangles (report, never throw, for that).
//! \throw TopologyError if the mesh is not a disc (the message says loops, genus, and what to do);
//!        InputError for invalid options (corners not on the boundary, ...).
[[nodiscard]] Parameterization parameterize_linear(const SurfaceMesh& mesh,
                                                   const LinearParamOptions& options = {});

}  // namespace mercator
