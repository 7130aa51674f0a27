// Flat halfedge arrays of a triangle mesh, edited in place by edge swaps (thesis 2.3.2), and the
// per-triangle measures of thesis 2.3.1 (angles, Voronoi corner areas, unit normal).
#pragma once

#include <mercator/core/surface_mesh.hpp>
#include <mercator/optimize/curvature.hpp>

#include <tbb/parallel_for.h>
#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

namespace mercator::optimize_detail {

//! body(begin, end) over chunks of [0, count), in parallel from a few thousand on: the swap
//! rounds' loops are short, a thread start costs far less than a round (TBB runs on from the
//! first evaluations).
template <class Body>
void for_each_chunk(std::size_t count, const Body& body) {
  auto chunk = [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); };
  if (count >= 4096)
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 1024), chunk);
  else
    chunk(tbb::blocked_range<std::size_t>(0, count));
}

//! body(i) for i in [0, count), as for_each_chunk.
template <class Body>
void for_each_index(std::size_t count, const Body& body) {
  for_each_chunk(count, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) body(i);
  });
}

//! Halfedge h = 3 f + k of triangle f runs from tri[h] to tri[next_half(h)].
[[nodiscard]] inline int next_half(int h) {
  return h % 3 == 2 ? h - 2 : h + 1;
}
[[nodiscard]] inline int prev_half(int h) {
  return h % 3 == 0 ? h + 2 : h - 1;
}

struct HalfedgeArrays {
  int num_vertices = 0;
  std::vector<double> positions;  //!< 3 * num_vertices
  std::vector<int> tri;           //!< 3 * faces: corner vertex = source of halfedge
  std::vector<int> opp;           //!< 3 * faces: opposite halfedge, -1 on the boundary
  std::vector<int> edge_of;       //!< 3 * faces: edge id of each halfedge
  std::vector<int> edge_half;     //!< per edge: one of its halfedges (-1: an edge without faces)

  [[nodiscard]] Vec3 point(int v) const {
    return {positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]};
  }
  [[nodiscard]] int num_faces() const { return static_cast<int>(tri.size() / 3); }
  [[nodiscard]] int num_edges() const { return static_cast<int>(edge_half.size()); }
};

//! Pairs the halfedges of flat triangles; edge ids in order of (min, max) vertex pairs.
//! \throw InputError as discrete_curvatures(positions, triangles).
[[nodiscard]] HalfedgeArrays halfedges_from_triangles(const std::vector<double>& positions,
                                                      const std::vector<int>& triangles);

//! Face f of the mesh becomes slots 3f..3f+2 starting at halfedge(f); edge ids are the mesh's
//! edge indices (the curvatures' layout; the swaps use spatial_halfedges_from_mesh).
//! \throw InputError for removed elements, non-triangle faces, non-finite coordinates.
[[nodiscard]] HalfedgeArrays halfedges_from_mesh(const SurfaceMesh& mesh);

//! Arrays of a mesh laid out for the swaps' memory reads, and the way back to the mesh.
struct SpatialHalfedges {
  HalfedgeArrays arrays;
  std::vector<int> mesh_edge;  //!< the mesh's edge index of each edge id
};

//! The arrays of halfedges_from_mesh renumbered for locality: triangles in Z-order of their
//! centroids (ties impossible: by face index), edges in the order the triangles' halfedges first
//! use them (edges without a triangle last), vertices in the order the triangles first use them
//! (isolated ones last). The faces are gathered, sorted and permuted in parallel; the edge and
//! vertex numbering is one serial scan each.
//! \throw InputError as halfedges_from_mesh.
[[nodiscard]] SpatialHalfedges spatial_halfedges_from_mesh(const SurfaceMesh& mesh);

//! Swaps interior edge e between triangles (a, b, c) and (b, a, d) to (c, d): the triangle of
//! edge_half(e) becomes (c, d, b), the other (d, c, a); edge e keeps its id.
void swap_edge(HalfedgeArrays& m, int e);

//! Curvatures (thesis 2.3.1) of the current triangles of m. mean_only: |H̄| alone (all F2
//! reads), K̄ and the Voronoi areas left 0: no angles (three atan2 per face) computed.
[[nodiscard]] DiscreteCurvatures curvatures_of(const HalfedgeArrays& m, bool mean_only = false);

//! Angles, Voronoi corner areas (thesis Fig. 2.17) and unit normal (zero if degenerate).
struct TriangleMeasures {
  std::array<double, 3> angle{};
  std::array<double, 3> voronoi{};
  Vec3 normal = Vec3::Zero();
  double twice_area = 0.0;
};

[[nodiscard]] inline TriangleMeasures measure_triangle(const Vec3& p0, const Vec3& p1,
                                                       const Vec3& p2) {
  const Vec3 u = p1 - p0, v = p2 - p0, w = p2 - p1;
  const Vec3 cross = u.cross(v);
  const double twice_area = cross.norm();
  const double d0 = u.dot(v), d1 = -u.dot(w), d2 = v.dot(w);  // dot products at the corners
  TriangleMeasures m;
  m.twice_area = twice_area;
  m.angle = {std::atan2(twice_area, d0), std::atan2(twice_area, d1), std::atan2(twice_area, d2)};
  if (!(twice_area > 0.0)) return m;
  m.normal = cross / twice_area;
  const double l01 = u.squaredNorm(), l02 = v.squaredNorm(), l12 = w.squaredNorm();
  const double area = 0.5 * twice_area;
  if (d0 < 0.0) {  // obtuse at p0: the right triangles at p1 and p2 (Fig. 2.17 right)
    m.voronoi[1] = l01 * twice_area / (8.0 * d1);
    m.voronoi[2] = l02 * twice_area / (8.0 * d2);
    m.voronoi[0] = area - m.voronoi[1] - m.voronoi[2];
  } else if (d1 < 0.0) {
    m.voronoi[0] = l01 * twice_area / (8.0 * d0);
    m.voronoi[2] = l12 * twice_area / (8.0 * d2);
    m.voronoi[1] = area - m.voronoi[0] - m.voronoi[2];
  } else if (d2 < 0.0) {
    m.voronoi[0] = l02 * twice_area / (8.0 * d0);
    m.voronoi[1] = l12 * twice_area / (8.0 * d1);
    m.voronoi[2] = area - m.voronoi[0] - m.voronoi[1];
  } else {  // non-obtuse: (b² cot β + c² cot γ) / 8 with cot = dot / (2 area)
    const double s = 1.0 / (8.0 * twice_area);
    m.voronoi[0] = (l02 * d1 + l01 * d2) * s;
    m.voronoi[1] = (l12 * d0 + l01 * d2) * s;
    m.voronoi[2] = (l12 * d0 + l02 * d1) * s;
  }
  return m;
}

//! Only twice the area and the unit normal (what F2's swap values read): measure_triangle's
//! values without its three angles and Voronoi areas.
[[nodiscard]] inline TriangleMeasures measure_normal(const Vec3& p0, const Vec3& p1,
                                                     const Vec3& p2) {
  const Vec3 cross = (p1 - p0).cross(p2 - p0);
  TriangleMeasures m;
  m.twice_area = cross.norm();
  if (m.twice_area > 0.0) m.normal = cross / m.twice_area;
  return m;
}

//! The angle between two unit normals in [0, π]; 0 when one is zero (a degenerate triangle).
[[nodiscard]] inline double dihedral_angle(const Vec3& n1, const Vec3& n2) {
  return std::atan2(n1.cross(n2).norm(), n1.dot(n2));
}

//! sin β and cos β of the angle β between two unit normals, for a bound before the atan2.
struct DihedralSides {
  double sine = 0.0, cosine = 1.0;
  //! dihedral_angle of the normals: the same atan2 of the same values.
  [[nodiscard]] double angle() const { return std::atan2(sine, cosine); }
  //! β >= sin β, and β >= π (1 - sin β / 2) where cos β < 0 (asin is convex on [0, 1]).
  [[nodiscard]] double lower_bound() const {
    return cosine >= 0.0 ? sine : std::numbers::pi * (1.0 - 0.5 * sine);
  }
};
[[nodiscard]] inline DihedralSides dihedral_sides(const Vec3& n1, const Vec3& n2) {
  return {n1.cross(n2).norm(), n1.dot(n2)};
}

}  // namespace mercator::optimize_detail
