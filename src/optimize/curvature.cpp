// Discrete Gaussian and absolute mean curvature with Voronoi areas (thesis 2.3.1).
#include <mercator/optimize/curvature.hpp>

#include "optimize/detail/halfedge_arrays.hpp"

#include <numbers>

namespace mercator {

double DiscreteCurvatures::gauss_density(int v) const {
  return voronoi_area[v] > 0.0 ? gauss[v] / voronoi_area[v] : 0.0;
}

double DiscreteCurvatures::mean_abs_density(int v) const {
  return voronoi_area[v] > 0.0 ? mean_abs[v] / voronoi_area[v] : 0.0;
}

std::array<double, 3> voronoi_corner_areas(const Vec3& p0, const Vec3& p1, const Vec3& p2) {
  return optimize_detail::measure_triangle(p0, p1, p2).voronoi;
}

namespace optimize_detail {

DiscreteCurvatures curvatures_of(const HalfedgeArrays& m, bool mean_only) {
  const auto n = static_cast<std::size_t>(m.num_vertices);
  DiscreteCurvatures c;
  c.gauss.assign(n, 0.0);
  c.mean_abs.assign(n, 0.0);
  c.voronoi_area.assign(n, 0.0);
  c.on_boundary.assign(n, 1);
  std::vector<double> angle_sum(n, 0.0);
  std::vector<std::uint8_t> has_face(n, 0), has_border(n, 0);
  std::vector<Vec3> normal(m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) {
    const int* t = &m.tri[3 * f];
    const Vec3 p0 = m.point(t[0]), p1 = m.point(t[1]), p2 = m.point(t[2]);
    for (int k = 0; k < 3; ++k) has_face[t[k]] = 1;
    if (mean_only) {  // the same normal as measure_triangle's
      normal[f] = measure_normal(p0, p1, p2).normal;
      continue;
    }
    const TriangleMeasures tm = measure_triangle(p0, p1, p2);
    normal[f] = tm.normal;
    for (int k = 0; k < 3; ++k) {
      angle_sum[t[k]] += tm.angle[k];
      c.voronoi_area[t[k]] += tm.voronoi[k];
    }
  }
  for (int h = 0; h < static_cast<int>(m.tri.size()); ++h) {
    const int a = m.tri[h], b = m.tri[next_half(h)], g = m.opp[h];
    if (g < 0) {
      has_border[a] = has_border[b] = 1;
    } else if (h < g) {  // thesis eq. 2.1: 1/4 ||e|| |β| to each end of an interior edge
      const double t =
          0.25 * (m.point(b) - m.point(a)).norm() * dihedral_angle(normal[h / 3], normal[g / 3]);
      c.mean_abs[a] += t;
      c.mean_abs[b] += t;
    }
  }
  for (std::size_t v = 0; v < n; ++v) {
    if (!has_face[v]) continue;  // isolated: K̄ = 0
    c.on_boundary[v] = has_border[v];
    if (!mean_only)
      c.gauss[v] = (has_border[v] ? std::numbers::pi : 2.0 * std::numbers::pi) - angle_sum[v];
  }
  return c;
}

}  // namespace optimize_detail

DiscreteCurvatures discrete_curvatures(const std::vector<double>& positions,
                                       const std::vector<int>& triangles) {
  return optimize_detail::curvatures_of(
      optimize_detail::halfedges_from_triangles(positions, triangles));
}

DiscreteCurvatures discrete_curvatures(const SurfaceMesh& mesh) {
  return optimize_detail::curvatures_of(optimize_detail::halfedges_from_mesh(mesh));
}

}  // namespace mercator
