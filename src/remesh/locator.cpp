// Point location for lifting remesh vertices with phi (thesis 3.2.2).
#include "remesh/detail/locator.hpp"

#include "core/orientation.hpp"

#include <CGAL/enum.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace mercator::remesh_detail {
namespace {

// Orientation of (a, b, c): the filtered determinant, else CGAL's exact predicate
// (core/orientation.hpp).
CGAL::Orientation orientation(const Vec2& a, const Vec2& b, const Vec2& c) {
  return static_cast<CGAL::Orientation>(core_detail::orientation_sign(a, b, c));
}

// Walk steps before locate(p, hint) falls back to the grid.
constexpr int kMaxWalk = 64;

// Closest point of segment ab to p as the parameter s in [0, 1].
double segment_parameter(const Vec2& a, const Vec2& b, const Vec2& p) {
  const Vec2 d = b - a;
  const double len2 = d.squaredNorm();
  return len2 > 0.0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
}

}  // namespace

std::array<double, 3> barycentric(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& p) {
  const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
  if (det == 0.0) return {1.0, 0.0, 0.0};
  const double l1 = ((p.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (p.y() - a.y())) / det;
  const double l2 = ((b.x() - a.x()) * (p.y() - a.y()) - (p.x() - a.x()) * (b.y() - a.y())) / det;
  return {1.0 - l1 - l2, l1, l2};
}

TriangleLocator::TriangleLocator(std::span<const Vec2> uv, std::span<const int> triangles)
    : uv_(uv), triangles_(triangles) {
  const int nt = static_cast<int>(triangles.size() / 3);
  Vec2 lo = Vec2::Constant(std::numeric_limits<double>::max()), hi = -lo;
  for (int k : triangles) {
    lo = lo.cwiseMin(uv[k]);
    hi = hi.cwiseMax(uv[k]);
  }
  if (nt == 0) return;
  const Vec2 size = (hi - lo).cwiseMax(1e-300);
  // About one triangle per cell.
  const double cell = std::sqrt(size.x() * size.y() / std::max(1, nt));
  inv_cell_ = cell > 0.0 ? 1.0 / cell : 1.0;
  min_ = lo;
  nx_ = std::clamp(static_cast<int>(size.x() * inv_cell_) + 1, 1, 4096);
  ny_ = std::clamp(static_cast<int>(size.y() * inv_cell_) + 1, 1, 4096);
  std::vector<int> count(std::size_t(nx_) * ny_ + 1, 0);
  auto for_cells = [&](int t, auto&& f) {
    Vec2 tlo = uv[triangles[3 * t]], thi = tlo;
    for (int k = 1; k < 3; ++k) {
      tlo = tlo.cwiseMin(uv[triangles[3 * t + k]]);
      thi = thi.cwiseMax(uv[triangles[3 * t + k]]);
    }
    const auto a = cell_of(tlo), b = cell_of(thi);
    for (int y = a[1]; y <= b[1]; ++y)
      for (int x = a[0]; x <= b[0]; ++x) f(y * nx_ + x);
  };
  for (int t = 0; t < nt; ++t) for_cells(t, [&](int c) { ++count[c + 1]; });
  for (std::size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
  cell_offsets_ = count;
  cell_triangles_.resize(count.back());
  for (int t = 0; t < nt; ++t) for_cells(t, [&](int c) { cell_triangles_[count[c]++] = t; });
  link_neighbours();
}

// neighbour_[3 t + e]: the triangle across edge e of t (corner e to e + 1), sharing the two
// vertex ids the other way round; -1 on the boundary.
void TriangleLocator::link_neighbours() {
  const std::size_t corners = triangles_.size();
  std::vector<std::pair<std::uint64_t, int>> edges(corners);  // (from << 32 | to, corner)
  const auto key = [](int a, int b) {
    return std::uint64_t(std::uint32_t(a)) << 32 | std::uint32_t(b);
  };
  for (std::size_t c = 0; c < corners; ++c) {
    const std::size_t t = c / 3 * 3;
    edges[c] = {key(triangles_[c], triangles_[t + (c + 1) % 3]), static_cast<int>(c)};
  }
  std::sort(edges.begin(), edges.end());
  neighbour_.assign(corners, -1);
  for (std::size_t c = 0; c < corners; ++c) {
    const std::size_t t = c / 3 * 3;
    const std::uint64_t twin = key(triangles_[t + (c + 1) % 3], triangles_[c]);
    const auto it = std::lower_bound(edges.begin(), edges.end(), std::make_pair(twin, -1));
    if (it != edges.end() && it->first == twin) neighbour_[c] = it->second / 3;
  }
}

std::array<int, 2> TriangleLocator::cell_of(const Vec2& p) const {
  const int x = static_cast<int>(std::floor((p.x() - min_.x()) * inv_cell_));
  const int y = static_cast<int>(std::floor((p.y() - min_.y()) * inv_cell_));
  return {std::clamp(x, 0, nx_ - 1), std::clamp(y, 0, ny_ - 1)};
}

bool TriangleLocator::contains(int t, const Vec2& p) const {
  const Vec2& a = uv_[triangles_[3 * t]];
  const Vec2& b = uv_[triangles_[3 * t + 1]];
  const Vec2& c = uv_[triangles_[3 * t + 2]];
  return orientation(a, b, p) != CGAL::RIGHT_TURN && orientation(b, c, p) != CGAL::RIGHT_TURN &&
         orientation(c, a, p) != CGAL::RIGHT_TURN && orientation(a, b, c) == CGAL::LEFT_TURN;
}

Location TriangleLocator::locate(const Vec2& p) const {
  if (cell_offsets_.empty()) return {};
  const auto c = cell_of(p);
  const int cell = c[1] * nx_ + c[0];
  for (int k = cell_offsets_[cell]; k < cell_offsets_[cell + 1]; ++k) {
    const int t = cell_triangles_[k];
    if (contains(t, p)) return inside(t, p);
  }
  return nearest(p);
}

// From the hint, step across an edge that has p on its right until a triangle contains p (a
// visibility walk, bounded by kMaxWalk steps); the grid where the walk leaves the domain.
Location TriangleLocator::locate(const Vec2& p, int hint) const {
  if (hint < 0 || hint >= static_cast<int>(triangles_.size() / 3)) return locate(p);
  int t = hint;
  for (int step = 0; step < kMaxWalk; ++step) {
    const int* v = &triangles_[3 * t];
    if (orientation(uv_[v[0]], uv_[v[1]], uv_[v[2]]) != CGAL::LEFT_TURN) break;
    int across = -2;  // -2: p is inside t
    for (int k = 0; k < 3 && across == -2; ++k) {
      const int e = (k + step) % 3;  // rotate the first edge tried so that the walk cannot cycle
      if (orientation(uv_[v[e]], uv_[v[(e + 1) % 3]], p) == CGAL::RIGHT_TURN)
        across = neighbour_[3 * t + e];
    }
    if (across == -2) return inside(t, p);
    if (across < 0) break;
    t = across;
  }
  return locate(p);
}

Location TriangleLocator::inside(int t, const Vec2& p) const {
  Location loc{t,
               barycentric(uv_[triangles_[3 * t]], uv_[triangles_[3 * t + 1]],
                           uv_[triangles_[3 * t + 2]], p),
               true};
  double sum = 0.0;
  for (double& b : loc.bary) sum += (b = std::max(b, 0.0));
  for (double& b : loc.bary) b /= sum;
  return loc;
}

// The triangle whose closest point to p is nearest, searched in growing rings of cells.
Location TriangleLocator::nearest(const Vec2& p) const {
  const auto c = cell_of(p);
  Location best;
  best.inside = false;
  double best_d2 = std::numeric_limits<double>::infinity();
  const int max_ring = std::max(nx_, ny_);
  for (int ring = 0; ring <= max_ring; ++ring) {
    for (int y = c[1] - ring; y <= c[1] + ring; ++y) {
      for (int x = c[0] - ring; x <= c[0] + ring; ++x) {
        if (x < 0 || y < 0 || x >= nx_ || y >= ny_) continue;
        if (std::max(std::abs(x - c[0]), std::abs(y - c[1])) != ring) continue;
        const int cell = y * nx_ + x;
        for (int k = cell_offsets_[cell]; k < cell_offsets_[cell + 1]; ++k) {
          const int t = cell_triangles_[k];
          const int* v = &triangles_[3 * t];
          for (int e = 0; e < 3; ++e) {
            const Vec2& a = uv_[v[e]];
            const Vec2& b = uv_[v[(e + 1) % 3]];
            const double s = segment_parameter(a, b, p);
            const double d2 = (a + s * (b - a) - p).squaredNorm();
            if (d2 < best_d2) {
              best_d2 = d2;
              best.face = t;
              best.bary = {0.0, 0.0, 0.0};
              best.bary[e] = 1.0 - s;
              best.bary[(e + 1) % 3] = s;
            }
          }
        }
      }
    }
    // Cells of ring r + 1 are at least r cell widths away.
    if (best.face >= 0 && std::sqrt(best_d2) * inv_cell_ < ring) break;
  }
  return best;
}

Vec3 interpolate(const Location& loc, std::span<const int> triangles,
                 std::span<const Vec3> values) {
  const int* v = &triangles[3 * loc.face];
  return loc.bary[0] * values[v[0]] + loc.bary[1] * values[v[1]] + loc.bary[2] * values[v[2]];
}

}  // namespace mercator::remesh_detail
