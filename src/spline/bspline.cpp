// Uniform bicubic B-spline surfaces: construction and evaluation (thesis 4.2).
#include <mercator/error.hpp>
#include <mercator/spline/bspline.hpp>

#include "spline/detail/basis.hpp"

#include <cmath>
#include <string>

namespace mercator {

namespace {

std::vector<double> uniform_knots(int size, double a, double b) {
  const double h = (b - a) / (size - 3);
  std::vector<double> knots(size + 4);
  for (int i = 0; i < size + 4; ++i) knots[i] = a + (i - 3) * h;
  knots[size] = b;  // the domain's end exactly, not a + (size-3)h rounded
  return knots;
}

void check_interval(const char* name, double a, double b) {
  if (!std::isfinite(a) || !std::isfinite(b) || !(a < b))
    throw InputError(std::string("B-spline domain: the ") + name + " interval [" +
                     std::to_string(a) + ", " + std::to_string(b) +
                     "] is empty or not finite; give finite bounds with min < max");
}

//! One direction of refine_uniform on `count` rows of `stride`-spaced values: fine d_j = sum_i
//! c_i w_{j - 2i + 3} with the mask w = (1, 4, 6, 4, 1) / 8 (N_i = sum_k w_k N~_{2i-3+k}).
std::vector<Vec3> refine_direction(const std::vector<Vec3>& c, int size, int other, bool outer) {
  static constexpr double w[5] = {1.0 / 8, 4.0 / 8, 6.0 / 8, 4.0 / 8, 1.0 / 8};
  const int fine = 2 * (size - 3) + 3;
  std::vector<Vec3> d(static_cast<std::size_t>(fine) * other, Vec3::Zero());
  const auto at = [&](int i, int o) { return outer ? i * other + o : o * size + i; };
  const auto fine_at = [&](int j, int o) { return outer ? j * other + o : o * fine + j; };
  for (int j = 0; j < fine; ++j)
    for (int i = (j - 1) / 2; i <= (j + 3) / 2; ++i) {
      const int k = j - 2 * i + 3;
      if (i < 0 || i >= size || k < 0 || k > 4) continue;
      for (int o = 0; o < other; ++o) d[fine_at(j, o)] += w[k] * c[at(i, o)];
    }
  return d;
}

}  // namespace

BSplineSurface refine_uniform(const BSplineSurface& surface) {
  BSplineSurface fine =
      make_uniform_bspline(2 * (surface.size_u - 3) + 3, 2 * (surface.size_v - 3) + 3,
                           surface.u_min(), surface.u_max(), surface.v_min(), surface.v_max());
  // u index outer: refine u (rows of size_v values), then v within each of the fine rows
  const std::vector<Vec3> in_u =
      refine_direction(surface.control_points, surface.size_u, surface.size_v, true);
  fine.control_points = refine_direction(in_u, surface.size_v, fine.size_u, false);
  return fine;
}

BSplineSurface make_uniform_bspline(int size_u, int size_v, double u0, double u1, double v0,
                                    double v1) {
  if (size_u < 4 || size_v < 4)
    throw InputError("B-spline grid " + std::to_string(size_u) + "x" + std::to_string(size_v) +
                     " is too small; a bicubic B-spline needs at least 4x4 control points");
  check_interval("u", u0, u1);
  check_interval("v", v0, v1);
  BSplineSurface s;
  s.size_u = size_u;
  s.size_v = size_v;
  s.knots_u = uniform_knots(size_u, u0, u1);
  s.knots_v = uniform_knots(size_v, v0, v1);
  s.control_points.assign(static_cast<std::size_t>(size_u) * size_v, Vec3::Zero());
  return s;
}

Vec3 evaluate(const BSplineSurface& surface, double u, double v) {
  double tu = 0, tv = 0;
  const int ku = spline_detail::span_of(surface.knots_u, surface.size_u, u, tu) - 3;
  const int kv = spline_detail::span_of(surface.knots_v, surface.size_v, v, tv) - 3;
  const auto nu = spline_detail::span_values(tu);
  const auto nv = spline_detail::span_values(tv);
  Vec3 f = Vec3::Zero();
  for (int a = 0; a < 4; ++a) {
    Vec3 row = Vec3::Zero();
    for (int b = 0; b < 4; ++b) row += nv[b] * surface.control(ku + a, kv + b);
    f += nu[a] * row;
  }
  return f;
}

SurfacePoint evaluate_derivatives(const BSplineSurface& surface, double u, double v) {
  const auto bu = spline_detail::span_basis(surface.knots_u, surface.size_u, u);
  const auto bv = spline_detail::span_basis(surface.knots_v, surface.size_v, v);
  SurfacePoint p{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(),
                 Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  for (int a = 0; a < 4; ++a) {
    Vec3 r0 = Vec3::Zero(), r1 = Vec3::Zero(), r2 = Vec3::Zero();
    for (int b = 0; b < 4; ++b) {
      const Vec3& c = surface.control(bu.first + a, bv.first + b);
      r0 += bv.n[b] * c;
      r1 += bv.d1[b] * c;
      r2 += bv.d2[b] * c;
    }
    p.f += bu.n[a] * r0;
    p.f_u += bu.d1[a] * r0;
    p.f_uu += bu.d2[a] * r0;
    p.f_v += bu.n[a] * r1;
    p.f_uv += bu.d1[a] * r1;
    p.f_vv += bu.n[a] * r2;
  }
  return p;
}

}  // namespace mercator
