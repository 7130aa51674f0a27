//! \file distortion.hpp
//! Distortion of a parameterization: flips, bijectivity, E_M (thesis eq. 1.23), Dirichlet energy
//! (eq. 1.9), angle and area distortion, stretch (Sander et al. 2001). docs/ALGORITHMS.md defines each.
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <cstddef>
#include <vector>

namespace mercator {

struct DistortionMetrics {
  std::size_t flipped_triangles = 0;   //!< parameter triangles with signed area <= 0
  std::vector<int> flipped_faces;      //!< their ids (all of them)
  bool boundary_simple = true;         //!< every boundary polygon in uv is simple
  bool bijective = false;              //!< no flips and simple boundary
  double mips_energy = 0.0;            //!< sum over faces of (s1^2 + s2^2) / (s1 s2), eq. 1.23
  double mips_energy_per_face = 0.0;   //!< mips_energy / faces (2 is an isometry up to scale)
  double dirichlet_energy = 0.0;       //!< sum over faces of area_3d * (s1^2 + s2^2) / 2, eq. 1.9
  double stretch_l2 = 0.0;             //!< Sander's L2 stretch, normalized to 1 for an isometry
  double stretch_linf = 0.0;           //!< max singular value of the inverse map, normalized
  double angle_distortion = 0.0;       //!< area-weighted mean of (s1/s2 + s2/s1) / 2 - 1 ... see docs
  double area_distortion = 0.0;        //!< area-weighted mean of (s1 s2 + 1/(s1 s2)) / 2 - 1 (normalized)
  std::vector<double> per_face_mips;   //!< (s1^2 + s2^2)/(s1 s2) per face, inf for flipped
  std::vector<double> per_face_area_ratio;  //!< (uv area / total uv) / (3d area / total 3d)
  std::vector<double> per_face_sigma_max;   //!< singular values of the 3D -> 2D map per face
  std::vector<double> per_face_sigma_min;
};

//! \throw InputError if uv.size() != number of vertices, or on non-finite uv.
[[nodiscard]] DistortionMetrics measure_distortion(const SurfaceMesh& mesh,
                                                   const std::vector<Vec2>& uv);

}  // namespace mercator
