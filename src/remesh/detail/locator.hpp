// Point location in a planar triangulation and barycentric interpolation over it: the lifting
// phi of thesis 3.2.2 (a remesh vertex u in the parameter domain goes to the point of the
// surface triangle whose image contains u).
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <array>
#include <span>
#include <vector>

namespace mercator::remesh_detail {

struct Location {
  int face = -1;                 //!< triangle containing the point (or the nearest one)
  std::array<double, 3> bary{};  //!< barycentric coordinates in it, >= 0, summing to 1
  bool inside = true;            //!< false: the point was outside and was clamped
};

//! A uniform grid of buckets over the triangles' bounding boxes. Containment is decided with
//! exact orientation predicates, so a point on an edge or a vertex is found in one of its
//! triangles; a point outside every triangle (rounding at the boundary) goes to the closest
//! point of the nearest triangle.
class TriangleLocator {
 public:
  //! uv: the points; triangles: 3 ids per triangle, counter-clockwise.
  TriangleLocator(std::span<const Vec2> uv, std::span<const int> triangles);
  [[nodiscard]] Location locate(const Vec2& p) const;
  //! As locate, walking from triangle `hint` (a point that moved a little since it was found,
  //! or a new point next to one found there); the grid where the walk leaves the domain.
  [[nodiscard]] Location locate(const Vec2& p, int hint) const;

 private:
  [[nodiscard]] bool contains(int t, const Vec2& p) const;
  [[nodiscard]] Location nearest(const Vec2& p) const;
  [[nodiscard]] Location inside(int t, const Vec2& p) const;
  [[nodiscard]] std::array<int, 2> cell_of(const Vec2& p) const;
  void link_neighbours();
  std::span<const Vec2> uv_;
  std::span<const int> triangles_;
  Vec2 min_ = Vec2::Zero();
  double inv_cell_ = 1.0;
  int nx_ = 1, ny_ = 1;
  std::vector<int> cell_offsets_, cell_triangles_;  // CSR: triangles overlapping each cell
  std::vector<int> neighbour_;  // per triangle edge: the triangle across it, -1 on the boundary
};

//! Barycentric coordinates of p in the triangle (a, b, c) (unclamped).
[[nodiscard]] std::array<double, 3> barycentric(const Vec2& a, const Vec2& b, const Vec2& c,
                                                const Vec2& p);

//! sum bary[k] * value[triangle corner k].
[[nodiscard]] Vec3 interpolate(const Location& loc, std::span<const int> triangles,
                               std::span<const Vec3> values);

}  // namespace mercator::remesh_detail
