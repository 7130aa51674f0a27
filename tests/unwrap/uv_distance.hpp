// Exact-enough distances between uv triangles for the unwrap tests' padding checks.
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <algorithm>
#include <array>

namespace mercator::unwrap_test {

inline double segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * d)).norm();
}

//! Smallest distance between two disjoint triangles (their vertex-edge distances).
inline double triangle_distance(const std::array<Vec2, 3>& s, const std::array<Vec2, 3>& t) {
  double d = 1e300;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      d = std::min(d, segment_distance(s[i], t[j], t[(j + 1) % 3]));
      d = std::min(d, segment_distance(t[i], s[j], s[(j + 1) % 3]));
    }
  return d;
}

}  // namespace mercator::unwrap_test
