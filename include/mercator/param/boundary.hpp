//! \file boundary.hpp
//! Parameterizing the boundary of a disc (thesis 1.2.5): circle, square, rectangle, projection
//! into the least-squares plane (Prop. 1.3).
#pragma once

#include <mercator/core/flat_mesh.hpp>

#include <array>
#include <span>
#include <string>
#include <vector>

namespace mercator {

//! Boundary maps of thesis 1.2.5.
enum class BoundaryMap {
  circle,          //!< unit circle, chord-length spacing (Thm. 1.1 iv)
  circle_uniform,  //!< unit circle, equal spacing
  square,          //!< unit square, four corners, chord-length along sides
  rectangle,       //!< rectangle with side lengths the mean arc lengths of opposite sides
  project,         //!< orthogonal projection into the boundary's least-squares plane (Prop. 1.3)
};

enum class CornerRule {
  angle,     //!< corners at the four boundary vertices with the smallest inner angles
  distance,  //!< corners at evenly distributed boundary arc length
};

[[nodiscard]] std::string to_string(BoundaryMap b);
[[nodiscard]] std::string to_string(CornerRule r);
//! \throw InputError listing the valid names.
[[nodiscard]] BoundaryMap boundary_map_from_string(const std::string& name);
[[nodiscard]] CornerRule corner_rule_from_string(const std::string& name);

//! The least-squares plane of a point set (Prop. 1.3) with an orthonormal frame in it.
struct LeastSquaresPlane {
  Vec3 centroid = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();  //!< eigenvector of the smallest covariance eigenvalue
  Vec3 axis_u = Vec3::UnitX();  //!< eigenvector of the largest eigenvalue
  Vec3 axis_v = Vec3::UnitY();  //!< normal x axis_u
  //! Orthogonal projection of p into the plane, in the frame (axis_u, axis_v) around centroid.
  [[nodiscard]] Vec2 project(const Vec3& p) const {
    const Vec3 d = p - centroid;
    return {d.dot(axis_u), d.dot(axis_v)};
  }
};

//! Least-squares plane of points (at least one; fewer than three give an arbitrary normal).
//! \throw InputError if points is empty.
[[nodiscard]] LeastSquaresPlane fit_plane(std::span<const Vec3> points);

struct BoundaryOptions {
  BoundaryMap map = BoundaryMap::circle;
  CornerRule corner_rule = CornerRule::angle;  //!< square / rectangle only
  //! square / rectangle: four boundary vertex ids, overriding corner_rule (any order; they are
  //! sorted along the loop). Must be empty for the other maps.
  std::vector<int> corners{};
};

struct BoundaryParameterization {
  std::vector<int> vertices;  //!< the loop, as given
  std::vector<Vec2> uv;       //!< one per loop vertex, counter-clockwise
  //! square / rectangle: positions in `vertices` of the corners mapped to (0,0), (a,0), (a,b),
  //! (0,b), increasing along the loop; empty otherwise.
  std::vector<int> corners;
  double width = 0.0, height = 0.0;  //!< square / rectangle: a and b; circle: 2 and 2
};

//! Maps one boundary loop into the plane.
//!
//! - circle: alpha_{i+1} = alpha_i + 2 pi |v_{i+1} - v_i| / L (chord length, Thm. 1.1 iv).
//! - circle_uniform: alpha_i = 2 pi i / n.
//! - square: corners (rule or given) go to (0,0), (1,0), (1,1), (0,1); the vertices between two
//!   corners are placed on that side by chord length.
//! - rectangle: as square, with a = mean length of the loop arcs c1..c2 and c3..c4 and b = mean of
//!   c2..c3 and c4..c1.
//! - project: orthogonal projection into the least-squares plane of the loop (Prop. 1.3),
//!   expressed in a rigid frame of that plane; the frame's orientation makes the loop
//!   counter-clockwise. A planar boundary is reproduced up to a rigid motion.
//!
//! CornerRule::angle takes the four vertices with the smallest inner angle (the sum of the face
//! angles at the vertex, which is the polygon's angle for a planar mesh), greedily skipping a
//! vertex closer than L/8 in arc length to a corner already taken; CornerRule::distance takes the
//! vertices nearest to arc length 0, L/4, L/2, 3L/4 from loop[0].
//!
//! \param loop boundary vertex ids in order, the mesh to the left (BoundaryLoop::vertices).
//! \throw InputError if the loop has fewer than three vertices (four for square / rectangle),
//!        a vertex id is out of range, the given corners are not four distinct vertices of the
//!        loop, corners are given for a circle / project map, or the loop has zero length.
[[nodiscard]] BoundaryParameterization map_boundary(const FlatMesh& mesh, std::span<const int> loop,
                                                    const BoundaryOptions& options = {});

//! The chords on a straight side: edges between two boundary vertices that are not boundary
//! edges and whose endpoints the square / rectangle map puts on one side of the polygon. Every
//! triangle between such a chord and its side has three collinear images, so the convex
//! combination map degenerates there (thesis Cor. 1.3 needs no such triangle; Floater's
//! condition [44]: no dividing edge on a straight side). A chord is reported with its smaller
//! vertex id first, in increasing order. Empty for the circle maps (strictly convex, Thm. 1.6)
//! and for project (not a convex polygon: Thm. 1.6 does not apply).
[[nodiscard]] std::vector<std::array<int, 2>> straight_side_chords(
    const FlatMesh& mesh, const BoundaryParameterization& border);

}  // namespace mercator
