//! \file surface_output_check.hpp
//! The well-formedness check every output of a BSplineSurface runs first (internal).
#pragma once

#include <mercator/error.hpp>
#include <mercator/spline/bspline.hpp>

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace mercator::spline_detail {

inline void check_knots(const std::vector<double>& knots, int size, const char* who,
                        const char* name) {
  if (knots.size() != static_cast<std::size_t>(size) + 4)
    throw InputError(std::string(who) + ": " + name + " has " + std::to_string(knots.size()) +
                     " knots for " + std::to_string(size) + " control points; it needs " +
                     std::to_string(size + 4));
  for (std::size_t k = 0; k < knots.size(); ++k) {
    if (!std::isfinite(knots[k]))
      throw InputError(std::string(who) + ": " + name + "[" + std::to_string(k) +
                       "] is not finite");
    if (k > 0 && !(knots[k] > knots[k - 1]))
      throw InputError(std::string(who) + ": " + name + "[" + std::to_string(k) +
                       "] does not increase; the knots must be strictly increasing");
  }
}

//! \throw InputError naming the first malformed part of s (sizes, knots, non-finite points).
inline void check_surface(const BSplineSurface& s, const char* who) {
  if (s.size_u < 4 || s.size_v < 4)
    throw InputError(std::string(who) +
                     ": a bicubic surface needs at least 4 x 4 control points, got " +
                     std::to_string(s.size_u) + " x " + std::to_string(s.size_v));
  check_knots(s.knots_u, s.size_u, who, "knots_u");
  check_knots(s.knots_v, s.size_v, who, "knots_v");
  const auto count = static_cast<std::size_t>(s.size_u) * static_cast<std::size_t>(s.size_v);
  if (s.control_points.size() != count)
    throw InputError(std::string(who) + ": " + std::to_string(s.control_points.size()) +
                     " control points for a " + std::to_string(s.size_u) + " x " +
                     std::to_string(s.size_v) + " grid");
  for (std::size_t k = 0; k < count; ++k)
    if (!s.control_points[k].allFinite())
      throw InputError(std::string(who) + ": control point " + std::to_string(k) +
                       " is not finite");
}

}  // namespace mercator::spline_detail
