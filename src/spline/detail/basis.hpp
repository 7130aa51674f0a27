//! \file basis.hpp
//! The four uniform cubic B-splines that are non-zero on one knot span (thesis 4.2), shared by
//! evaluation and the fitting's assembly.
#pragma once

#include <mercator/spline/bspline.hpp>

#include <algorithm>
#include <array>
#include <cmath>

namespace mercator::spline_detail {

//! N_{first+r}(u), r = 0..3, and their first and second derivatives with respect to u.
struct SpanBasis {
  int first = 0;
  std::array<double, 4> n{}, d1{}, d2{};
};

//! The pieces of N_0^3 over (0,1,2,3,4) at t+3, t+2, t+1, t for t in [0,1], by Horner's rule
//! (thesis 4.2): N_0^3(x) = x^3/6 on [0,1[, -x^3/2 + 2x^2 - 2x + 2/3 on [1,2[, N_0^3(4-x) beyond.
inline std::array<double, 4> span_values(double t) {
  const double s = 1 - t;
  return {s * s * s / 6, ((0.5 * t - 1) * t) * t + 2.0 / 3,
          ((-0.5 * t + 0.5) * t + 0.5) * t + 1.0 / 6, t * t * t / 6};
}
//! d/dt of span_values.
inline std::array<double, 4> span_first(double t) {
  const double s = 1 - t;
  return {-0.5 * s * s, (1.5 * t - 2) * t, (-1.5 * t + 1) * t + 0.5, 0.5 * t * t};
}
//! d^2/dt^2 of span_values.
inline std::array<double, 4> span_second(double t) {
  return {1 - t, 3 * t - 2, 1 - 3 * t, t};
}

//! The knot span of u (clamped to the domain [knots[3], knots[size]]) and its local coordinate.
inline int span_of(const std::vector<double>& knots, int size, double u, double& t) {
  const double h = knots[1] - knots[0];
  const double x = (std::clamp(u, knots[3], knots[size]) - knots[0]) / h;
  const int k = std::clamp(static_cast<int>(std::floor(x)), 3, size - 1);
  t = std::clamp(x - k, 0.0, 1.0);
  return k;
}

//! The basis functions of one direction at u.
inline SpanBasis span_basis(const std::vector<double>& knots, int size, double u) {
  double t = 0;
  const int k = span_of(knots, size, u, t);
  const double h = knots[1] - knots[0];
  SpanBasis b;
  b.first = k - 3;
  b.n = span_values(t);
  b.d1 = span_first(t);
  b.d2 = span_second(t);
  for (int r = 0; r < 4; ++r) {
    b.d1[r] /= h;
    b.d2[r] /= h * h;
  }
  return b;
}

}  // namespace mercator::spline_detail
