// Plain outputs of a B-spline surface: JSON, a curvature-coloured OBJ tessellation and curvature
// statistics (Gaussian and mean curvature from the first and second fundamental forms).
#include "spline/detail/surface_output_check.hpp"

#include <mercator/core/atomic_file.hpp>
#include <mercator/error.hpp>
#include <mercator/render/colormap.hpp>
#include <mercator/spline/surface_output.hpp>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <iomanip>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

namespace mercator {
namespace {

struct Curvature {
  double gaussian = 0.0, mean = 0.0;
  bool regular = false;  //!< F_u x F_v is not degenerate
};

//! Below these lengths of F_u, F_v a point counts as singular: 1e-12 of the control net's size
//! over the domain's width (round-off of a constant surface is far below, any real one above).
struct Degeneracy {
  double min_u = 0.0, min_v = 0.0;
};

//! The diagonal of the control points' bounding box.
double net_size(const BSplineSurface& s) {
  Vec3 lo = s.control_points.front(), hi = lo;
  for (const Vec3& c : s.control_points) {
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  return (hi - lo).norm();
}

Degeneracy degeneracy_of(const BSplineSurface& s) {
  const double size = net_size(s);
  if (!(size > 0.0)) return {1e300, 1e300};  // a single point: singular everywhere
  return {1e-12 * size / (s.u_max() - s.u_min()), 1e-12 * size / (s.v_max() - s.v_min())};
}

//! K = (LN - M^2) / (EG - F^2), H = (EN - 2FM + GL) / (2(EG - F^2)), normal F_u x F_v.
Curvature curvature_at(const SurfacePoint& p, const Degeneracy& tiny) {
  const Vec3 normal = p.f_u.cross(p.f_v);
  const double area = normal.norm();
  const double e = p.f_u.squaredNorm(), f = p.f_u.dot(p.f_v), g = p.f_v.squaredNorm();
  if (!(e > tiny.min_u * tiny.min_u && g > tiny.min_v * tiny.min_v &&
        area > 1e-10 * std::sqrt(e * g)))
    return {};
  const Vec3 n = normal / area;
  const double l = p.f_uu.dot(n), m = p.f_uv.dot(n), nn = p.f_vv.dot(n);
  const double det = area * area;  // EG - F^2 = |F_u x F_v|^2
  return {(l * nn - m * m) / det, (e * nn - 2.0 * f * m + g * l) / (2.0 * det), true};
}

double grid_parameter(double lo, double hi, int k, int last) {
  return k == last ? hi : lo + (hi - lo) * k / last;
}

void write_numbers(std::ostream& out, const std::vector<double>& values) {
  out << '[';
  for (std::size_t k = 0; k < values.size(); ++k) out << (k ? ", " : "") << values[k];
  out << ']';
}

//! The scale of the diverging colours: the 98th percentile of |value| (outliers saturate), at
//! least `floor` (so round-off on a flat surface stays the centre colour).
double colour_scale(std::vector<double> magnitudes, double floor) {
  if (magnitudes.empty()) return floor;
  const auto k = static_cast<std::size_t>(0.98 * static_cast<double>(magnitudes.size() - 1));
  std::nth_element(magnitudes.begin(), magnitudes.begin() + static_cast<std::ptrdiff_t>(k),
                   magnitudes.end());
  return std::max(magnitudes[k], floor);
}

}  // namespace

void write_surface_json(const std::filesystem::path& path, const BSplineSurface& s) {
  spline_detail::check_surface(s, "write_surface_json");
  write_file_atomically(path, [&](std::ostream& out) {
    out << std::setprecision(17);
    out << "{\n  \"degree\": " << BSplineSurface::degree << ",\n  \"grid\": [" << s.size_u << ", "
        << s.size_v << "],\n  \"knots_u\": ";
    write_numbers(out, s.knots_u);
    out << ",\n  \"knots_v\": ";
    write_numbers(out, s.knots_v);
    out << ",\n  \"control_points\": [";
    for (std::size_t k = 0; k < s.control_points.size(); ++k) {
      const Vec3& c = s.control_points[k];
      out << (k ? ",\n    " : "\n    ") << '[' << c.x() << ", " << c.y() << ", " << c.z() << ']';
    }
    out << "\n  ]\n}\n";
  });
}

void write_tessellation_obj(const std::filesystem::path& path, const BSplineSurface& s,
                            int resolution, CurvatureColour colour) {
  spline_detail::check_surface(s, "write_tessellation_obj");
  if (resolution < 1)
    throw InputError("write_tessellation_obj: resolution " + std::to_string(resolution) +
                     " is below 1; pass the number of grid cells per direction");
  const int side = resolution + 1;
  const Degeneracy tiny = degeneracy_of(s);
  std::vector<SurfacePoint> points(static_cast<std::size_t>(side) * side);
  std::vector<double> value(points.size(), 0.0);
  tbb::parallel_for(0, side, [&](int a) {
    const double u = grid_parameter(s.u_min(), s.u_max(), a, resolution);
    for (int b = 0; b < side; ++b) {
      const std::size_t k = static_cast<std::size_t>(a) * side + b;
      points[k] = evaluate_derivatives(s, u, grid_parameter(s.v_min(), s.v_max(), b, resolution));
      const Curvature c = curvature_at(points[k], tiny);
      value[k] = colour == CurvatureColour::gaussian ? c.gaussian : c.mean;
    }
  });
  std::vector<double> magnitudes(value.size());
  std::transform(value.begin(), value.end(), magnitudes.begin(),
                 [](double x) { return std::abs(x); });
  // 1e-8 in units of the domain-sized sphere's curvature (1/L for H, 1/L^2 for K)
  const double length = std::max(net_size(s), 1e-300);
  const double floor =
      colour == CurvatureColour::gaussian ? 1e-8 / (length * length) : 1e-8 / length;
  const double scale = colour_scale(std::move(magnitudes), floor);
  write_file_atomically(path, [&](std::ostream& out) {
    out << "# bicubic B-spline surface " << s.size_u << " x " << s.size_v << ", coloured by "
        << (colour == CurvatureColour::gaussian ? "Gaussian" : "mean")
        << " curvature (blue < 0 < red, saturated at |" << scale << "|)\n";
    out << std::setprecision(10);
    for (std::size_t k = 0; k < points.size(); ++k) {
      const double t = 0.5 + 0.5 * value[k] / scale;
      const Rgb rgb = colormap_color(Colormap::diverging, t);
      const Vec3& f = points[k].f;
      out << "v " << f.x() << ' ' << f.y() << ' ' << f.z() << ' ' << rgb.r << ' ' << rgb.g << ' '
          << rgb.b << '\n';
    }
    for (const SurfacePoint& p : points) {
      Vec3 n = p.f_u.cross(p.f_v);
      n = n.norm() > 0.0 ? Vec3(n.normalized()) : Vec3(0.0, 0.0, 1.0);
      out << "vn " << n.x() << ' ' << n.y() << ' ' << n.z() << '\n';
    }
    for (int a = 0; a < resolution; ++a)
      for (int b = 0; b < resolution; ++b) {
        const int v00 = a * side + b + 1, v10 = v00 + side, v01 = v00 + 1, v11 = v10 + 1;
        out << "f " << v00 << "//" << v00 << ' ' << v10 << "//" << v10 << ' ' << v11 << "//" << v11
            << '\n';
        out << "f " << v00 << "//" << v00 << ' ' << v11 << "//" << v11 << ' ' << v01 << "//" << v01
            << '\n';
      }
  });
}

CurvatureStats curvature_stats(const BSplineSurface& s, int samples_per_direction) {
  spline_detail::check_surface(s, "curvature_stats");
  if (samples_per_direction < 2)
    throw InputError("curvature_stats: samples_per_direction " +
                     std::to_string(samples_per_direction) + " is below 2");
  const int last = samples_per_direction - 1;
  struct Row {
    double k_min = std::numeric_limits<double>::infinity(), k_max = -k_min, k_sum = 0.0;
    double h_min = k_min, h_max = -k_min, h_sum = 0.0;
    long count = 0;
  };
  const Degeneracy tiny = degeneracy_of(s);
  std::vector<Row> rows(static_cast<std::size_t>(samples_per_direction));
  tbb::parallel_for(0, samples_per_direction, [&](int a) {
    Row& row = rows[static_cast<std::size_t>(a)];
    const double u = grid_parameter(s.u_min(), s.u_max(), a, last);
    for (int b = 0; b <= last; ++b) {
      const Curvature c = curvature_at(
          evaluate_derivatives(s, u, grid_parameter(s.v_min(), s.v_max(), b, last)), tiny);
      if (!c.regular) continue;
      row.k_min = std::min(row.k_min, c.gaussian);
      row.k_max = std::max(row.k_max, c.gaussian);
      row.k_sum += c.gaussian;
      row.h_min = std::min(row.h_min, c.mean);
      row.h_max = std::max(row.h_max, c.mean);
      row.h_sum += c.mean;
      ++row.count;
    }
  });
  Row all;
  for (const Row& row : rows) {  // in row order: the sums do not depend on the scheduling
    all.k_min = std::min(all.k_min, row.k_min);
    all.k_max = std::max(all.k_max, row.k_max);
    all.k_sum += row.k_sum;
    all.h_min = std::min(all.h_min, row.h_min);
    all.h_max = std::max(all.h_max, row.h_max);
    all.h_sum += row.h_sum;
    all.count += row.count;
  }
  if (all.count == 0)
    throw InputError(
        "curvature_stats: the surface has no regular point (F_u x F_v = 0 "
        "everywhere); check the control points");
  const auto count = static_cast<double>(all.count);
  return {all.k_min, all.k_max, all.k_sum / count, all.h_min, all.h_max, all.h_sum / count};
}

}  // namespace mercator
