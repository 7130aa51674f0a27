// Internal: a point's local spacing and plane, the one scale of the points module's length rules.
#pragma once

#include <mercator/points/neighbourhoods.hpp>

#include <span>
#include <vector>

namespace mercator::points_detail {

//! The nearest points a point's spacing and plane are taken from.
inline constexpr int kSpacingNeighbours = 10;

//! Per point v: its local spacing, the mean distance from v to its kSpacingNeighbours nearest
//! neighbours in E (all of them where E holds fewer), and the normal of the least-squares plane
//! of v and those neighbours. E of k >= 10 nearest points (the default, automatic k) contains
//! v's 10 nearest points, so these are exactly those: the same as a 10-nearest query, without
//! one. Used by the long-edge test of the tetrahedron's partition (triangulate.cpp), the short
//! handles and the tube rules of the surface repair (mesh_partition.cpp).
struct LocalFrames {
  std::vector<double> spacing;
  std::vector<Vec3> normal;  //!< empty unless asked for
};

//! The spacing of every point, and with `normals` the normal of its local plane (a 3 x 3
//! eigenproblem per point). Parallel over the points.
[[nodiscard]] LocalFrames local_frames(std::span<const Vec3> points, const Neighbourhoods& graph,
                                       bool normals = true);

//! local_frames' spacing alone.
[[nodiscard]] inline std::vector<double> local_spacing(std::span<const Vec3> points,
                                                       const Neighbourhoods& graph) {
  return local_frames(points, graph, false).spacing;
}

}  // namespace mercator::points_detail
