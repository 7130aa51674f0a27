// Packing of unwrap(): all charts at one texel density, each turned to its minimum-area bounding
// box (four quarter turns tried), placed largest first by bottom-left fill of their rasterized
// footprints (per texel column the span of texels within half the padding of the chart) into
// the free texels, holes under earlier charts included, so that charts nest by shape.
#include "unwrap/detail/unwrap_detail.hpp"

#include <mercator/error.hpp>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>

namespace mercator::unwrap_detail {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

std::vector<Vec2> convex_hull(std::vector<Vec2> p) {  // Andrew's monotone chain
  std::sort(p.begin(), p.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p;
  auto cross = [](const Vec2& o, const Vec2& a, const Vec2& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Vec2> hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  hull.resize(k - 1);
  return hull;
}

namespace {

//! Angle that turns the hull's minimum-area bounding box axis-aligned (rotating calipers: the
//! box has a side on a hull edge), wider than tall.
double min_area_box_angle(const std::vector<Vec2>& hull) {
  double best_area = std::numeric_limits<double>::infinity(), best = 0.0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Vec2 e = hull[(i + 1) % hull.size()] - hull[i];
    if (e.norm() == 0.0) continue;
    const double angle = -std::atan2(e.y(), e.x());
    const double c = std::cos(angle), s = std::sin(angle);
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (const Vec2& p : hull) {
      const double x = c * p.x() - s * p.y(), y = s * p.x() + c * p.y();
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
    const double area = (x1 - x0) * (y1 - y0);
    if (area < best_area * (1 - 1e-12)) {
      best_area = area;
      best = (x1 - x0) >= (y1 - y0) ? angle : angle + kPi / 2;
    }
  }
  return best;
}

double point_triangle_distance(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  auto cross = [](const Vec2& u, const Vec2& v) { return u.x() * v.y() - u.y() * v.x(); };
  const double d1 = cross(b - a, p - a), d2 = cross(c - b, p - b), d3 = cross(a - c, p - c);
  const bool neg = d1 < 0 || d2 < 0 || d3<0, pos = d1> 0 || d2 > 0 || d3 > 0;
  if (!(neg && pos)) return 0.0;
  auto segment = [&](const Vec2& u, const Vec2& v) {
    const Vec2 e = v - u;
    const double len2 = e.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - u).dot(e) / len2, 0.0, 1.0) : 0.0;
    return (p - (u + t * e)).norm();
  };
  return std::min({segment(a, b), segment(b, c), segment(c, a)});
}

//! A chart turned and scaled to texel units, its footprint's column profile and grid origin.
struct Footprint {
  int width = 0, height = 0;
  Vec2 origin = Vec2::Zero();    //!< texel coordinates of cell (0, 0)'s corner (integers)
  std::vector<int> bottom, top;  //!< per column: lowest and highest occupied cell
  double angle = 0.0;
};

Footprint rasterize(const FlatChart& chart, double scale, double angle, double dilation) {
  Footprint fp;
  fp.angle = angle;
  const double c = std::cos(angle) * scale, s = std::sin(angle) * scale;
  std::vector<std::array<Vec2, 3>> tri(chart.uv.size());
  Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
  for (std::size_t i = 0; i < tri.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const Vec2& p = chart.uv[i][k];
      tri[i][k] = Vec2(c * p.x() - s * p.y(), s * p.x() + c * p.y());
      lo = lo.cwiseMin(tri[i][k]);
      hi = hi.cwiseMax(tri[i][k]);
    }
  const double reach = dilation + std::sqrt(0.5);  // a cell within `dilation` of the chart
  fp.origin = Vec2(std::floor(lo.x() - reach), std::floor(lo.y() - reach));
  fp.width = static_cast<int>(std::ceil(hi.x() + reach) - fp.origin.x());
  fp.height = static_cast<int>(std::ceil(hi.y() + reach) - fp.origin.y());
  fp.bottom.assign(fp.width, std::numeric_limits<int>::max());
  fp.top.assign(fp.width, -1);
  for (const auto& t : tri) {
    const Vec2 tlo = t[0].cwiseMin(t[1]).cwiseMin(t[2]) - fp.origin;
    const Vec2 thi = t[0].cwiseMax(t[1]).cwiseMax(t[2]) - fp.origin;
    const int i0 = std::max(0, static_cast<int>(std::floor(tlo.x() - reach)));
    const int i1 = std::min(fp.width - 1, static_cast<int>(std::ceil(thi.x() + reach)));
    const int j0 = std::max(0, static_cast<int>(std::floor(tlo.y() - reach)));
    const int j1 = std::min(fp.height - 1, static_cast<int>(std::ceil(thi.y() + reach)));
    for (int i = i0; i <= i1; ++i) {
      // Only the lowest and highest covered cell of each column matter for the skyline.
      for (int j = j0; j <= std::min(j1, fp.bottom[i] - 1); ++j)
        if (point_triangle_distance(fp.origin + Vec2(i + 0.5, j + 0.5), t[0], t[1], t[2]) <=
            reach) {
          fp.bottom[i] = j;
          break;
        }
      for (int j = j1; j >= std::max(j0, fp.top[i] + 1); --j)
        if (point_triangle_distance(fp.origin + Vec2(i + 0.5, j + 0.5), t[0], t[1], t[2]) <=
            reach) {
          fp.top[i] = j;
          break;
        }
    }
  }
  return fp;
}

struct Placement {
  int x = -1, y = -1;
  long top = std::numeric_limits<long>::max();
};

//! Occupied cells of the texture: one bit per cell, column by column.
class Occupancy {
 public:
  Occupancy(int width, int height)
      : width_(width),
        words_((height + 64) / 64),
        bits_(std::size_t(width) * words_, 0),
        first_free_(width, 0) {}
  [[nodiscard]] int width() const { return width_; }
  //! The lowest free cell of column x.
  [[nodiscard]] int first_free(int x) const { return first_free_[x]; }
  //! The last cell of the first occupied run that meets [lo, hi] in column x, or -1.
  [[nodiscard]] int conflict(int x, int lo, int hi) const {
    const std::uint64_t* col = &bits_[std::size_t(x) * words_];
    for (int w = lo >> 6; w <= (hi >> 6); ++w) {
      std::uint64_t word = col[w];
      if (w == (lo >> 6)) word &= ~std::uint64_t(0) << (lo & 63);
      if (w == (hi >> 6) && (hi & 63) != 63) word &= (std::uint64_t(1) << ((hi & 63) + 1)) - 1;
      if (word == 0) continue;
      const int first = w * 64 + std::countr_zero(word);
      // The run goes on to the next free cell.
      int v = first >> 6;
      std::uint64_t free = ~col[v] & (~std::uint64_t(0) << (first & 63));
      while (free == 0 && ++v < words_) free = ~col[v];
      return free == 0 ? words_ * 64 - 1 : v * 64 + std::countr_zero(free) - 1;
    }
    return -1;
  }
  void fill(int x, int lo, int hi) {
    std::uint64_t* col = &bits_[std::size_t(x) * words_];
    for (int c = lo; c <= hi; ++c) col[c >> 6] |= std::uint64_t(1) << (c & 63);
    if (lo <= first_free_[x]) {
      const int end = conflict(x, first_free_[x], first_free_[x]);
      if (end >= 0) first_free_[x] = end + 1;
    }
  }

 private:
  int width_;
  int words_;
  std::vector<std::uint64_t> bits_;
  std::vector<int> first_free_;
};

//! Bottom-left fill: for every column offset the lowest height where the footprint's column
//! spans meet no occupied cell (holes under earlier charts included); the lowest top wins.
Placement place_lowest(const Occupancy& occupied, const Footprint& fp, int height) {
  Placement best;
  int fp_top = 0;
  for (int i = 0; i < fp.width; ++i) fp_top = std::max(fp_top, fp.top[i]);
  const int last_x = occupied.width() - fp.width;
  auto try_at = [&](int x) {
    int y = 0;  // column x + i needs y + bottom[i] at or above its lowest free cell
    for (int i = 0; i < fp.width; ++i)
      if (fp.top[i] >= 0) y = std::max(y, occupied.first_free(x + i) - fp.bottom[i]);
    bool moved = true;
    auto hopeless = [&] {
      const long top = static_cast<long>(y) + fp_top + 1;
      return top > height || top > best.top;
    };
    while (moved && !hopeless()) {
      moved = false;
      for (int i = 0; i < fp.width; ++i) {
        if (fp.top[i] < 0) continue;
        const int end = occupied.conflict(x + i, y + fp.bottom[i], y + fp.top[i]);
        if (end >= 0) {
          y = end + 1 - fp.bottom[i];
          moved = true;
          if (hopeless()) break;
        }
      }
    }
    const long top = static_cast<long>(y) + fp_top + 1;
    if (!moved && top <= height && (top < best.top || (top == best.top && x < best.x)))
      best = {x, y, top};
  };
  // A coarse pass finds a low top early, so that the full pass stops climbing sooner.
  constexpr int kStride = 8;
  for (int x = 0; x <= last_x; x += kStride) try_at(x);
  for (int x = 0; x <= last_x; ++x)
    if (x % kStride != 0) try_at(x);
  return best;
}

struct Packed {
  bool fits = false;
  std::vector<Footprint> footprints;
  std::vector<Placement> placements;
};

Packed try_pack(const std::vector<FlatChart>& charts, const std::vector<int>& order,
                const std::vector<double>& box_angle, double scale, int usable, double dilation) {
  Packed packed;
  packed.footprints.resize(charts.size());
  packed.placements.resize(charts.size());
  Occupancy occupied(usable, usable);
  for (int c : order) {
    std::array<Footprint, 4> turned;
    std::array<Placement, 4> placed;
    tbb::parallel_for(0, 4, [&](int turn) {
      turned[turn] = rasterize(charts[c], scale, box_angle[c] + turn * kPi / 2, dilation);
      if (turned[turn].width <= usable && turned[turn].height <= usable)
        placed[turn] = place_lowest(occupied, turned[turn], usable);
    });
    Placement best;
    Footprint chosen;
    for (int turn = 0; turn < 4; ++turn)
      if (placed[turn].x >= 0 && placed[turn].top < best.top) {
        best = placed[turn];
        chosen = std::move(turned[turn]);
      }
    if (best.x < 0 || best.top > usable) return packed;
    for (int i = 0; i < chosen.width; ++i)
      if (chosen.top[i] >= 0)
        occupied.fill(best.x + i, best.y + chosen.bottom[i], best.y + chosen.top[i]);
    packed.footprints[c] = std::move(chosen);
    packed.placements[c] = best;
  }
  packed.fits = true;
  return packed;
}

}  // namespace

PackResult pack_charts(const std::vector<FlatChart>& charts, int resolution, double padding_texels,
                       std::vector<std::array<Vec2, 3>>& corner_uv) {
  PackResult result;
  result.rotation.assign(charts.size(), 0.0);
  const double dilation = 0.5 * padding_texels;
  const int margin = static_cast<int>(std::ceil(dilation));
  const int usable = resolution - 2 * margin;
  if (usable < 4)
    throw InputError("unwrap: resolution " + std::to_string(resolution) + " leaves no room with " +
                     "padding " + std::to_string(padding_texels) + "; raise the resolution");
  std::vector<double> box_angle(charts.size());
  double total_area = 0.0;
  for (std::size_t c = 0; c < charts.size(); ++c) {
    std::vector<Vec2> points;
    for (const auto& t : charts[c].uv) points.insert(points.end(), t.begin(), t.end());
    box_angle[c] = min_area_box_angle(convex_hull(points));
    total_area += charts[c].area;
  }
  std::vector<int> order(charts.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return charts[a].area > charts[b].area; });
  // Largest scale that fits: shrink from the full-square scale until it fits, then bisect.
  double hi = std::sqrt(double(usable) * usable / std::max(total_area, 1e-300));
  double lo = hi * 0.8;
  Packed best = try_pack(charts, order, box_angle, lo, usable, dilation);
  for (int i = 0; !best.fits && i < 60; ++i) {
    hi = lo;
    lo *= 0.85;
    best = try_pack(charts, order, box_angle, lo, usable, dilation);
  }
  if (!best.fits)
    throw SolverError(
        "unwrap: the charts do not fit the texture at any scale; raise the "
        "resolution or lower the padding");
  for (int i = 0; i < 4; ++i) {
    const double mid = 0.5 * (lo + hi);
    Packed p = try_pack(charts, order, box_angle, mid, usable, dilation);
    if (p.fits) {
      lo = mid;
      best = std::move(p);
    } else {
      hi = mid;
    }
  }
  const double scale = lo;
  for (std::size_t c = 0; c < charts.size(); ++c) {
    const Footprint& fp = best.footprints[c];
    const Placement& pl = best.placements[c];
    const double cs = std::cos(fp.angle) * scale, sn = std::sin(fp.angle) * scale;
    const Vec2 shift = Vec2(pl.x + margin, pl.y + margin) - fp.origin;
    for (std::size_t i = 0; i < charts[c].faces.size(); ++i) {
      auto& out = corner_uv[charts[c].faces[i]];
      for (int k = 0; k < 3; ++k) {
        const Vec2& p = charts[c].uv[i][k];
        out[k] = (Vec2(cs * p.x() - sn * p.y(), sn * p.x() + cs * p.y()) + shift) / resolution;
      }
    }
    result.rotation[c] = std::fmod(fp.angle, 2 * kPi);
  }
  result.texel_density = scale * scale / (double(resolution) * resolution);
  result.coverage = total_area * result.texel_density;
  return result;
}

}  // namespace mercator::unwrap_detail
