// Edge weights of the linear parameterizations (thesis 1.2.2-1.2.4, eq. 1.7, 1.10, 1.17) and
// Floater's mean value weights, one flat parallel loop over the vertices' one-rings.
#include <mercator/error.hpp>
#include <mercator/param/weights.hpp>

#include "core/parallel.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace mercator {
namespace {

constexpr double kLengthClamp = 1e-8;  // relative to the mean edge length
constexpr double kAreaClamp = 1e-10;   // |cross| relative to the longest edge squared

struct Geometry {
  const double* p;
  [[nodiscard]] Vec3 at(int v) const { return {p[3 * v], p[3 * v + 1], p[3 * v + 2]}; }
};

// |(pb - pa) x (pc - pa)| (twice the area) of the triangle with its ids sorted, or 0 when it is
// degenerate as in degenerate_triangle (same test, one pass).
double triangle_cross(const Geometry& g, int a, int b, int c, double min_length) {
  if (a > b) std::swap(a, b);
  if (b > c) std::swap(b, c);
  if (a > b) std::swap(a, b);
  const Vec3 pa = g.at(a), pb = g.at(b), pc = g.at(c);
  const double l0 = (pb - pa).norm(), l1 = (pc - pb).norm(), l2 = (pa - pc).norm();
  const double lmax = std::max({l0, l1, l2});
  if (std::min({l0, l1, l2}) <= min_length) return 0.0;
  const double cross = (pb - pa).cross(pc - pa).norm();
  return cross <= kAreaClamp * lmax * lmax ? 0.0 : cross;
}

// Zero area or a zero-length edge. Evaluated on the ids in sorted order, so every caller (any
// vertex of the triangle, or the face scan) gets the same answer.
bool degenerate_triangle(const Geometry& g, int a, int b, int c, double min_length) {
  return triangle_cross(g, a, b, c, min_length) == 0.0;
}

// (lo - r) . (hi - r) for the edge (v, w) seen from r; divided by triangle_cross it is the cot
// of the angle at r, with the ids in sorted order so that D_vw and D_wv are bit-identical.
double cot_dot(const Geometry& g, int v, int w, int r) {
  const int lo = std::min(v, w), hi = std::max(v, w);
  const Vec3 pr = g.at(r);
  return (g.at(lo) - pr).dot(g.at(hi) - pr);
}

//! The loops over one-rings and faces are bound by the scattered loads of neighbour positions
//! (a Loop-subdivided mesh numbers its vertices by edge, so a ring's vertices lie far apart in
//! memory); they prefetch the positions of an element this many ahead.
constexpr int kPrefetchAhead = 4;

void prefetch_ring(const double* p, const int* off, const int* adj, int v) {
  for (int k = off[v]; k < off[v + 1]; ++k) __builtin_prefetch(p + 3 * adj[k]);
}

void prefetch_triangle(const double* p, const int* t) {
  for (int c = 0; c < 3; ++c) __builtin_prefetch(p + 3 * t[c]);
}

}  // namespace

WeightRows compute_weights(const FlatMesh& mesh, Weights kind) {
  const int nv = mesh.num_vertices;
  if (static_cast<int>(mesh.adjacency_offsets.size()) != nv + 1 ||
      mesh.positions.size() != 3 * static_cast<std::size_t>(nv))
    throw InputError("compute_weights: the flat mesh arrays have inconsistent sizes");
  for (int v = 0; v < nv; ++v)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(mesh.positions[3 * v + c]))
        throw InputError("vertex " + std::to_string(v) +
                         " has a non-finite coordinate; repair the mesh first");

  const Geometry g{mesh.positions.data()};
  const int* off = mesh.adjacency_offsets.data();
  const int* adj = mesh.adjacency.data();
  const std::size_t nadj = mesh.adjacency.size();

  // Mean edge length: the scale of the clamps.
  const double length_sum =
      core_detail::sum_range(nv, [&](const tbb::blocked_range<int>& r, double acc) {
        for (int v = r.begin(); v < r.end(); ++v) {
          if (v + kPrefetchAhead < r.end()) prefetch_ring(g.p, off, adj, v + kPrefetchAhead);
          for (int k = off[v]; k < off[v + 1]; ++k) acc += (g.at(adj[k]) - g.at(v)).norm();
        }
        return acc;
      });
  const double mean_length = nadj > 0 ? length_sum / static_cast<double>(nadj) : 1.0;
  const double min_length = kLengthClamp * (mean_length > 0.0 ? mean_length : 1.0);

  WeightRows rows;
  rows.values.assign(nadj, 0.0);
  rows.symmetric = is_symmetric(kind);
  std::vector<std::uint8_t> fallback(nv, 0);
  std::atomic<bool> ring_saw_degenerate{false};  // a ring met a degenerate triangle
  double* out = rows.values.data();

  auto uniform_row = [&](int v) {
    const int n = off[v + 1] - off[v];
    for (int k = off[v]; k < off[v + 1]; ++k) out[k] = 1.0 / n;
    fallback[v] = 1;
  };

  core_detail::for_range(nv, [&](const tbb::blocked_range<int>& range) {
    std::vector<double> angle, delta, length, tau;
    std::vector<Vec2> q;
    std::vector<double> area;
    for (int v = range.begin(); v < range.end(); ++v) {
      if (v + kPrefetchAhead < range.end()) prefetch_ring(g.p, off, adj, v + kPrefetchAhead);
      const int b = off[v], n = off[v + 1] - b;
      if (n == 0) continue;
      const bool boundary = mesh.on_boundary[v] != 0;
      const Vec3 pv = g.at(v);
      // Triangle t_i = [v, w_i, w_{i+1}] exists for all i at an interior vertex and for
      // i < n - 1 at a boundary vertex (the ring starts after the boundary gap).
      auto has_triangle = [&](int i) { return !boundary || i < n - 1; };
      auto ring = [&](int i) { return adj[b + ((i % n) + n) % n]; };

      switch (kind) {
        case Weights::uniform:
        case Weights::centripetal:
        case Weights::chord: {  // eq. 1.7: D_vw = |v - w|^-p
          const double p = kind == Weights::uniform ? 0.0 : kind == Weights::chord ? 1.0 : 0.5;
          for (int i = 0; i < n; ++i) {
            const double len = std::max((g.at(ring(i)) - pv).norm(), min_length);
            out[b + i] = p == 0.0 ? 1.0 : p == 1.0 ? 1.0 / len : 1.0 / std::sqrt(len);
          }
          break;
        }
        case Weights::harmonic: {  // eq. 1.10: (cot alpha + cot beta) / 2, one term on the border
          // Per triangle t_i = [v, w_i, w_{i+1}]: |cross| in the sorted-id frame (so every vertex
          // of the triangle gets bit-identical cotangents), 0 if absent or degenerate.
          area.resize(n);
          for (int i = 0; i < n; ++i) {
            area[i] =
                has_triangle(i) ? triangle_cross(g, v, ring(i), ring(i + 1), min_length) : 0.0;
            if (has_triangle(i) && area[i] == 0.0) ring_saw_degenerate = true;
          }
          for (int i = 0; i < n; ++i) {
            const int w = ring(i);
            double d = 0.0;
            if (const double a = area[i > 0 ? i - 1 : n - 1]; a > 0.0)  // t_{i-1}
              d += 0.5 * cot_dot(g, v, w, ring(i - 1)) / a;
            if (area[i] > 0.0) d += 0.5 * cot_dot(g, v, w, ring(i + 1)) / area[i];
            out[b + i] = d;
          }
          break;
        }
        case Weights::mean_value: {  // Floater 2003: (tan(a_{i-1}/2) + tan(a_i/2)) / |v - w_i|
          length.resize(n);
          angle.resize(n);  // tan(a_i / 2) of triangle t_i, 0 where it does not exist
          bool degenerate = false;
          for (int i = 0; i < n; ++i) {
            length[i] = (g.at(ring(i)) - pv).norm();
            angle[i] = 0.0;
            if (!has_triangle(i)) continue;
            if (degenerate_triangle(g, v, ring(i), ring(i + 1), min_length)) {
              degenerate = ring_saw_degenerate = true;
              continue;
            }
            const Vec3 e0 = g.at(ring(i)) - pv, e1 = g.at(ring(i + 1)) - pv;
            // tan(a/2) = sin a / (1 + cos a) = |e0 x e1| / (|e0||e1| + e0.e1)
            angle[i] = e0.cross(e1).norm() / (e0.norm() * e1.norm() + e0.dot(e1));
          }
          double sum = 0.0;
          for (int i = 0; i < n && !degenerate; ++i) {
            const double prev = (i > 0 || !boundary) ? angle[(i + n - 1) % n] : 0.0;
            out[b + i] = (prev + angle[i]) / length[i];
            sum += out[b + i];
          }
          if (degenerate || !(sum > 0.0) || !std::isfinite(sum)) {
            uniform_row(v);
            break;
          }
          for (int i = 0; i < n; ++i) out[b + i] /= sum;
          break;
        }
        case Weights::shape_preserving: {  // eq. 1.17, Fig. 1.14
          if (boundary) break;
          length.resize(n);
          angle.resize(n);
          delta.resize(n + 1);
          q.resize(n);
          tau.assign(n, 0.0);
          bool degenerate = false;
          double total = 0.0;
          for (int i = 0; i < n; ++i) {
            const Vec3 e0 = g.at(ring(i)) - pv, e1 = g.at(ring(i + 1)) - pv;
            length[i] = e0.norm();
            if (degenerate_triangle(g, v, ring(i), ring(i + 1), min_length)) degenerate = true;
            angle[i] = std::atan2(e0.cross(e1).norm(), e0.dot(e1));
            total += angle[i];
          }
          if (degenerate || !(total > 0.0)) {
            uniform_row(v);
            break;
          }
          // Exponential map: lengths kept, angles scaled by rho = 2 pi / sum (Fig. 1.14 b).
          const double rho = 2.0 * std::numbers::pi / total;
          delta[0] = 0.0;
          for (int i = 0; i < n; ++i) {
            delta[i + 1] = delta[i] + rho * angle[i];
            q[i] = length[i] * Vec2(std::cos(delta[i]), std::sin(delta[i]));
          }
          delta[n] = 2.0 * std::numbers::pi;
          auto cross2 = [](const Vec2& x, const Vec2& y) { return x.x() * y.y() - x.y() * y.x(); };
          // For each q_i the sector [q_j, q_j+1] hit by the ray opposite q_i holds the centre
          // (Fig. 1.14 c); average the barycentric coordinates of p = 0 over these triangles.
          for (int i = 0; i < n && !degenerate; ++i) {
            double theta = delta[i] + std::numbers::pi;
            if (theta >= 2.0 * std::numbers::pi) theta -= 2.0 * std::numbers::pi;
            int j = 0;
            while (j < n - 1 && !(theta < delta[j + 1])) ++j;
            const int j1 = (j + 1) % n;
            if (j == i || j1 == i) {  // a scaled angle of pi or more: the ring is degenerate
              degenerate = true;
              break;
            }
            const Vec2 &a = q[i], &bq = q[j], &c = q[j1];
            const double sector = cross2(bq - a, c - a);  // twice the area of [q_i, q_j, q_j1]
            if (!(sector > 0.0)) {
              degenerate = true;
              break;
            }
            tau[i] += cross2(bq, c) / sector;
            tau[j] += cross2(c, a) / sector;
            tau[j1] += cross2(a, bq) / sector;
          }
          if (degenerate) {
            uniform_row(v);
            break;
          }
          for (int i = 0; i < n; ++i) out[b + i] = tau[i] / n;
          break;
        }
      }
    }
  });

  // Reports: degenerate faces (all of them) and fallback rows. The harmonic and mean value rings
  // test every triangle at each of its vertices with the same test, so the face scan runs for
  // them only when a ring saw a degenerate one.
  const bool rings_tested_every_face = kind == Weights::harmonic || kind == Weights::mean_value;
  std::vector<std::uint8_t> degenerate(mesh.num_faces, 0);
  core_detail::for_range(rings_tested_every_face && !ring_saw_degenerate ? 0 : mesh.num_faces,
                         [&](const tbb::blocked_range<int>& range) {
                           const int* t = mesh.triangles.data();
                           for (int f = range.begin(); f < range.end(); ++f) {
                             if (f + 2 * kPrefetchAhead < range.end())
                               prefetch_triangle(g.p, t + 3 * (f + 2 * kPrefetchAhead));
                             degenerate[f] = degenerate_triangle(g, t[3 * f], t[3 * f + 1],
                                                                 t[3 * f + 2], min_length);
                           }
                         });
  for (int f = 0; f < mesh.num_faces; ++f)
    if (degenerate[f]) rows.degenerate_faces.push_back(f);
  for (int v = 0; v < nv; ++v)
    if (fallback[v]) rows.fallback_vertices.push_back(v);

  auto list = [](const std::vector<int>& ids) {
    std::string s;
    for (std::size_t i = 0; i < ids.size() && i < 10; ++i)
      s += (i ? ", " : "") + std::to_string(ids[i]);
    if (ids.size() > 10) s += ", ...";
    return s;
  };
  if (!rows.degenerate_faces.empty()) {
    std::string what;
    switch (kind) {
      case Weights::harmonic:
        what = "they contribute nothing to the cotangent weights";
        break;
      case Weights::uniform:
        what = "uniform weights do not depend on them";
        break;
      case Weights::centripetal:
      case Weights::chord:
        what = "edge lengths were clamped to " + std::to_string(min_length);
        break;
      default:
        what = "the one-rings around them use uniform weights";
        break;
    }
    rows.warnings.push_back(std::to_string(rows.degenerate_faces.size()) +
                            " degenerate faces (zero area or a zero-length edge): " +
                            list(rows.degenerate_faces) + "; " + what);
  }
  if (!rows.fallback_vertices.empty())
    rows.warnings.push_back(std::to_string(rows.fallback_vertices.size()) +
                            " vertices with a degenerate one-ring use uniform weights: " +
                            list(rows.fallback_vertices));
  return rows;
}

}  // namespace mercator
