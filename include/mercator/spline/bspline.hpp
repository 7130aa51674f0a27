//! \file bspline.hpp
//! Uniform bicubic tensor-product B-spline surfaces (thesis 4.2): the type every fit returns and
//! every exporter (JSON, OBJ, STEP, IGES) reads.
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <vector>

namespace mercator {

//! F(u, v) = sum_i sum_j c_ij N_i(u) N_j(v), i < size_u, j < size_v, over uniform knot vectors
//! knots_u = (t_0 < ... < t_{size_u + 3}) and knots_v = (s_0 < ... < s_{size_v + 3}); the
//! domain is [t_3, t_{size_u}] x [s_3, s_{size_v}] (thesis 4.2; degree 3 in both directions).
struct BSplineSurface {
  static constexpr int degree = 3;
  int size_u = 0;                    //!< M: control points in u
  int size_v = 0;                    //!< N: control points in v
  std::vector<double> knots_u;       //!< size_u + 4 uniform knots
  std::vector<double> knots_v;       //!< size_v + 4 uniform knots
  std::vector<Vec3> control_points;  //!< u index outer: c_ij = control_points[i * size_v + j]

  [[nodiscard]] const Vec3& control(int i, int j) const { return control_points[i * size_v + j]; }
  [[nodiscard]] double u_min() const { return knots_u[3]; }
  [[nodiscard]] double u_max() const { return knots_u[size_u]; }
  [[nodiscard]] double v_min() const { return knots_v[3]; }
  [[nodiscard]] double v_max() const { return knots_v[size_v]; }
};

//! F and its partial derivatives at one parameter point.
struct SurfacePoint {
  Vec3 f, f_u, f_v, f_uu, f_uv, f_vv;
};

//! A uniform surface of size_u x size_v control points (all zero) whose domain is
//! [u0, u1] x [v0, v1]. \throw InputError if a size is below 4 or an interval is empty/not finite.
[[nodiscard]] BSplineSurface make_uniform_bspline(int size_u, int size_v, double u0, double u1,
                                                  double v0, double v1);

//! F(u, v) by Horner's rule on the explicit pieces of N_0^3 (thesis 4.2); (u, v) outside the
//! domain is clamped to it.
[[nodiscard]] Vec3 evaluate(const BSplineSurface& surface, double u, double v);

//! F, F_u, F_v, F_uu, F_uv, F_vv at (u, v), clamped to the domain like evaluate().
[[nodiscard]] SurfacePoint evaluate_derivatives(const BSplineSurface& surface, double u, double v);

//! The same surface on the knot vectors with every knot span halved (knot insertion at the span
//! midpoints; 2(size_u - 3) + 3 x 2(size_v - 3) + 3 control points, the same domain): uniform
//! cubic subdivision, c_i -> (c_{i-1} + 6 c_i + c_{i+1}) / 8 and (c_i + c_{i+1}) / 2 per
//! direction. Exact: the refined surface evaluates to the same points (the nested spaces of the
//! hierarchical fit, thesis 4.3.4).
[[nodiscard]] BSplineSurface refine_uniform(const BSplineSurface& surface);

}  // namespace mercator
