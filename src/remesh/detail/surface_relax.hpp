// Shared steps of the subdivision remesher on the surface itself: the curvature density that
// scales a_u of (3.2), the fan areas a_u, and the relaxation of lifted vertices on the input.
#pragma once

#include <mercator/core/flat_mesh.hpp>
#include <mercator/core/surface_mesh.hpp>

#include <cstdint>
#include <memory>
#include <vector>

namespace mercator::remesh_detail {

//! Per vertex of `flat` (positions alongside): 1 + beta kappa / mean kappa, kappa the largest
//! turn of the vertex normal per unit length over its edges.
[[nodiscard]] std::vector<double> curvature_density(const FlatMesh& flat,
                                                    const std::vector<Vec3>& positions,
                                                    double beta);

//! a_u of eq. 3.2: the fan area around u, times rho_u = 2 pi / (angle sum) where on_boundary[u].
[[nodiscard]] std::vector<double> fan_areas(const std::vector<Vec3>& p,
                                            const std::vector<int>& tris,
                                            const std::vector<std::uint8_t>& on_boundary);

struct SurfaceRelaxation {
  int iterations = 0;  //!< Jacobi steps
  double step = 0.3;   //!< fraction of the way to the weighted centroid per step
};

struct SurfaceSnap {
  double threshold = 0.0;       //!< input points farther than this from the remesh are snapped to
  bool edge_midpoints = false;  //!< the input's edge midpoints are targets too (on thin ridges)
  //! a move may not make its fan's smallest angle smaller than this unless it already was
  double min_angle_degrees = 4.0;
  //! a move may not take its fan's edge midpoints and centroids farther from the input than the
  //! threshold unless they already were, and then no farther
  bool keep_gaps = true;
  //! a move may not turn a triangle of its fan by more than this
  double max_turn_degrees = 60.0;
};

//! A remesh (fixed connectivity `tris`, vertex positions passed in) moved on the surface of
//! `input`: the input's search structures, the remesh's neighbours and fans and the input face
//! under each remesh vertex are built once and kept between the steps.
class SurfaceRelaxer {
 public:
  //! beta: curvature_density's beta for relax's weights (0: a_w alone).
  SurfaceRelaxer(const SurfaceMesh& input, const std::vector<int>& tris, int num_vertices,
                 double beta);
  ~SurfaceRelaxer();
  SurfaceRelaxer(const SurfaceRelaxer&) = delete;
  SurfaceRelaxer& operator=(const SurfaceRelaxer&) = delete;

  //! Moves every vertex with fixed[v] == 0 `iterations` times part of the way to the centroid of
  //! its neighbours weighted by a_w (3.2) times the curvature density at w, within the remesh's
  //! tangent plane, and back onto the closest point of the input (so every vertex stays on the
  //! surface). Returns the largest last move relative to the input's bounding-box diagonal.
  double relax(const SurfaceRelaxation& options, const std::vector<std::uint8_t>& fixed,
               std::vector<Vec3>& points);

  //! Moves, for each input vertex (and edge midpoint) farther than `threshold` from the remesh
  //! (farthest first), the nearest free vertex of the closest remesh triangle's two-ring onto it
  //! and fixes it there, so that the remesh does not cut across tips and ridges that fall between
  //! its vertices. Returns the vertices moved.
  int snap(const SurfaceSnap& options, std::vector<std::uint8_t>& fixed, std::vector<Vec3>& points);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mercator::remesh_detail
