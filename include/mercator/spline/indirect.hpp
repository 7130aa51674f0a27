//! \file indirect.hpp
//! Indirect approximation (thesis 4.4): a quad grid of (m+1) x (n+1) points (e.g. from the quad
//! remesh, 3.3) is interpolated at the knots by a uniform bicubic B-spline with natural end
//! conditions, by tridiagonal solves in each direction.
#pragma once

#include <mercator/spline/bspline.hpp>

#include <span>

namespace mercator {

//! Interpolates the (m+1)x(n+1) grid points[r*(n+1)+s] at the knots with natural end conditions.
//! The result has (m+3) x (n+3) control points over the knot vectors (-3, ..., m+3) and
//! (-3, ..., n+3), domain [0, m] x [0, n], F(r, s) = points[r*(n+1)+s], F_uu = 0 on the edges
//! u = 0, m, F_vv = 0 on v = 0, n and F_uuvv = 0 at the four corners (thesis 4.4, eq. 4.13-4.15).
//! Cost O(m n) after the two tridiagonal factorizations (the thesis's A' = MA, B' = MB).
//! \throw InputError if m or n is below 1 or points.size() != (m+1)(n+1) or a point is not finite.
[[nodiscard]] BSplineSurface interpolate_grid(int m, int n, std::span<const Vec3> points);

}  // namespace mercator
