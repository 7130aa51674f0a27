// Packing of unwrap(): all charts at one texel density, largest first, each tried in 8 turns
// from its minimum-area bounding box (the largest charts also with their long hull edges on the
// floor and walls), placed where its top plus the gaps it leaves under it is lowest (then
// leftmost), by its rasterized footprint (per texel column the runs of cells whose square comes
// within half the padding of the chart, from its boundary segments; those of the other three
// quarter turns of a turn turned from its runs) into the free texels of a
// bitset, holes and other charts' bays included, so that charts nest by shape. Placements are
// searched coarse to fine (blocks of a few texels first, then texels near the best block
// offsets); per texture column the lowest free gap of each size (powers of two and 1.5 times)
// bounds a placement's height from below. The scale comes from the height a packing uses, every
// variant packing each scale on the same footprints (in parallel, compared in a fixed order, so
// that the result does not depend on the threads); the packing of the largest scale, stretched to
// the padding, wins.
#include "unwrap/detail/pack_detail.hpp"
#include "unwrap/detail/unwrap_detail.hpp"

#include <mercator/error.hpp>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <numeric>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

namespace mercator::unwrap_detail {
namespace {

constexpr double kPi = 3.14159265358979323846;
//! Charts of at least this share of the total area are also tried with each of their kHullEdges
//! longest hull edges on the floor, the walls and the ceiling.
constexpr double kEdgeChartShare = 0.05;
constexpr int kHullEdges = 10;
//! The packings searched (each its own scale search): turns of 360 / turns degrees from the
//! minimum-area box, with or without the large charts' edge angles, and the placement score: the
//! top plus waste_weight times the mean height of the free cells left right under the chart's
//! columns (the gaps it closes off). The greedy packing is not monotone in either: the score raises
//! the coverage of the benchmark meshes' charts (fandisk 67.1 -> 70.6%) and of acute triangles but
//! lowers that of trapezoids and parallelograms, which the lowest top alone (the last try)
//! packs as well as before.
struct Variant {
  int turns;
  bool edge_angles;
  double waste_weight;
};
//! The most turns a variant tries (the others' are every second or fourth of these).
constexpr int kMaxTurns = 16;
constexpr Variant kVariants[] = {
    {8, true, 1.0}, {8, false, 1.0}, {16, false, 1.0}, {8, false, 0.0}};
//! The scale search per variant: kPackings coarse packings from the scale of kStartCoverage.
constexpr double kStartCoverage = 0.74;
constexpr int kPackings = 5;
//! Then kPolish packings in texels (no coarse grid) at 0.4% steps above the best scale found,
//! of each of the first two variants.
constexpr int kPolish = 5;
constexpr double kPolishStep = 0.004;
//! Coarse placement: blocks of g x g texels with about kBlocks blocks per side; the best
//! kCandidates block offsets are refined texel by texel.
constexpr int kBlocks = 256;
constexpr std::size_t kCandidates = 3;
int block_size(int usable) {
  return std::max(1, usable / kBlocks);
}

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

//! Angles that lay one of the hull's longest edges on the floor (and on the walls and the
//! ceiling: the four quarter turns of it), those already among the box angle's 45-degree turns
//! left out.
std::vector<double> edge_angles(const std::vector<Vec2>& hull, double box_angle) {
  std::vector<std::pair<double, int>> edges;
  for (std::size_t i = 0; i < hull.size(); ++i)
    edges.emplace_back(-(hull[(i + 1) % hull.size()] - hull[i]).norm(), int(i));
  std::sort(edges.begin(), edges.end());
  std::vector<double> angles;
  for (std::size_t k = 0; k < edges.size() && int(k) < kHullEdges; ++k) {
    const Vec2 e = hull[(edges[k].second + 1) % hull.size()] - hull[edges[k].second];
    const double base = -std::atan2(e.y(), e.x());
    const double off = std::remainder(base - box_angle, kPi / 4);
    if (std::abs(off) < 1e-3) continue;
    for (int q = 0; q < 4; ++q) angles.push_back(base + q * kPi / 2);
  }
  return angles;
}

//! The chart's boundary in uv: the corner pairs of its faces that no other face of the chart
//! shares (an interior edge appears once each way with the very same coordinates).
std::vector<std::array<Vec2, 2>> boundary_segments(const FlatChart& chart) {
  struct Key {
    double ax, ay, bx, by;
    bool operator==(const Key&) const = default;
  };
  struct Hash {
    std::size_t operator()(const Key& k) const {
      auto h = [](double d) { return std::hash<double>{}(d); };
      return ((h(k.ax) * 31 + h(k.ay)) * 31 + h(k.bx)) * 31 + h(k.by);
    }
  };
  std::unordered_set<Key, Hash> half;
  half.reserve(chart.uv.size() * 3);
  for (const auto& t : chart.uv)
    for (int k = 0; k < 3; ++k) {
      const Vec2 &a = t[k], &b = t[(k + 1) % 3];
      auto twin = half.find(Key{b.x(), b.y(), a.x(), a.y()});
      if (twin != half.end())
        half.erase(twin);
      else
        half.insert(Key{a.x(), a.y(), b.x(), b.y()});
    }
  std::vector<std::array<Vec2, 2>> segments;
  segments.reserve(half.size());
  for (const Key& k : half) segments.push_back({Vec2(k.ax, k.ay), Vec2(k.bx, k.by)});
  // Fixed order (the hash set's is not), so that seeded runs are identical.
  std::sort(segments.begin(), segments.end(), [](const auto& s, const auto& t) {
    return std::tie(s[0].x(), s[0].y(), s[1].x(), s[1].y()) <
           std::tie(t[0].x(), t[0].y(), t[1].x(), t[1].y());
  });
  return segments;
}

double segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

//! The boundary loops with runs of up to 32 segments replaced by their chord where every point
//! of the run lies within `tolerance` of it (so the capsules of the chords, widened by the
//! tolerance, hold those of the segments, and the polygon moves by at most the tolerance). A
//! boundary whose segments do not chain into loops is returned as it is.
std::vector<std::array<Vec2, 2>> simplify_boundary(const std::vector<std::array<Vec2, 2>>& segments,
                                                   double tolerance) {
  struct PointHash {
    std::size_t operator()(const std::pair<double, double>& p) const {
      return std::hash<double>{}(p.first) * 31 + std::hash<double>{}(p.second);
    }
  };
  std::unordered_map<std::pair<double, double>, int, PointHash> starting;
  starting.reserve(segments.size());
  for (int i = 0; i < static_cast<int>(segments.size()); ++i)
    if (!starting.emplace(std::pair(segments[i][0].x(), segments[i][0].y()), i).second)
      return segments;  // a pinched vertex: two segments start there
  std::vector<std::array<Vec2, 2>> out;
  std::vector<char> used(segments.size(), 0);
  for (std::size_t first = 0; first < segments.size(); ++first) {
    if (used[first]) continue;
    std::vector<Vec2> loop;  // the loop's points, first repeated at the end
    for (int i = static_cast<int>(first); !used[i];) {
      used[i] = 1;
      loop.push_back(segments[i][0]);
      auto next = starting.find({segments[i][1].x(), segments[i][1].y()});
      if (next == starting.end()) return segments;  // an open chain
      i = next->second;
    }
    loop.push_back(loop.front());
    for (std::size_t a = 0; a + 1 < loop.size();) {
      std::size_t b = a + 1;  // extend the chord a-b while the points between stay close to it
      while (b + 1 < loop.size() && b + 1 - a <= 32) {
        bool close = true;
        for (std::size_t k = a + 1; k <= b && close; ++k)
          close = segment_distance(loop[k], loop[a], loop[b + 1]) <= tolerance;
        if (!close) break;
        ++b;
      }
      out.push_back({loop[a], loop[b]});
      a = b;
    }
  }
  return out;
}

//! The capsule of radius r around segment ab (two discs and a band), cut by vertical lines.
class Capsule {
 public:
  Capsule(const Vec2& a, const Vec2& b, double r)
      : a_(a), b_(b), r_(r), len_((b - a).norm()), d_(len_ > 0 ? Vec2((b - a) / len_) : Vec2()) {}
  //! The y interval of the vertical line x within distance r of the segment; empty when lo > hi.
  [[nodiscard]] std::pair<double, double> interval(double x) const {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Vec2& p : {a_, b_}) {
      const double dx = x - p.x();
      if (dx * dx <= r_ * r_) {
        const double h = std::sqrt(r_ * r_ - dx * dx);
        lo = std::min(lo, p.y() - h), hi = std::max(hi, p.y() + h);
      }
    }
    if (len_ == 0.0) return {lo, hi};
    // Points (x, y) with 0 <= (p - a).d <= len and |(p - a) x d| <= r; both linear in y.
    double band_lo = -std::numeric_limits<double>::infinity(), band_hi = -band_lo;
    auto clip = [&](double c0, double c1, double min, double max) {  // min <= c0 + c1 y <= max
      if (c1 == 0.0) {
        if (c0 < min || c0 > max) band_lo = 1, band_hi = 0;
        return;
      }
      double y0 = (min - c0) / c1, y1 = (max - c0) / c1;
      if (y0 > y1) std::swap(y0, y1);
      band_lo = std::max(band_lo, y0), band_hi = std::min(band_hi, y1);
    };
    const double ax = x - a_.x();
    clip(ax * d_.x() - a_.y() * d_.y(), d_.y(), 0.0, len_);  // (p - a).d
    clip(ax * d_.y() + a_.y() * d_.x(), -d_.x(), -r_, r_);   // (p - a) x d = ax d.y - (y - a.y) d.x
    if (band_lo <= band_hi) lo = std::min(lo, band_lo), hi = std::max(hi, band_hi);
    return {lo, hi};
  }
  //! The y range [lo, hi] over the vertical strip x0 <= x <= x1: the lower boundary is convex in
  //! x and lowest below the lower endpoint, the upper one concave and highest above the upper
  //! endpoint. Empty when lo > hi. Strips taken left to right share their border line's interval.
  [[nodiscard]] std::pair<double, double> strip(double x0, double x1) {
    const double u0 = std::max(x0, std::min(a_.x(), b_.x()) - r_);
    const double u1 = std::min(x1, std::max(a_.x(), b_.x()) + r_);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    if (u0 > u1) return {lo, hi};
    const Vec2& low = a_.y() <= b_.y() ? a_ : b_;
    const Vec2& high = a_.y() <= b_.y() ? b_ : a_;
    const double xs[] = {u0, u1, std::clamp(low.x(), u0, u1), std::clamp(high.x(), u0, u1)};
    for (int k = 0; k < 4; ++k) {
      if (std::find(xs, xs + k, xs[k]) != xs + k) continue;  // the same line again
      const auto [l, h] = xs[k] == last_x_ ? last_ : interval(xs[k]);
      if (k == 1) last_x_ = u1, last_ = {l, h};
      if (l <= h) lo = std::min(lo, l), hi = std::max(hi, h);
    }
    return {lo, hi};
  }

 private:
  Vec2 a_, b_;
  double r_, len_;
  Vec2 d_;
  double last_x_ = std::numeric_limits<double>::quiet_NaN();
  std::pair<double, double> last_;
};

//! Fills fp's runs from per-column cell intervals (spans[start[i] .. start[i + 1]] for column i,
//! lowest and highest cell, possibly overlapping or empty), then its top and probe order.
void set_runs(Footprint& fp, const std::vector<int>& start,
              std::vector<std::array<int, 2>>& spans) {
  fp.run_start.assign(fp.width + 1, 0);
  fp.runs.clear();
  fp.top_max = 0;
  for (int i = 0; i < fp.width; ++i) {
    std::sort(spans.begin() + start[i], spans.begin() + start[i + 1]);
    const std::size_t first = fp.runs.size();
    for (int k = start[i]; k < start[i + 1]; ++k) {
      const auto [j0, j1] = spans[k];
      if (j0 > j1) continue;
      if (fp.runs.size() > first && j0 <= fp.runs.back()[1] + 1)
        fp.runs.back()[1] = std::max(fp.runs.back()[1], j1);  // overlaps or touches the last run
      else
        fp.runs.push_back({j0, j1});
    }
    if (fp.runs.size() > first) fp.top_max = std::max(fp.top_max, fp.runs.back()[1]);
    fp.run_start[i + 1] = static_cast<int>(fp.runs.size());
  }
  // The occupied columns by bottom, ties left to right (a counting sort: bottoms < height).
  std::vector<int> first(fp.height + 1, 0);
  for (int i = 0; i < fp.width; ++i)
    if (!fp.empty(i)) ++first[fp.bottom(i) + 1];
  std::partial_sum(first.begin(), first.end(), first.begin());
  fp.probe.resize(first.back());
  for (int i = 0; i < fp.width; ++i)
    if (!fp.empty(i)) fp.probe[first[fp.bottom(i)]++] = i;
  fp.probe_bottom.clear();
  fp.probe_bottom.reserve(fp.probe.size());
  fp.bottom_sum = 0;
  for (int i : fp.probe) {
    const int length = fp.runs[fp.run_start[i]][1] - fp.runs[fp.run_start[i]][0] + 1;
    fp.probe_bottom.push_back({i, fp.bottom(i), i * kGapLevels + gap_level(length)});
    fp.bottom_sum += fp.bottom(i);
  }
  if (!fp.probe.empty()) {
    fp.probe_first = *std::min_element(fp.probe.begin(), fp.probe.end());
    fp.probe_last = *std::max_element(fp.probe.begin(), fp.probe.end());
    fp.probe_contiguous = fp.probe_last - fp.probe_first + 1 == static_cast<int>(fp.probe.size());
  }
}

}  // namespace

//! The cells whose square comes within `dilation` of the turned and scaled chart (so that two
//! disjoint footprints keep their charts 2 dilation apart: the midpoint of two closer points
//! lies in a cell of both): per column the cells that meet the capsule of a boundary segment
//! over the column's strip, and those whose centre lies inside the chart (between pairs of
//! boundary crossings of the column's centre line; a cell meeting the inside without its centre
//! there holds a boundary point). Intervals are
//! gathered per column (counted first, then filled), so that only each column's few are sorted.
Footprint rasterize(const std::vector<std::array<Vec2, 2>>& boundary, double scale, double angle,
                    double dilation) {
  Footprint fp;
  fp.angle = angle;
  fp.cos = std::cos(angle), fp.sin = std::sin(angle);
  const double c = fp.cos * scale, s = fp.sin * scale;
  std::vector<std::array<Vec2, 2>> seg(boundary.size());
  Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
  for (std::size_t i = 0; i < seg.size(); ++i)
    for (int k = 0; k < 2; ++k) {
      const Vec2& p = boundary[i][k];
      seg[i][k] = Vec2(c * p.x() - s * p.y(), s * p.x() + c * p.y());
      lo = lo.cwiseMin(seg[i][k]);
      hi = hi.cwiseMax(seg[i][k]);
    }
  const double reach = dilation + std::sqrt(0.5);
  fp.origin = Vec2(std::floor(lo.x() - reach), std::floor(lo.y() - reach));
  fp.width = static_cast<int>(std::ceil(hi.x() + reach) - fp.origin.x());
  fp.height = static_cast<int>(std::ceil(hi.y() + reach) - fp.origin.y());
  for (auto& t : seg) t[0] -= fp.origin, t[1] -= fp.origin;  // cell (i, j) has centre (i+.5, j+.5)
  // Columns of a segment's capsule, and those whose centre line it crosses (half-open in x, so
  // that a vertex on the line counts once).
  auto capsule_columns = [&](const std::array<Vec2, 2>& t) {
    const double x0 = std::min(t[0].x(), t[1].x()), x1 = std::max(t[0].x(), t[1].x());
    return std::pair(std::max(0, static_cast<int>(std::floor(x0 - reach))),
                     std::min(fp.width - 1, static_cast<int>(std::ceil(x1 + reach))));
  };
  auto crossed_columns = [&](const std::array<Vec2, 2>& t) {
    const double x0 = std::min(t[0].x(), t[1].x()), x1 = std::max(t[0].x(), t[1].x());
    return std::pair(std::max(0, static_cast<int>(std::ceil(x0 - 0.5))),
                     std::min(fp.width - 1, static_cast<int>(std::ceil(x1 - 0.5)) - 1));
  };
  std::vector<int> start(fp.width + 2, 0), cross_start(fp.width + 2, 0);
  for (const auto& t : seg) {
    const auto [i0, i1] = capsule_columns(t);
    for (int i = i0; i <= i1; ++i) ++start[i + 2];
    const auto [k0, k1] = crossed_columns(t);
    for (int i = k0; i <= k1; ++i) ++cross_start[i + 2];
  }
  for (int i = 0; i < fp.width; ++i) {
    cross_start[i + 2] += cross_start[i + 1];
    start[i + 2] += start[i + 1];
  }
  // Per column its capsules' intervals and at most (crossings + 1) / 2 inside intervals.
  std::vector<int> total(fp.width + 1, 0);
  for (int i = 0; i < fp.width; ++i)
    total[i + 1] = total[i] + (start[i + 2] - start[i + 1]) +
                   (cross_start[i + 2] - cross_start[i + 1] + 1) / 2;
  std::vector<std::array<int, 2>> spans(total.back(), std::array<int, 2>{1, 0});
  std::vector<double> crossings(cross_start[fp.width + 1]);
  auto cells = [&](double ylo, double yhi) {  // cells with centre j + .5 in [ylo, yhi]
    return std::array<int, 2>{std::max(0, static_cast<int>(std::ceil(ylo - 0.5))),
                              std::min(fp.height - 1, static_cast<int>(std::floor(yhi - 0.5)))};
  };
  std::vector<int> fill(total.begin(), total.end() - 1);
  for (const auto& t : seg) {
    const auto [i0, i1] = capsule_columns(t);
    Capsule capsule(t[0], t[1], dilation);
    for (int i = i0; i <= i1; ++i) {
      // Cells of column i whose square meets the capsule of radius `dilation`.
      const auto [ylo, yhi] = capsule.strip(i, i + 1);
      if (ylo <= yhi) spans[fill[i]++] = cells(ylo - 0.5, yhi + 0.5);
    }
    const auto [k0, k1] = crossed_columns(t);
    for (int i = k0; i <= k1; ++i)
      crossings[cross_start[i + 1]++] =
          t[0].y() + (t[1].y() - t[0].y()) * (i + 0.5 - t[0].x()) / (t[1].x() - t[0].x());
  }
  for (int i = 0; i < fp.width; ++i) {  // column i's crossings: cross_start[i] .. [i + 1] now
    const auto first = crossings.begin() + cross_start[i],
               end = crossings.begin() + cross_start[i + 1];
    std::sort(first, end);
    if ((end - first) % 2 == 1)  // cannot happen for a closed boundary; cover the whole span
      spans[fill[i]++] = cells(*first, *(end - 1));
    else
      for (auto m = first; m != end; m += 2) spans[fill[i]++] = cells(*m, *(m + 1));
  }
  set_runs(fp, total, spans);
  return fp;
}

namespace {

//! Calls emit(lo, hi) for the maximal intervals of cells in runs a but not in runs b (both
//! ascending and disjoint).
template <class Emit>
void subtract_runs(const std::array<int, 2>* a, const std::array<int, 2>* a_end,
                   const std::array<int, 2>* b, const std::array<int, 2>* b_end, Emit emit) {
  for (; a != a_end; ++a) {
    int lo = (*a)[0];
    while (b != b_end && (*b)[1] < lo) ++b;
    for (const std::array<int, 2>* k = b; k != b_end && (*k)[0] <= (*a)[1]; ++k) {
      if ((*k)[0] > lo) emit(lo, (*k)[0] - 1);
      lo = std::max(lo, (*k)[1] + 1);
    }
    if (lo <= (*a)[1]) emit(lo, (*a)[1]);
  }
}

}  // namespace

// The turned chart's points are (-y, x) of fp's exactly (cos' = -sin, sin' = cos), so its cells
// are fp's turned. Row j's runs start where a column's runs hold j and the previous column's
// do not, and end where the next one's do not: a sweep over the columns' run differences.
Footprint quarter_turn(const Footprint& fp) {
  Footprint out;
  out.angle = fp.angle + kPi / 2;
  out.cos = -fp.sin, out.sin = fp.cos;
  out.width = fp.height, out.height = fp.width;
  out.origin = Vec2(-fp.origin.y() - fp.height, fp.origin.x());
  std::vector<int> open(fp.height, -1);
  std::vector<std::array<int, 3>> rows;  // row, first and last column of a run, by last column
  rows.reserve(std::size_t(fp.width) + fp.height);
  const std::array<int, 2>* none = nullptr;
  for (int i = 0; i <= fp.width; ++i) {
    const auto* prev = i > 0 ? fp.runs.data() + fp.run_start[i - 1] : none;
    const auto* prev_end = i > 0 ? fp.runs.data() + fp.run_start[i] : none;
    const auto* cur = i < fp.width ? fp.runs.data() + fp.run_start[i] : none;
    const auto* cur_end = i < fp.width ? fp.runs.data() + fp.run_start[i + 1] : none;
    subtract_runs(prev, prev_end, cur, cur_end, [&](int lo, int hi) {
      for (int j = lo; j <= hi; ++j) rows.push_back({j, open[j], i - 1});
    });
    subtract_runs(cur, cur_end, prev, prev_end, [&](int lo, int hi) {
      for (int j = lo; j <= hi; ++j) open[j] = i;
    });
  }
  // Column height - 1 - j of the turned footprint holds row j's runs (ascending in i).
  std::vector<int> start(out.width + 1, 0);
  for (const auto& r : rows) ++start[out.width - r[0]];
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<std::array<int, 2>> spans(rows.size());
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (const auto& r : rows) spans[fill[out.width - 1 - r[0]]++] = {r[1], r[2]};
  set_runs(out, start, spans);
  return out;
}

Footprint half_turn(const Footprint& fp) {
  Footprint out;
  out.angle = fp.angle + kPi / 2 + kPi / 2;  // as two quarter turns add it
  out.cos = -fp.cos, out.sin = -fp.sin;
  out.width = fp.width, out.height = fp.height;
  out.origin = Vec2(-fp.origin.x() - fp.width, -fp.origin.y() - fp.height);
  std::vector<int> start(fp.width + 1, 0);
  std::vector<std::array<int, 2>> spans;
  spans.reserve(fp.runs.size());
  for (int i = 0; i < fp.width; ++i) {  // column i holds column width - 1 - i's runs, mirrored
    const int from = fp.width - 1 - i;
    for (int r = fp.run_start[from + 1]; r-- > fp.run_start[from];)
      spans.push_back({fp.height - 1 - fp.runs[r][1], fp.height - 1 - fp.runs[r][0]});
    start[i + 1] = static_cast<int>(spans.size());
  }
  set_runs(out, start, spans);
  return out;
}

long highest_y(double bound, int height, int fit_height, int top_max) {
  const bool over = bound >= kOverflow;
  const long y =
      static_cast<long>(std::min(double(height), std::floor(over ? bound - kOverflow : bound))) -
      top_max - 1;
  return over ? std::max<long>(y, std::min(height, fit_height) - top_max - 1) : y;
}

Placement lowest_at(const Occupancy& occupied, const Footprint& fp, int x, int height,
                    int fit_height, double waste_weight, double score_bound, int& hint,
                    int y_start) {
  // Column x + i needs y + bottom[i] at or above the lowest free gap long enough for its lowest
  // run; no y above y_max can beat the bound.
  // Past the overflow penalty a bound compares tops above fit_height (all below it win).
  const bool over = score_bound >= kOverflow;
  const double bound_top = over ? score_bound - kOverflow : score_bound;
  long y_max = std::min(double(height), std::floor(bound_top)) - fp.top_max - 1;
  if (waste_weight > 0 && fp.probe_contiguous && std::isfinite(score_bound)) {
    // Column x + i's free cells under the chart are at least y + bottom[i] - ceiling(x + i), so
    // the waste is at least n y + (sum of bottoms - sum of ceilings) over the n columns: no y
    // above `limit` keeps the score within the waste test's room below (the same offsets fail).
    const double n = double(fp.probe.size()), w = waste_weight;
    const double excess =
        double(fp.bottom_sum - occupied.ceiling_sum(x + fp.probe_first, x + fp.probe_last + 1));
    const double limit = (n * (bound_top - fp.top_max - 1) + w - w * excess) / (n * (1 + w)) + 1e-6;
    if (limit < double(y_max)) y_max = static_cast<long>(std::floor(limit));
  }
  if (over) y_max = std::max<long>(y_max, std::min(height, fit_height) - fp.top_max - 1);
  int y = y_start;
  const int* ceiling = occupied.ceiling_row() + x;
  // Column x + i's lowest run needs a free gap of its length; only columns with occupied cells
  // above the lowest such gap can meet a run there.
  thread_local std::vector<int> holed_columns;
  std::vector<int>& holed = holed_columns;
  holed.clear();
  if (fp.probe_bottom.empty()) return {};
  const int* gap = occupied.gap_row(x);  // probe entries index it directly
  auto lowest = [&](const std::array<int, 3>& p) { return gap[p[2]]; };
  // The column that ruled out the last offset tried first (neighbouring offsets share it).
  if (const auto& p = fp.probe_bottom[hint]; lowest(p) - p[1] > y_max) return {};
  // The bound first (most offsets end here), then the holed columns of an offset that passed it.
  const std::array<int, 3>* probes = fp.probe_bottom.data();
  const int count = static_cast<int>(fp.probe_bottom.size());
  auto bound = [&](int k) { return lowest(probes[k]) - probes[k][1]; };
  int k = 0;
  for (; k + 4 <= count; k += 4) {  // four columns per test (independent loads, one branch)
    const int m = std::max(std::max(bound(k), bound(k + 1)), std::max(bound(k + 2), bound(k + 3)));
    if (std::max(y, m) > y_max) {
      while (std::max(y, bound(k)) <= y_max) ++k;  // the first column above y_max
      hint = k;
      return {};
    }
    y = std::max(y, m);
  }
  for (; k < count; ++k) {
    y = std::max(y, bound(k));
    if (y > y_max) {
      hint = k;
      return {};
    }
  }
  for (const auto& p : fp.probe_bottom)
    if (ceiling[p[0]] > lowest(p)) holed.push_back(p[0]);
  for (bool moved = !holed.empty(); moved;) {
    moved = false;
    for (int i : holed)
      for (int r = fp.run_start[i]; r < fp.run_start[i + 1]; ++r) {
        if (y + fp.runs[r][0] >= occupied.ceiling(x + i)) break;  // free above (runs ascend)
        const int end = occupied.conflict(x + i, y + fp.runs[r][0], y + fp.runs[r][1]);
        if (end < 0) continue;
        y = end + 1 - fp.runs[r][0];
        moved = true;
        if (y > y_max) return {};
      }
  }
  const long top = static_cast<long>(y) + fp.top_max + 1;
  double score = double(top);
  if (waste_weight > 0) {
    // A partial sum over the score's room (with a cell to spare) cannot end below the bound.
    // (None against an overflowing bound for a placement inside fit_height: it wins anyway.)
    const double room = over && top <= fit_height
                            ? std::numeric_limits<double>::infinity()
                            : (bound_top - score) * double(fp.probe.size()) / waste_weight + 1;
    long waste = 0;
    if (fp.probe_contiguous) {  // y + bottom - ceiling in a column without a hole under it
      waste = long(y) * long(fp.probe.size()) + fp.bottom_sum -
              occupied.ceiling_sum(x + fp.probe_first, x + fp.probe_last + 1);
      for (int i : holed)
        waste += occupied.free_below(x + i, y + fp.bottom(i)) - (y + fp.bottom(i) - ceiling[i]);
      if (double(waste) > room) return {};
    } else {
      for (const auto& [i, bottom, entry] : fp.probe_bottom) {
        waste += occupied.free_below(x + i, y + bottom);
        if (double(waste) > room) return {};
      }
    }
    score += waste_weight * double(waste) / double(fp.probe.size());
  }
  if (top > fit_height) score += kOverflow;
  return {x, y, top, score};
}

namespace {

//! Lower bounds of fp's y for blocks of kWindow column offsets (from the least free gap over
//! each window), each block's probe columns taken in order as far as a caller's y_max needs.
class BlockBounds {
 public:
  BlockBounds(const Occupancy& occupied, const Footprint& fp)
      : occupied_(occupied), fp_(fp), blocks_(occupied.width() / kWindow + 1) {}
  //! At most the y of fp's lowest placement at offset x; above y_max when that is.
  int lower(int x, long y_max) {
    const int probes = static_cast<int>(fp_.probe_bottom.size());
    if (probes == 0) return std::numeric_limits<int>::max();
    const int* window = occupied_.window_row(x - x % kWindow);
    Block& b = blocks_[x / kWindow];
    auto at = [&](int k) {
      const auto& p = fp_.probe_bottom[k];
      return window[p[2]] - p[1];
    };
    int y = std::max(b.y, at(hint_));  // the column that ruled out the last block, first
    int k = b.probed;
    while (y <= y_max && k < probes) {
      y = std::max(y, at(k));
      if (y > y_max) hint_ = k;
      ++k;
    }
    b.y = y, b.probed = k;
    return y;
  }

 private:
  struct Block {
    int y = 0, probed = 0;  //!< the bound from probe columns 0 .. probed - 1 (and others)
  };
  const Occupancy& occupied_;
  const Footprint& fp_;
  std::vector<Block> blocks_;
  int hint_ = 0;
};

}  // namespace

Placement place_lowest(const Occupancy& occupied, const Footprint& fp, int height, int fit_height,
                       double waste_weight, double& bound, const std::vector<int>& xs) {
  Placement best;
  int hint = 0;
  BlockBounds blocks(occupied, fp);
  for (int x : xs) {
    const long y_max = highest_y(bound, height, fit_height, fp.top_max);
    const int y_start = blocks.lower(x, y_max);
    if (y_start > y_max) continue;
    const Placement p =
        lowest_at(occupied, fp, x, height, fit_height, waste_weight, bound, hint, y_start);
    if (p.x < 0 || !(p.score < best.score || (p.score == best.score && x < best.x))) continue;
    best = p;
    bound = std::min(bound, p.score);
  }
  return best;
}

std::vector<int> all_offsets(int last) {
  constexpr int kStride = 8;
  std::vector<int> xs;
  for (int x = 0; x <= last; x += kStride) xs.push_back(x);
  for (int x = 0; x <= last; ++x)
    if (x % kStride != 0) xs.push_back(x);
  return xs;
}

namespace {

//! What every packing of the same charts shares.
struct ChartShapes {
  std::vector<std::vector<std::array<Vec2, 2>>> boundary;  //!< simplified
  std::vector<std::vector<Vec2>> hull;                     //!< of the unsimplified boundary
  std::vector<double> box_angle;
  std::vector<std::vector<double>> edge_angle;
  std::vector<int> order;  //!< largest first
  int usable = 0;          //!< texels per side inside the margin
  //! For the block footprints: simplified to coarse_tolerance (that of the blocks' size).
  std::vector<std::vector<std::array<Vec2, 2>>> coarse_boundary;
  double dilation = 0.0, tolerance = 0.0, coarse_tolerance = 0.0;
};

struct Packed {
  bool placed = false;  //!< every chart placed below the height limit
  long top = 0;         //!< height used: the highest placement's top
  std::vector<Footprint> footprints;
  std::vector<Placement> placements;
  [[nodiscard]] bool fits(int usable) const { return placed && top <= usable; }
};

//! Every chart in every turn any variant tries, at one scale: in blocks (all), and in texels
//! (rasterized or quarter-turned the first time a packing asks, shared by the variants'
//! packings).
class Turned {
 public:
  Turned(const ChartShapes& shapes, double scale, int g) : shapes_(shapes), scale_(scale) {
    const std::size_t n = shapes.boundary.size();
    first_.assign(n + 1, 0);
    for (std::size_t c = 0; c < n; ++c)
      first_[c + 1] = first_[c] + kMaxTurns + static_cast<int>(shapes.edge_angle[c].size());
    fine_.resize(first_[n]);
    once_ = std::make_unique<std::once_flag[]>(first_[n]);
    coarse_.resize(first_[n]);
    if (g == 1) return;
    // Block centres within reach + (g - 1) sqrt(1/2) texels of the chart hold all texels of its
    // fine footprint; the coarse boundary is off the fine one by both tolerances.
    const double reach = dilation(shapes.tolerance + shapes.coarse_tolerance) + std::sqrt(0.5);
    const double block_dilation = (reach + (g - 1) * std::sqrt(0.5)) / g - std::sqrt(0.5);
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t c) {
      for (int turn = 0; turn < first_[c + 1] - first_[c]; ++turn) {
        const auto [from, half] = turned_from(turn);
        coarse_[first_[c] + turn] =
            from >= 0 ? turned_by(coarse_[first_[c] + from], half)
                      : rasterize(shapes.coarse_boundary[c], scale / g,
                                  angle(static_cast<int>(c), turn), block_dilation);
      }
    });
  }
  [[nodiscard]] const Footprint& coarse(int c, int turn) const { return coarse_[first_[c] + turn]; }
  [[nodiscard]] const Footprint& fine(int c, int turn) const {
    const int k = first_[c] + turn;
    std::call_once(once_[k], [&] {
      const auto [from, half] = turned_from(turn);
      fine_[k] = from >= 0 ? turned_by(fine(c, from), half)
                           : rasterize(shapes_.boundary[c], scale_, angle(c, turn),
                                       dilation(shapes_.tolerance));
    });
    return fine_[k];
  }

 private:
  //! The turn whose footprint `turn`'s is turned from (not rasterized), or -1, and whether by a
  //! half turn (else a quarter turn): turns kMaxTurns / 4 .. kMaxTurns / 2 - 1 are quarter turns
  //! of turn - kMaxTurns / 4, the rest half turns of turn - kMaxTurns / 2; each edge angle's
  //! second a quarter turn of its first, its last two half turns of its first two.
  [[nodiscard]] static std::pair<int, bool> turned_from(int turn) {
    if (turn < kMaxTurns) {
      if (turn >= kMaxTurns / 2) return {turn - kMaxTurns / 2, true};
      return {turn >= kMaxTurns / 4 ? turn - kMaxTurns / 4 : -1, false};
    }
    const int q = (turn - kMaxTurns) % 4;
    return q == 0   ? std::pair(-1, false)
           : q == 1 ? std::pair(turn - 1, false)
                    : std::pair(turn - 2, true);
  }
  [[nodiscard]] static Footprint turned_by(const Footprint& fp, bool half) {
    return half ? half_turn(fp) : quarter_turn(fp);
  }
  //! Turns 0 .. kMaxTurns - 1 from the minimum-area box, then the edge angles.
  [[nodiscard]] double angle(int c, int turn) const {
    return turn < kMaxTurns ? shapes_.box_angle[c] + turn * (2 * kPi / kMaxTurns)
                            : shapes_.edge_angle[c][turn - kMaxTurns];
  }
  [[nodiscard]] double dilation(double tolerance) const {
    return shapes_.dilation + tolerance * scale_;
  }
  const ChartShapes& shapes_;
  double scale_;
  std::vector<int> first_;  //!< chart c's turns: first_[c] .. first_[c + 1]
  mutable std::vector<Footprint> fine_;
  mutable std::unique_ptr<std::once_flag[]> once_;
  std::vector<Footprint> coarse_;
};

//! The turns of chart c that a variant tries (indices into Turned's lists).
std::vector<int> variant_turns(const ChartShapes& shapes, int c, const Variant& variant) {
  std::vector<int> turns;
  for (int turn = 0; turn < kMaxTurns; turn += kMaxTurns / variant.turns) turns.push_back(turn);
  if (variant.edge_angles)
    for (std::size_t k = 0; k < shapes.edge_angle[c].size(); ++k)
      turns.push_back(kMaxTurns + static_cast<int>(k));
  return turns;
}

//! The chart at its best turn and placement, coarse to fine: every turn's block footprint
//! placed in the coarse texture at every block offset, the kCandidates best (turn, block offset)
//! of all turns then placed in texels at every texel offset within a block of theirs. Turns are
//! scanned in order, each bounded by the candidates so far (deterministic). Without a coarse
//! candidate, every turn at every texel offset. The turn placed, or -1 when none fits.
int place_chart(const ChartShapes& shapes, const Turned& turned, int c,
                const std::vector<int>& turns, int limit, double waste_weight,
                const Texture& texture, Placement& best) {
  const int g = texture.g;
  struct Candidate {
    Placement at;  // in blocks
    int turn;
  };
  std::vector<Candidate> candidates;  // best first
  const int block_limit = (limit + g - 1) / g, block_fit = (shapes.usable + g - 1) / g;
  for (int turn : turns) {
    if (g == 1) break;
    const Footprint& blocks = turned.coarse(c, turn);
    if (blocks.width > texture.coarse.width() || blocks.height > block_limit) continue;
    double bound = candidates.size() < kCandidates ? std::numeric_limits<double>::infinity()
                                                   : candidates.back().at.score;
    int hint = 0;
    BlockBounds bounds(texture.coarse, blocks);
    for (int x : all_offsets(texture.coarse.width() - blocks.width)) {
      const long y_max = highest_y(bound, block_limit, block_fit, blocks.top_max);
      const int y_start = bounds.lower(x, y_max);
      if (y_start > y_max) continue;
      const Placement p = lowest_at(texture.coarse, blocks, x, block_limit, block_fit, waste_weight,
                                    bound, hint, y_start);
      if (p.x < 0) continue;
      // One candidate per turn and neighbourhood: the better of two offsets a block apart.
      auto near = std::find_if(candidates.begin(), candidates.end(), [&](const Candidate& k) {
        return k.turn == turn && std::abs(k.at.x - p.x) <= 1;
      });
      if (near != candidates.end()) {
        if (near->at.score <= p.score) continue;
        candidates.erase(near);
      }
      auto at =
          std::upper_bound(candidates.begin(), candidates.end(), p.score,
                           [](double score, const Candidate& k) { return score < k.at.score; });
      candidates.insert(at, Candidate{p, turn});
      if (candidates.size() > kCandidates) candidates.pop_back();
      if (candidates.size() == kCandidates) bound = candidates.back().at.score;
    }
  }
  double bound = std::numeric_limits<double>::infinity();
  int chosen = -1;
  auto consider = [&](int turn, const std::vector<int>& xs) {
    const Placement p = place_lowest(texture.fine, turned.fine(c, turn), limit, shapes.usable,
                                     waste_weight, bound, xs);
    if (p.x >= 0 && p.score < best.score) best = p, chosen = turn;
  };
  if (candidates.empty()) {  // every turn at every offset
    // In an empty texture every offset scores the same (y 0, the same waste): the leftmost wins.
    const bool only_left = texture.empty;
    for (int turn : turns) {
      const Footprint& fp = turned.fine(c, turn);
      if (fp.width > shapes.usable || fp.height > limit) continue;
      consider(turn, only_left ? std::vector<int>{0} : all_offsets(shapes.usable - fp.width));
    }
  }
  for (const Candidate& k : candidates) {
    const Footprint& fp = turned.fine(c, k.turn);
    if (fp.width > shapes.usable || fp.height > limit) continue;
    // where the block placement puts the fine footprint (the two footprints' origins differ)
    const int x0 =
        g * k.at.x + static_cast<int>(fp.origin.x() - g * turned.coarse(c, k.turn).origin.x());
    std::vector<int> xs;
    for (int x = std::max(0, x0 - g + 1); x <= std::min(shapes.usable - fp.width, x0 + g - 1); ++x)
      xs.push_back(x);
    consider(k.turn, xs);
  }
  return best.x >= 0 && best.top <= limit ? chosen : -1;
}

//! Places the charts largest first into a texture usable texels wide and `limit` high. Stops
//! (not placed) once the charts placed reach above the square and above `lowest_top`: a packing
//! that can neither fit nor lower the least height that another packing used.
Packed try_pack(const ChartShapes& shapes, const Turned& turned, const Variant& variant, int limit,
                int g, const std::atomic<long>* lowest_top = nullptr) {
  const std::size_t n = shapes.boundary.size();
  Packed packed;
  packed.footprints.resize(n);
  packed.placements.resize(n);
  Texture texture(shapes.usable, limit, g);
  for (int c : shapes.order) {
    Placement best;
    const int turn = place_chart(shapes, turned, c, variant_turns(shapes, c, variant), limit,
                                 variant.waste_weight, texture, best);
    if (turn < 0) return packed;
    const Footprint& chosen = turned.fine(c, turn);
    texture.fill(chosen, best);
    packed.top = std::max(packed.top, best.top);
    packed.footprints[c] = chosen;
    packed.placements[c] = best;
    if (lowest_top && packed.top > shapes.usable && packed.top > lowest_top->load()) return packed;
  }
  packed.placed = true;
  return packed;
}

//! Texel coordinates of chart point p in a packing at `scale` (margin: the usable square's offset).
Vec2 texel_point(const Footprint& fp, const Placement& pl, double scale, int margin,
                 const Vec2& p) {
  const double cs = fp.cos * scale, sn = fp.sin * scale;
  return Vec2(cs * p.x() - sn * p.y(), sn * p.x() + cs * p.y()) +
         Vec2(pl.x + margin, pl.y + margin) - fp.origin;
}

//! The final similarity of a packing: texel point q goes to target + factor (q - lower).
struct Stretch {
  double factor = 1.0;
  Vec2 lower = Vec2::Zero(), target = Vec2::Zero();
};

//! The largest uniform stretch of the whole packing that keeps every chart `padding` texels
//! inside the texture (distances between charts only grow): the charts' exact extent, moved to
//! the padding corner, scaled to the room left.
Stretch stretch_to_fit(const ChartShapes& shapes, const Packed& packed, double scale, int margin,
                       int resolution, double padding) {
  Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
  for (std::size_t c = 0; c < shapes.hull.size(); ++c)
    for (const Vec2& p : shapes.hull[c]) {
      const Vec2 q = texel_point(packed.footprints[c], packed.placements[c], scale, margin, p);
      lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
    }
  const Vec2 extent = hi - lo;
  const double room = resolution - 2 * padding;
  const double factor =
      std::min(room / std::max(extent.x(), 1e-300), room / std::max(extent.y(), 1e-300));
  if (!(factor >= 1.0)) return {};  // cannot happen: the packing keeps the padding
  return {factor * (1 - 1e-12), lo, Vec2(padding, padding)};
}

struct ScaledPack {
  double scale = 0.0;     //!< the packing's scale (texels per uv unit); 0: nothing fits
  double achieved = 0.0;  //!< scale * stretch.factor
  Stretch stretch;
  Packed packed;
};

//! The best packing (largest scale after the stretch) of kPackings scales from s, every variant
//! at each scale on the same footprints (in parallel): each next scale from the least height a
//! variant used (with room above the square; the height grows with the square of the scale at
//! the square's width), kept between the largest scale where one fitted and the smallest where
//! none did; scales shrunk by 0.85 while a chart does not fit the square alone.
ScaledPack search_scale(const ChartShapes& shapes, double s, int margin, int resolution,
                        double padding) {
  const int usable = shapes.usable;
  const int g = block_size(usable);
  ScaledPack best;
  double lo = 0.0, hi = std::numeric_limits<double>::infinity();
  constexpr int kCount = static_cast<int>(std::size(kVariants));
  for (int i = 0; i < kPackings || (best.achieved == 0.0 && i < 60); ++i) {
    const Turned turned(shapes, s, g);
    std::vector<Packed> packs(kCount);
    // A packing that does not fit only tells the next scale, from the least height of all: it
    // stops once above one that another packing used (the least stays the same), in the last
    // round once above the square.
    const bool last = i + 1 >= kPackings && best.achieved > 0.0;
    std::atomic<long> lowest_top(last ? 0 : std::numeric_limits<long>::max());
    tbb::parallel_for(0, kCount, [&](int v) {
      packs[v] = try_pack(shapes, turned, kVariants[v], 2 * usable, g, &lowest_top);
      if (!packs[v].placed) return;
      for (long t = lowest_top.load();
           packs[v].top < t && !lowest_top.compare_exchange_weak(t, packs[v].top);) {
      }
    });
    long top = std::numeric_limits<long>::max();
    bool fits = false;
    for (Packed& p : packs) {  // the best wins, then the first
      if (!p.placed) continue;
      top = std::min(top, p.top);
      if (!p.fits(usable)) continue;
      fits = true;
      const Stretch st = stretch_to_fit(shapes, p, s, margin, resolution, padding);
      if (s * st.factor > best.achieved) best = {s, s * st.factor, st, std::move(p)};
    }
    if (top == std::numeric_limits<long>::max()) {
      hi = s;
      s *= 0.85;
      continue;
    }
    double next = s * std::sqrt(double(usable) / double(top)) * (1 - 1e-3);
    if (fits)
      lo = std::max(lo, s);
    else
      hi = std::min(hi, s);
    if ((next <= lo || next >= hi) && lo > 0 && std::isfinite(hi)) next = 0.5 * (lo + hi);
    s = next;
  }
  return best;
}

}  // namespace

PackResult pack_charts(const std::vector<FlatChart>& charts, int resolution, double padding_texels,
                       std::vector<std::array<Vec2, 3>>& corner_uv) {
  PackResult result;
  result.rotation.assign(charts.size(), 0.0);
  ChartShapes shapes;
  shapes.dilation = 0.5 * padding_texels;
  const int margin = static_cast<int>(std::ceil(shapes.dilation));
  shapes.usable = resolution - 2 * margin;
  const int usable = shapes.usable;
  if (usable < 4)
    throw InputError("unwrap: resolution " + std::to_string(resolution) + " leaves no room with " +
                     "padding " + std::to_string(padding_texels) + "; raise the resolution");
  double total_area = 0.0;
  for (const FlatChart& chart : charts) total_area += chart.area;
  const double full = std::sqrt(double(usable) * usable / std::max(total_area, 1e-300));
  // Boundaries simplified to within a tenth of a texel at full coverage (the scales tried are
  // below), the footprints widened by as much.
  shapes.tolerance = 0.1 / full;
  shapes.coarse_tolerance = block_size(usable) * shapes.tolerance;
  const std::size_t n = charts.size();
  shapes.box_angle.resize(n);
  shapes.edge_angle.resize(n);
  shapes.boundary.resize(n);
  shapes.coarse_boundary.resize(n);
  shapes.hull.resize(n);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t c) {
    const auto segments = boundary_segments(charts[c]);
    std::vector<Vec2> points;  // the chart's hull is its boundary's
    for (const auto& e : segments) points.push_back(e[0]);
    shapes.hull[c] = convex_hull(points);
    shapes.boundary[c] = simplify_boundary(segments, shapes.tolerance);
    shapes.coarse_boundary[c] = simplify_boundary(segments, shapes.coarse_tolerance);
    shapes.box_angle[c] = min_area_box_angle(shapes.hull[c]);
    if (charts[c].area >= kEdgeChartShare * total_area)
      shapes.edge_angle[c] = edge_angles(shapes.hull[c], shapes.box_angle[c]);
  });
  shapes.order.resize(n);
  std::iota(shapes.order.begin(), shapes.order.end(), 0);
  std::stable_sort(shapes.order.begin(), shapes.order.end(),
                   [&](int a, int b) { return charts[a].area > charts[b].area; });

  ScaledPack best =
      search_scale(shapes, full * std::sqrt(kStartCoverage), margin, resolution, padding_texels);
  // The coarse grid misses gaps of a few texels: packings in texels at and above the best scale
  // (the first two variants in parallel, in a square of the texture's height: a failure stops
  // early). The greedy packing's outcome moves by a point or two with round-off changes in the
  // charts: two variants keep fandisk at 71.6% where one fell to 69.5% when the sums became
  // deterministic.
  for (int j = 0; best.achieved > 0 && j < kPolish; ++j) {
    const double s = best.achieved * (1 + kPolishStep * j);
    const Turned turned(shapes, s, 1);
    std::array<Packed, 2> packs;  // the two variants in parallel, compared in order
    tbb::parallel_for(0, 2,
                      [&](int v) { packs[v] = try_pack(shapes, turned, kVariants[v], usable, 1); });
    for (Packed& p : packs) {
      if (!p.fits(usable)) continue;
      const Stretch st = stretch_to_fit(shapes, p, s, margin, resolution, padding_texels);
      if (s * st.factor > best.achieved) best = {s, s * st.factor, st, std::move(p)};
    }
  }
  if (best.achieved == 0.0)
    throw SolverError(
        "unwrap: the charts do not fit the texture at any scale; raise the "
        "resolution or lower the padding");
  const double scale = best.scale;
  const Stretch& st = best.stretch;
  for (std::size_t c = 0; c < n; ++c) {
    const Footprint& fp = best.packed.footprints[c];
    const Placement& pl = best.packed.placements[c];
    for (std::size_t i = 0; i < charts[c].faces.size(); ++i) {
      auto& out = corner_uv[charts[c].faces[i]];
      for (int k = 0; k < 3; ++k)
        out[k] = (st.target +
                  st.factor * (texel_point(fp, pl, scale, margin, charts[c].uv[i][k]) - st.lower)) /
                 resolution;
    }
    result.rotation[c] = std::fmod(fp.angle, 2 * kPi);
  }
  result.texel_density = best.achieved * best.achieved / (double(resolution) * resolution);
  result.coverage = total_area * result.texel_density;
  return result;
}

}  // namespace mercator::unwrap_detail
