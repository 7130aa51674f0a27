//! \file orientation.hpp
//! Filtered orientation of three uv points: the floating-point determinant where its sign is
//! certain, else CGAL's exact predicate (shared by metrics/uv_atlas.cpp and remesh/locator.cpp;
//! not public).
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <cmath>

namespace mercator::core_detail {

//! Sign of the determinant of (b - a, c - a) where the floating-point value is certain (Shewchuk's
//! error bound of orient2d, a little widened; the last term keeps products that may have
//! underflowed out), else 0: the caller decides with orientation_exact.
inline int orientation_filtered(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double l = (b.x() - a.x()) * (c.y() - a.y()), r = (b.y() - a.y()) * (c.x() - a.x());
  const double det = l - r, bound = 1e-15 * (std::abs(l) + std::abs(r)) + 1e-290;
  if (det > bound) return 1;
  if (-det > bound) return -1;
  return 0;
}

//! CGAL's exact orientation of (a, b, c): 1 left turn, -1 right turn, 0 collinear.
inline int orientation_exact(const Vec2& a, const Vec2& b, const Vec2& c) {
  return static_cast<int>(CGAL::orientation(
      Kernel::Point_2(a.x(), a.y()), Kernel::Point_2(b.x(), b.y()), Kernel::Point_2(c.x(), c.y())));
}

//! The filtered orientation, exact where the filter is not certain.
inline int orientation_sign(const Vec2& a, const Vec2& b, const Vec2& c) {
  const int s = orientation_filtered(a, b, c);
  return s != 0 ? s : orientation_exact(a, b, c);
}

}  // namespace mercator::core_detail
