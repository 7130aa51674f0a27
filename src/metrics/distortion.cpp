// Distortion metrics of a parameterization (thesis 1.2.3 and 1.3.1; Sander et al. 2001).
#include <mercator/metrics/distortion.hpp>

#include <mercator/core/flat_mesh.hpp>
#include <mercator/error.hpp>

#include "metrics/detail/mesh_arrays.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace mercator {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Exact sign of the uv triangle's orientation (CGAL's filtered predicate).
bool uv_positive(const Vec2& u0, const Vec2& u1, const Vec2& u2) {
  using P2 = Kernel::Point_2;
  return CGAL::orientation(P2(u0.x(), u0.y()), P2(u1.x(), u1.y()), P2(u2.x(), u2.y())) ==
         CGAL::LEFT_TURN;
}

// Sums over one block of faces; blocks are fixed, so the total does not depend on threads.
struct Partial {
  double area_3d = 0.0;       // sum_V A
  double area_uv = 0.0;       // sum_V a
  double mips = 0.0;          // sum_V E_2
  double dirichlet = 0.0;     // sum over non-degenerate faces of A f / 2
  double angle = 0.0;         // sum_V A E_2 / 2
  double inv_sigma2 = 0.0;    // sum_V A (1/s1^2 + 1/s2^2) / 2
  double area_sq_over = 0.0;  // sum_V A^2 / a
  double max_inv_s2 = 0.0;    // max_V 1/s2
  std::size_t valid = 0;
  std::size_t degenerate = 0;
  std::vector<int> flipped;
};

}  // namespace

double TriangleDistortion::mips() const {
  if (!(area_3d > 0.0) || !(area_uv > 0.0)) return kInf;
  // E_2 = ||J||_F^2 / det J with det J = a / A (proof of Prop. 1.5).
  return frobenius2 * area_3d / area_uv;
}

TriangleDistortion triangle_distortion(const Vec3& p0, const Vec3& p1, const Vec3& p2,
                                       const Vec2& u0, const Vec2& u1, const Vec2& u2) {
  TriangleDistortion t;
  const Vec3 e1 = p1 - p0, e2 = p2 - p0;
  const Vec2 d1 = u1 - u0, d2 = u2 - u0;
  t.area_uv = 0.5 * (d1.x() * d2.y() - d1.y() * d2.x());
  const double twice_area = e1.cross(e2).norm();
  t.area_3d = 0.5 * twice_area;
  const double len1 = e1.norm();
  if (!(twice_area > 0.0) || !(len1 > 0.0)) return t;
  // The 3D triangle in the orthonormal frame (e1 / |e1|, in-plane normal of e1): corners
  // (0, 0), (x1, 0), (x2, y2) with y2 > 0 (thesis 1.3.1). J = [d1 d2] X^-1.
  const double x1 = len1, x2 = e1.dot(e2) / len1, y2 = twice_area / len1;
  const Vec2 col0 = d1 / x1;
  const Vec2 col1 = (d2 - d1 * (x2 / x1)) / y2;
  const double a = col0.x(), b = col1.x(), c = col0.y(), d = col1.y();
  t.frobenius2 = a * a + b * b + c * c + d * d;
  // s1 = q + r, |s2| = |q - r| with q, r from sums of squares (no cancellation); s1 s2 = |det|.
  const double q = 0.5 * std::hypot(a + d, c - b), r = 0.5 * std::hypot(a - d, c + b);
  t.sigma_max = q + r;
  const double det = std::abs(t.area_uv) / t.area_3d;
  const double s2 = t.sigma_max > 0.0 ? det / t.sigma_max : 0.0;
  t.sigma_min = t.area_uv > 0.0 ? s2 : -s2;
  return t;
}

DistortionMetrics measure_distortion(const SurfaceMesh& mesh, const std::vector<Vec2>& uv,
                                     const DistortionOptions& options) {
  metrics_detail::check_uv(mesh, uv);
  const FlatMesh flat = flatten(mesh);
  const int num_faces = flat.num_faces;
  const int* tri = flat.triangles.data();

  DistortionMetrics m;
  if (options.per_face) {
    m.per_face_mips.resize(num_faces);
    m.per_face_area_ratio.resize(num_faces);
    m.per_face_sigma_max.resize(num_faces);
    m.per_face_sigma_min.resize(num_faces);
  }

  constexpr int kBlock = 8192;
  const int num_blocks = (num_faces + kBlock - 1) / kBlock;
  std::vector<Partial> partials(num_blocks);
  tbb::parallel_for(0, num_blocks, [&](int b) {
    Partial& s = partials[b];
    const int end = std::min(num_faces, (b + 1) * kBlock);
    for (int f = b * kBlock; f < end; ++f) {
      const int i0 = tri[3 * f], i1 = tri[3 * f + 1], i2 = tri[3 * f + 2];
      const Vec2 &u0 = uv[i0], &u1 = uv[i1], &u2 = uv[i2];
      const TriangleDistortion t =
          triangle_distortion(flat.position(i0), flat.position(i1), flat.position(i2), u0, u1, u2);
      const bool flipped = !(t.area_uv > 0.0) || !uv_positive(u0, u1, u2);
      if (flipped) s.flipped.push_back(f);
      const bool degenerate = !(t.area_3d > 0.0);
      if (options.per_face) {
        m.per_face_sigma_max[f] = degenerate ? kNaN : t.sigma_max;
        m.per_face_sigma_min[f] =
            degenerate ? kNaN : (flipped ? -std::abs(t.sigma_min) : t.sigma_min);
        m.per_face_mips[f] = degenerate ? kNaN : (flipped ? kInf : t.mips());
        // r_t / c^2 = a / A for now; scaled by c^2 once the totals are known.
        m.per_face_area_ratio[f] = degenerate ? kNaN : t.area_uv / t.area_3d;
      }
      if (degenerate) {
        ++s.degenerate;
        continue;
      }
      s.dirichlet += 0.5 * t.area_3d * t.frobenius2;  // eq. 1.8 on one face (Lemma 1.1)
      if (flipped) continue;
      const double e2 = t.mips();
      const double s2 = t.sigma_min;
      ++s.valid;
      s.area_3d += t.area_3d;
      s.area_uv += t.area_uv;
      s.mips += e2;
      s.angle += 0.5 * t.area_3d * e2;
      // 1/s1^2 + 1/s2^2 = (s1^2 + s2^2) / (s1 s2)^2.
      const double det = t.area_uv / t.area_3d;
      s.inv_sigma2 += 0.5 * t.area_3d * t.frobenius2 / (det * det);
      s.area_sq_over += t.area_3d * t.area_3d / t.area_uv;
      s.max_inv_s2 = std::max(s.max_inv_s2, 1.0 / s2);
    }
  });

  Partial total;
  for (Partial& s : partials) {
    total.area_3d += s.area_3d;
    total.area_uv += s.area_uv;
    total.mips += s.mips;
    total.dirichlet += s.dirichlet;
    total.angle += s.angle;
    total.inv_sigma2 += s.inv_sigma2;
    total.area_sq_over += s.area_sq_over;
    total.max_inv_s2 = std::max(total.max_inv_s2, s.max_inv_s2);
    total.valid += s.valid;
    total.degenerate += s.degenerate;
    m.flipped_faces.insert(m.flipped_faces.end(), s.flipped.begin(), s.flipped.end());
  }
  m.flipped_triangles = m.flipped_faces.size();
  m.degenerate_faces = total.degenerate;
  m.faces = std::size_t(num_faces);
  m.valid_faces = total.valid;
  m.mips_energy = total.mips;
  m.dirichlet_energy = total.dirichlet;

  if (total.valid > 0) {
    const double c2 = total.area_3d / total.area_uv;  // uv scaled by c has the 3D area
    const double c = std::sqrt(c2);
    m.mips_energy_per_face = total.mips / double(total.valid);
    m.angle_distortion = total.angle / total.area_3d;
    // Gamma = 1/(c s2), gamma = 1/(c s1): the factor 1/c^2 comes out of the sum.
    m.stretch_l2 = std::sqrt(total.inv_sigma2 / total.area_3d) / c;
    m.stretch_linf = total.max_inv_s2 / c;
    // sum A (r + 1/r)/2 with r = c^2 a/A: (c^2 sum a + sum A^2/a / c^2) / 2.
    m.area_distortion = 0.5 * (c2 * total.area_uv + total.area_sq_over / c2) / total.area_3d;
    if (options.per_face) {
      tbb::parallel_for(0, num_faces, [&](int f) { m.per_face_area_ratio[f] *= c2; });
    }
  } else {
    m.mips_energy_per_face = m.angle_distortion = m.area_distortion = kInf;
    m.stretch_l2 = m.stretch_linf = kInf;  // per_face_area_ratio stays a / A (no scale)
  }

  if (options.check_boundary) {
    const UvBoundaryCheck b = check_uv_boundary(mesh, uv);
    m.boundary_simple = b.simple;
    m.boundary_winding_ok = b.winding_ok;
    m.boundary_crossing = b.crossing;
  }
  m.bijective = m.flipped_triangles == 0 && m.boundary_simple && m.boundary_winding_ok;
  return m;
}

}  // namespace mercator
