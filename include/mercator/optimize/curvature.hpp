//! \file curvature.hpp
//! Discrete Gaussian and absolute mean curvature per vertex with Voronoi areas (thesis 2.3.1).
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace mercator {

//! Integral curvatures and Voronoi areas, one entry per vertex (indexed like the input).
//! Pointwise values are the integrals over the area: K = K̄ / S, |H| = |H̄| / S.
struct DiscreteCurvatures {
  //! K̄_v = 2π - Σ α_i at interior vertices (thesis eq. 2.1); π - Σ α_i at boundary vertices (the
  //! turning angle), so that Σ_v K̄_v = 2π χ on every mesh (Gauss-Bonnet). 0 for isolated vertices.
  std::vector<double> gauss;
  //! |H̄_v| = 1/4 Σ_i ||e_i|| |β_i| over the interior edges at v (thesis eq. 2.1); β_i is the
  //! dihedral angle between the normals of the two triangles at e_i, in [0, π].
  std::vector<double> mean_abs;
  //! area(S_v^V): the Voronoi cells of v restricted to its triangles, with the obtuse-triangle
  //! case of thesis Fig. 2.17; the areas of all vertices sum to the surface area.
  std::vector<double> voronoi_area;
  std::vector<std::uint8_t> on_boundary;  //!< 1 for boundary and isolated vertices

  //! K = K̄ / S (0 where S = 0).
  [[nodiscard]] double gauss_density(int v) const;
  //! |H| = |H̄| / S (0 where S = 0).
  [[nodiscard]] double mean_abs_density(int v) const;
};

//! The Voronoi areas of the corners of triangle (p0, p1, p2), thesis Fig. 2.17: for a non-obtuse
//! triangle area(S_A) = (b² cot β + c² cot γ) / 8; for a triangle obtuse at A, area(S_B) =
//! c² tan β / 8, area(S_C) = b² tan γ / 8 and area(S_A) = area - area(S_B) - area(S_C).
//! All 0 for a degenerate (zero-area) triangle.
[[nodiscard]] std::array<double, 3> voronoi_corner_areas(const Vec3& p0, const Vec3& p1,
                                                         const Vec3& p2);

//! Curvatures of a triangle mesh given as flat arrays.
//! \param positions 3 * V coordinates x0 y0 z0 x1 ...
//! \param triangles 3 * F vertex ids, consistently oriented
//! \throw InputError for a vertex id out of range, a non-finite coordinate, an edge shared by
//!        more than two triangles or by two triangles of opposite orientation (message names
//!        the edge), or array sizes that are not multiples of 3.
[[nodiscard]] DiscreteCurvatures discrete_curvatures(const std::vector<double>& positions,
                                                     const std::vector<int>& triangles);

//! Curvatures of a SurfaceMesh (vertex ids = the mesh's indices).
//! \throw InputError if the mesh has removed elements (call collect_garbage() first) or a face
//!        that is not a triangle.
[[nodiscard]] DiscreteCurvatures discrete_curvatures(const SurfaceMesh& mesh);

}  // namespace mercator
