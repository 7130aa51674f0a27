// Simplicity and winding of the uv boundary polygons: the boundary part of the bijectivity test.
// Boundary edges go into a sparse uniform grid (cell size about one edge length, only the cells an
// edge passes through), candidate pairs meet in a cell, exact CGAL predicates decide.
#include <mercator/metrics/distortion.hpp>

#include "metrics/detail/mesh_arrays.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

namespace mercator {

namespace {

using P2 = Kernel::Point_2;
using S2 = Kernel::Segment_2;

struct Segment {
  int loop = 0;      // loop id
  int k = 0;         // position in the loop: from loop[k] to loop[k + 1]
  int a = 0, b = 0;  // vertex ids
};

// The intersecting pair with the smallest segment ids, so the report does not depend on threads.
struct Pair {
  int i = INT_MAX, j = INT_MAX;
  [[nodiscard]] bool found() const { return i != INT_MAX; }
  [[nodiscard]] static Pair min(const Pair& x, const Pair& y) {
    return std::pair(x.i, x.j) <= std::pair(y.i, y.j) ? x : y;
  }
};

class BoundaryTester {
 public:
  BoundaryTester(const std::vector<Vec2>& uv, const std::vector<std::vector<int>>& loops)
      : uv_(uv), loops_(loops) {
    for (int l = 0; l < int(loops.size()); ++l) {
      const int m = int(loops[l].size());
      for (int k = 0; k < m; ++k) segments_.push_back({l, k, loops[l][k], loops[l][(k + 1) % m]});
    }
  }

  UvBoundaryCheck run() {
    UvBoundaryCheck out;
    out.loops = loops_.size();
    if (segments_.empty()) return out;
    Pair p = zero_length();
    if (!p.found()) {
      build_grid();
      p = find_intersection();
    }
    if (p.found()) {
      const Segment &s = segments_[p.i], &t = segments_[p.j];
      out.simple = false;
      out.winding_ok = false;
      out.crossing = std::array<int, 4>{s.a, s.b, t.a, t.b};
      return out;
    }
    out.winding_ok = winding_ok();
    return out;
  }

 private:
  [[nodiscard]] P2 point(int v) const { return {uv_[v].x(), uv_[v].y()}; }

  [[nodiscard]] bool consecutive(const Segment& s, const Segment& t) const {
    if (s.loop != t.loop) return false;
    const int m = int(loops_[s.loop].size());
    return t.k == (s.k + 1) % m || s.k == (t.k + 1) % m;
  }

  // Two boundary vertices on the same uv point make the polygon non-simple.
  Pair zero_length() const {
    for (int i = 0; i < int(segments_.size()); ++i) {
      const Segment& s = segments_[i];
      if (uv_[s.a] == uv_[s.b]) {
        const int m = int(loops_[s.loop].size());
        const int next = i - s.k + (s.k + 1) % m;
        return {std::min(i, next), std::max(i, next)};
      }
    }
    return {};
  }

  [[nodiscard]] bool intersect(int i, int j) const {
    const Segment &s = segments_[i], &t = segments_[j];
    if (consecutive(s, t)) {
      if (loops_[s.loop].size() <= 2) return true;  // the same edge twice
      // They share one vertex; they overlap only when they fold back onto each other.
      const Segment& first = s.b == t.a ? s : t;
      const Segment& second = s.b == t.a ? t : s;
      const P2 a = point(first.a), b = point(first.b), c = point(second.b);
      return CGAL::collinear(a, b, c) && CGAL::angle(a, b, c) == CGAL::ACUTE;
    }
    return CGAL::do_intersect(S2(point(s.a), point(s.b)), S2(point(t.a), point(t.b)));
  }

  [[nodiscard]] std::int64_t cell(double v, double origin) const {
    const double c = std::floor((v - origin) / h_);
    return std::int64_t(std::clamp(c, 0.0, double(kMaxCell)));
  }
  [[nodiscard]] static std::uint64_t key(std::int64_t ix, std::int64_t iy) {
    return (std::uint64_t(iy) << 32) | std::uint64_t(ix);
  }

  void build_grid() {
    const int n = int(segments_.size());
    double xmin = std::numeric_limits<double>::max(), ymin = xmin;
    double xmax = std::numeric_limits<double>::lowest(), ymax = xmax, maxabs = 0.0;
    std::vector<double> lengths(n);
    double total = 0.0;
    for (int i = 0; i < n; ++i) {
      const Vec2 &a = uv_[segments_[i].a], &b = uv_[segments_[i].b];
      lengths[i] = (b - a).norm();
      total += lengths[i];
      xmin = std::min(xmin, a.x());
      xmax = std::max(xmax, a.x());
      ymin = std::min(ymin, a.y());
      ymax = std::max(ymax, a.y());
      maxabs = std::max({maxabs, std::abs(a.x()), std::abs(a.y())});
    }
    std::nth_element(lengths.begin(), lengths.begin() + n / 2, lengths.end());
    // About one edge per cell; the mean bounds the number of cells all edges pass through.
    h_ = std::max({lengths[n / 2], total / (4.0 * n), std::max(xmax - xmin, ymax - ymin) / 1e9});
    eps_ = std::max(1e-7 * h_, 16.0 * std::numeric_limits<double>::epsilon() * maxabs);
    ox_ = xmin - 2.0 * eps_;
    oy_ = ymin - 2.0 * eps_;

    entries_.clear();
    entries_.reserve(3 * std::size_t(n));
    for (int i = 0; i < n; ++i) {
      const Vec2 &a = uv_[segments_[i].a], &b = uv_[segments_[i].b];
      const double x0 = std::min(a.x(), b.x()), x1 = std::max(a.x(), b.x());
      const double y0 = std::min(a.y(), b.y()), y1 = std::max(a.y(), b.y());
      const std::int64_t ix0 = cell(x0 - eps_, ox_), ix1 = cell(x1 + eps_, ox_);
      for (std::int64_t ix = ix0; ix <= ix1; ++ix) {
        // The part of the edge over this column, padded: every point of the edge is covered.
        double lo = y0, hi = y1;
        if (x1 > x0) {
          const double c0 = std::clamp(ox_ + double(ix) * h_, x0, x1);
          const double c1 = std::clamp(ox_ + double(ix + 1) * h_, x0, x1);
          const double slope = (b.y() - a.y()) / (b.x() - a.x());
          const double ya = a.y() + (c0 - a.x()) * slope, yb = a.y() + (c1 - a.x()) * slope;
          lo = std::clamp(std::min(ya, yb), y0, y1);
          hi = std::clamp(std::max(ya, yb), y0, y1);
        }
        const std::int64_t iy0 = cell(lo - eps_, oy_), iy1 = cell(hi + eps_, oy_);
        for (std::int64_t iy = iy0; iy <= iy1; ++iy) entries_.emplace_back(key(ix, iy), i);
      }
    }
    tbb::parallel_sort(entries_.begin(), entries_.end());
    starts_.clear();
    for (std::size_t e = 0; e < entries_.size(); ++e) {
      if (e == 0 || entries_[e].first != entries_[e - 1].first) starts_.push_back(e);
    }
    starts_.push_back(entries_.size());
  }

  [[nodiscard]] Pair test_cell(std::size_t begin, std::size_t end) const {
    Pair best;
    const std::size_t k = end - begin;
    auto box = [&](int i) {
      const Vec2 &a = uv_[segments_[i].a], &b = uv_[segments_[i].b];
      return std::array<double, 4>{std::min(a.x(), b.x()), std::max(a.x(), b.x()),
                                   std::min(a.y(), b.y()), std::max(a.y(), b.y())};
    };
    auto consider = [&](int i, int j, const std::array<double, 4>& bi,
                        const std::array<double, 4>& bj) {
      if (bi[0] > bj[1] || bj[0] > bi[1] || bi[2] > bj[3] || bj[2] > bi[3]) return;
      if (i > j) std::swap(i, j);
      if (std::pair(i, j) < std::pair(best.i, best.j) && intersect(i, j)) best = {i, j};
    };
    if (k <= 16) {
      for (std::size_t e = begin; e < end; ++e) {
        const auto be = box(entries_[e].second);
        for (std::size_t f = e + 1; f < end; ++f) {
          consider(entries_[e].second, entries_[f].second, be, box(entries_[f].second));
        }
      }
      return best;
    }
    // Many edges in one cell: sweep them in x.
    std::vector<std::pair<std::array<double, 4>, int>> items;
    items.reserve(k);
    for (std::size_t e = begin; e < end; ++e)
      items.emplace_back(box(entries_[e].second), entries_[e].second);
    std::sort(items.begin(), items.end());
    for (std::size_t e = 0; e < k; ++e) {
      for (std::size_t f = e + 1; f < k && items[f].first[0] <= items[e].first[1]; ++f) {
        consider(items[e].second, items[f].second, items[e].first, items[f].first);
      }
    }
    return best;
  }

  [[nodiscard]] Pair find_intersection() const {
    const std::size_t cells = starts_.size() - 1;
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, cells, 256), Pair{},
        [&](const tbb::blocked_range<std::size_t>& r, Pair best) {
          for (std::size_t c = r.begin(); c != r.end(); ++c) {
            best = Pair::min(best, test_cell(starts_[c], starts_[c + 1]));
          }
          return best;
        },
        Pair::min);
  }

  // Orientation of a simple polygon, exactly: the turn at its lexicographically smallest vertex.
  [[nodiscard]] int orientation(const std::vector<int>& loop) const {
    const int m = int(loop.size());
    int best = 0;
    for (int k = 1; k < m; ++k) {
      const Vec2 &p = uv_[loop[k]], &q = uv_[loop[best]];
      if (p.x() < q.x() || (p.x() == q.x() && p.y() < q.y())) best = k;
    }
    const CGAL::Orientation o = CGAL::orientation(point(loop[(best + m - 1) % m]),
                                                  point(loop[best]), point(loop[(best + 1) % m]));
    return o == CGAL::LEFT_TURN ? 1 : (o == CGAL::RIGHT_TURN ? -1 : 0);
  }

  // Every loop must have winding sum 1 on its left (mesh) side and 0 on its right side.
  [[nodiscard]] bool winding_ok() const {
    const int num_loops = int(loops_.size());
    std::vector<int> sign(num_loops);
    for (int l = 0; l < num_loops; ++l) {
      sign[l] = orientation(loops_[l]);
      if (sign[l] == 0) return false;
    }
    if (num_loops == 1) return sign[0] > 0;
    std::vector<int> seen(segments_.size(), -1);
    std::vector<char> inside(num_loops, 0);
    std::vector<int> touched;
    for (int l = 0; l < num_loops; ++l) {
      // Cast a ray from a vertex of loop l towards +x through the grid row that holds it.
      const Vec2& q = uv_[loops_[l][0]];
      const P2 pq = point(loops_[l][0]);
      const std::int64_t iy = cell(q.y(), oy_);
      auto it = std::lower_bound(entries_.begin(), entries_.end(),
                                 std::pair(key(cell(q.x() - eps_, ox_), iy), INT_MIN));
      const std::uint64_t row_end = key(kMaxCell, iy);
      for (; it != entries_.end() && it->first <= row_end; ++it) {
        const int s = it->second;
        if (seen[s] == l || segments_[s].loop == l) continue;
        seen[s] = l;
        const Vec2 &a = uv_[segments_[s].a], &b = uv_[segments_[s].b];
        if ((a.y() > q.y()) == (b.y() > q.y())) continue;
        const CGAL::Orientation o =
            CGAL::orientation(point(segments_[s].a), point(segments_[s].b), pq);
        if (o == (a.y() < b.y() ? CGAL::LEFT_TURN : CGAL::RIGHT_TURN)) {
          const int j = segments_[s].loop;
          if (!inside[j]) touched.push_back(j);
          inside[j] ^= 1;
        }
      }
      int winding = 0;  // winding number of the other loops around q
      for (int j : touched) {
        if (inside[j]) winding += sign[j];
        inside[j] = 0;
      }
      touched.clear();
      if (winding != (sign[l] > 0 ? 0 : 1)) return false;
    }
    return true;
  }

  static constexpr std::int64_t kMaxCell = (std::int64_t(1) << 31) - 1;

  const std::vector<Vec2>& uv_;
  const std::vector<std::vector<int>>& loops_;
  std::vector<Segment> segments_;
  double h_ = 1.0, eps_ = 0.0, ox_ = 0.0, oy_ = 0.0;
  std::vector<std::pair<std::uint64_t, int>> entries_;  // (cell key, segment), sorted
  std::vector<std::size_t> starts_;                     // first entry of each occupied cell
};

}  // namespace

UvBoundaryCheck check_uv_boundary(const SurfaceMesh& mesh, const std::vector<Vec2>& uv) {
  metrics_detail::check_uv(mesh, uv);
  const std::vector<std::vector<int>> loops = metrics_detail::boundary_loops_left(mesh);
  return BoundaryTester(uv, loops).run();
}

}  // namespace mercator
