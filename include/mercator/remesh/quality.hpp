//! \file quality.hpp
//! How good a remesh is (thesis 3.2.2, Fig. 3.14, 3.15): closeness to the input (Hausdorff
//! distance both ways), minimum angle, spread of relative triangle size and of E_2 shape
//! deformation, share of valence-6 vertices.
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <vector>

namespace mercator {

struct RemeshQuality {
  //! One-sided distances relative to the input's bounding-box diagonal, measured at samples
  //! (vertices, edge midpoints and face centroids) of one mesh to the closest point of the other.
  double hausdorff_remesh_to_input = 0.0;
  double hausdorff_input_to_remesh = 0.0;
  double min_angle_degrees = 0.0;  //!< smallest corner angle of the remesh's triangles
  //! Relative triangle size area(T) / mean area (metrics relative_triangle_sizes): standard
  //! deviation of its logarithm (0 for equal areas).
  double relative_size_spread = 0.0;
  //! E_2 of the map from the equilateral triangle (metrics triangle_shape_deformation): mean and
  //! standard deviation (2 and 0 for equilateral triangles).
  double shape_mean = 0.0;
  double shape_spread = 0.0;
  //! Interior vertices with six neighbours, as a fraction of all interior vertices.
  double valence6_share = 0.0;
};

//! Measures a triangle remesh against its input.
//! \throw InputError if either mesh has no faces, or the remesh is not a triangle mesh.
[[nodiscard]] RemeshQuality measure_remesh_quality(const SurfaceMesh& input,
                                                   const SurfaceMesh& remesh);

//! Largest distance from the points to the surface of `mesh` (absolute, AABB tree).
[[nodiscard]] double max_distance_to_surface(const SurfaceMesh& mesh,
                                             const std::vector<Vec3>& points);

}  // namespace mercator
