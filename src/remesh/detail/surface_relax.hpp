// Shared steps of the subdivision remesher on the surface itself: the curvature density that
// scales a_u of (3.2), the fan areas a_u, and the relaxation of lifted vertices on the input.
#pragma once

#include <mercator/core/flat_mesh.hpp>
#include <mercator/core/surface_mesh.hpp>

#include <cstdint>
#include <memory>
#include <utility>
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

//! The mean edge length of a triangle list (each triangle's first edge).
[[nodiscard]] double mean_edge_length(const std::vector<Vec3>& points,
                                      const std::vector<int>& tris);

//! The closest point to p of triangle (a, b, c) (Ericson, Real-Time Collision Detection 5.1.5).
[[nodiscard]] Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

//! Spatial hash of a triangle list (Teschner et al. 2003): each triangle in the buckets of the
//! cubic cells its bounding box overlaps, so that a distance query scans only the cells near
//! the point. Built in two linear passes (the snap rebuilds it for every move of the remesh).
//! A triangle whose box spans more than a few cells per side (a large flat next to fine
//! fillets) is kept in a list that every scan checks, so the build stays linear.
class TriangleHash {
 public:
  //! Cells of the triangles' mean edge length. points and tris must outlive the hash.
  TriangleHash(const std::vector<Vec3>& points, const std::vector<int>& tris);
  //! A triangle at distance <= r from p (the first found), or -1 when there is none.
  [[nodiscard]] int any_within(const Vec3& p, double r) const;
  //! The closest triangle to p (-1 for no triangles) and its distance.
  [[nodiscard]] std::pair<int, double> closest(const Vec3& p) const;

 private:
  //! The closest triangle among those in the cells that the cube of half side r around p
  //! overlaps, stopping at the first one closer than sqrt(stop2).
  void scan(const Vec3& p, double r, double stop2, int& best, double& best2) const;
  [[nodiscard]] double squared_distance(int t, const Vec3& p) const;
  [[nodiscard]] std::size_t bucket(long long i, long long j, long long k) const;
  const std::vector<Vec3>& points_;
  const std::vector<int>& tris_;
  double inv_cell_ = 1.0;
  double extent_ = 0.0;  // the triangles' bounding-box diagonal
  std::size_t mask_ = 0;
  std::vector<std::size_t> offsets_;  // CSR per bucket
  std::vector<int> triangles_;
  std::vector<int> large_;  // triangles in no bucket: scanned by every query
};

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
  //! tangent plane, and back onto the input by a walk from its current input face (a local
  //! closest point, which does not jump to another sheet; so every vertex stays on the surface).
  //! Returns the largest last move relative to the input's bounding-box diagonal.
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
