// Neighbourhoods of a point cloud, the connectivity graph E and the ordered Delaunay
// neighbourhoods (thesis 2.2.1).
#include <mercator/error.hpp>
#include <mercator/param/boundary.hpp>
#include <mercator/points/neighbourhoods.hpp>

#include "core/parallel.hpp"
#include "points/detail/delaunay_ring.hpp"
#include "points/detail/kd_tree.hpp"

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>
#include <numeric>
#include <string>

namespace mercator {
namespace {

void check_points(std::span<const Vec3> points) {
  if (points.size() < 4)
    throw InputError("a point cloud needs at least 4 points, got " + std::to_string(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite())
      throw InputError("point " + std::to_string(i) +
                       " has a non-finite coordinate; remove it from the cloud");
}

// Directed neighbourhoods N_v (kNN or ball) as CSR rows, one per point. The queries run in the
// tree's leaf order (a cloud's order is often shuffled: lion-head samples are random subsets),
// so consecutive queries share nodes and points in the cache; each row is the same as in any
// order. Rows sorted by id; kNN rows have min(k, n - 1) entries each, written in place.
struct DirectedRows {
  std::vector<int> offsets, ids;
  [[nodiscard]] std::span<const int> of(int v) const {
    return {ids.data() + offsets[v], ids.data() + offsets[v + 1]};
  }
};

DirectedRows directed_neighbourhoods(std::span<const Vec3> points,
                                     const points_detail::KdTree& tree, NeighbourhoodKind kind,
                                     int k, double radius) {
  const int n = static_cast<int>(points.size());
  const std::vector<std::uint32_t>& order = tree.leaf_order();
  struct Buffers {
    std::vector<std::uint32_t> ids;
    std::vector<double> d2;
    std::vector<std::pair<std::uint32_t, double>> hits;
  };
  tbb::enumerable_thread_specific<Buffers> buffers;
  DirectedRows rows;
  if (kind == NeighbourhoodKind::knn) {
    const int width = std::min(k, n - 1);
    rows.offsets.resize(n + 1);
    for (int v = 0; v <= n; ++v) rows.offsets[v] = v * width;
    rows.ids.resize(static_cast<std::size_t>(n) * width);
    core_detail::for_range(
        n,
        [&](const tbb::blocked_range<int>& range) {
          Buffers& b = buffers.local();
          for (int i = range.begin(); i < range.end(); ++i) {
            const int v = static_cast<int>(order[i]);
            tree.nearest(points[v], std::min(k + 1, n), b.ids, b.d2);
            int* row = rows.ids.data() + rows.offsets[v];
            // min(k + 1, n) found, v among them at most once: the row fills up
            int filled = 0;
            for (const std::uint32_t w : b.ids)
              if (static_cast<int>(w) != v && filled < width) row[filled++] = static_cast<int>(w);
            std::sort(row, row + filled);
          }
        },
        1024);
    return rows;
  }
  std::vector<std::vector<int>> lists(n);
  core_detail::for_range(n, [&](const tbb::blocked_range<int>& range) {
    Buffers& b = buffers.local();
    for (int i = range.begin(); i < range.end(); ++i) {
      const int v = static_cast<int>(order[i]);
      tree.within(points[v], radius * radius, b.hits);
      for (const auto& [w, d2] : b.hits)
        if (static_cast<int>(w) != v) lists[v].push_back(static_cast<int>(w));
      std::sort(lists[v].begin(), lists[v].end());
    }
  });
  rows.offsets.assign(n + 1, 0);
  for (int v = 0; v < n; ++v)
    rows.offsets[v + 1] = rows.offsets[v] + static_cast<int>(lists[v].size());
  rows.ids.reserve(rows.offsets[n]);
  for (const auto& l : lists) rows.ids.insert(rows.ids.end(), l.begin(), l.end());
  return rows;
}

// Row starts from row sizes (offsets[v + 1] holds the size of row v on entry).
void sizes_to_offsets(std::vector<int>& offsets) {
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
}

// R_w = {v : w in N_v}, each row sorted: counted and filled with atomic slots, in parallel.
DirectedRows reverse_rows(const DirectedRows& rows) {
  const int n = static_cast<int>(rows.offsets.size()) - 1;
  DirectedRows reverse;
  reverse.offsets.assign(n + 1, 0);
  core_detail::for_range(n, [&](const tbb::blocked_range<int>& range) {
    for (int v = range.begin(); v < range.end(); ++v)
      for (const int w : rows.of(v))
        std::atomic_ref<int>(reverse.offsets[w + 1]).fetch_add(1, std::memory_order_relaxed);
  });
  sizes_to_offsets(reverse.offsets);
  reverse.ids.resize(rows.ids.size());
  std::vector<int> fill(reverse.offsets.begin(), reverse.offsets.end() - 1);
  core_detail::for_range(n, [&](const tbb::blocked_range<int>& range) {
    for (int v = range.begin(); v < range.end(); ++v)
      for (const int w : rows.of(v))
        reverse.ids[std::atomic_ref<int>(fill[w]).fetch_add(1, std::memory_order_relaxed)] = v;
  });
  core_detail::for_range(n, [&](const tbb::blocked_range<int>& range) {
    for (int w = range.begin(); w < range.end(); ++w)
      std::sort(reverse.ids.begin() + reverse.offsets[w],
                reverse.ids.begin() + reverse.offsets[w + 1]);
  });
  return reverse;
}

// The sorted union of two sorted rows, each id once, passed to out(id) in order.
template <class Out>
void merge_rows(std::span<const int> a, std::span<const int> b, const Out& out) {
  std::size_t i = 0, j = 0;
  while (i < a.size() || j < b.size()) {
    const int x = j == b.size() || (i < a.size() && a[i] <= b[j]) ? a[i] : b[j];
    i += i < a.size() && a[i] == x;
    j += j < b.size() && b[j] == x;
    out(x);
  }
}

// E = {[v, w] : w in N_v or v in N_w} as CSR, rows sorted by id: row v of E is the merge of N_v
// (sorted by directed_neighbourhoods) and R_v without duplicates, sized in one parallel pass and
// written in a second.
void symmetrize(const DirectedRows& rows, Neighbourhoods& graph) {
  const int n = static_cast<int>(rows.offsets.size()) - 1;
  const DirectedRows reverse = reverse_rows(rows);
  graph.offsets.assign(n + 1, 0);
  core_detail::for_range(n, [&](const tbb::blocked_range<int>& range) {
    for (int v = range.begin(); v < range.end(); ++v) {
      int size = 0;
      merge_rows(rows.of(v), reverse.of(v), [&](int) { ++size; });
      graph.offsets[v + 1] = size;
    }
  });
  sizes_to_offsets(graph.offsets);
  graph.ids.resize(graph.offsets[n]);
  core_detail::for_range(n, [&](const tbb::blocked_range<int>& range) {
    for (int v = range.begin(); v < range.end(); ++v) {
      int* out = graph.ids.data() + graph.offsets[v];
      merge_rows(rows.of(v), reverse.of(v), [&](int x) { *out++ = x; });
    }
  });
}

Neighbourhoods build(std::span<const Vec3> points, const points_detail::KdTree& tree,
                     NeighbourhoodKind kind, int k, double radius) {
  Neighbourhoods graph;
  graph.kind = kind;
  graph.k = kind == NeighbourhoodKind::knn ? k : 0;
  graph.radius = kind == NeighbourhoodKind::ball ? radius : 0.0;
  symmetrize(directed_neighbourhoods(points, tree, kind, k, radius), graph);
  (void)graph_components(graph, &graph.components);
  return graph;
}

}  // namespace

namespace {

// Root of v's set in a union-find forest whose roots are their sets' smallest ids, halving the
// path on the way (safe under concurrent finds and links: a parent only ever moves to a smaller
// id).
int find_root(std::vector<int>& parent, int v) {
  while (true) {
    const int p = std::atomic_ref<int>(parent[v]).load(std::memory_order_relaxed);
    const int g = std::atomic_ref<int>(parent[p]).load(std::memory_order_relaxed);
    if (p == g) return p;
    int expected = p;
    std::atomic_ref<int>(parent[v]).compare_exchange_weak(expected, g, std::memory_order_relaxed);
    v = g;
  }
}

// Joins the sets of v and w: the larger root is linked under the smaller.
void unite(std::vector<int>& parent, int v, int w) {
  while (true) {
    int a = find_root(parent, v), b = find_root(parent, w);
    if (a == b) return;
    if (a < b) std::swap(a, b);
    int expected = a;  // a is still a root: link it
    if (std::atomic_ref<int>(parent[a]).compare_exchange_strong(expected, b,
                                                                std::memory_order_relaxed))
      return;
    v = a, w = b;
  }
}

}  // namespace

std::vector<int> graph_components(const Neighbourhoods& graph, int* count) {
  const int n = graph.size();
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  core_detail::for_range(n, [&](const tbb::blocked_range<int>& range) {
    for (int v = range.begin(); v < range.end(); ++v)
      for (const int w : graph.of(v))
        if (w < v) unite(parent, v, w);
  });
  // every root is its set's smallest id: numbering the roots in id order numbers the components
  // by smallest point id
  std::vector<int> component(n);
  int next = 0;
  for (int v = 0; v < n; ++v) component[v] = parent[v] == v ? next++ : -1;
  core_detail::for_range(n, [&](const tbb::blocked_range<int>& range) {
    for (int v = range.begin(); v < range.end(); ++v)
      if (component[v] < 0) component[v] = component[find_root(parent, v)];
  });
  if (count) *count = next;
  return component;
}

Neighbourhoods build_neighbourhoods(std::span<const Vec3> points,
                                    const NeighbourhoodOptions& options) {
  check_points(points);
  if (options.kind != NeighbourhoodKind::ball && options.k < 3)
    throw InputError("k = " + std::to_string(options.k) +
                     " nearest neighbours is too few; use k >= 3 (thesis: k = 10)");
  if (options.kind == NeighbourhoodKind::ball && !(options.radius > 0.0))
    throw InputError("the ball radius must be positive, got " + std::to_string(options.radius));
  const points_detail::KdTree tree(points);
  if (options.kind != NeighbourhoodKind::automatic)
    return build(points, tree, options.kind, options.k, options.radius);
  // automatic: kNN adapts to the local density; raise k while E falls apart.
  Neighbourhoods graph;
  for (const int k :
       {options.k, std::max(options.k, 15), std::max(options.k, 20), std::max(options.k, 30)}) {
    if (k != graph.k || graph.offsets.empty())
      graph = build(points, tree, NeighbourhoodKind::knn, k, 0.0);
    if (graph.components == 1) break;
  }
  return graph;
}

namespace points_detail {
namespace {

double cross2(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Andrew's monotone chain: the strictly convex hull of pts, counter-clockwise, as indices.
void convex_hull(const std::vector<Vec2>& pts, std::vector<int>& order, std::vector<int>& hull) {
  const int n = static_cast<int>(pts.size());
  order.resize(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return pts[a].x() < pts[b].x() || (pts[a].x() == pts[b].x() && pts[a].y() < pts[b].y());
  });
  hull.assign(2 * n, 0);
  int h = 0;
  for (int i = 0; i < n; ++i) {  // lower chain
    while (h >= 2 && cross2(pts[hull[h - 2]], pts[hull[h - 1]], pts[order[i]]) <= 0.0) --h;
    hull[h++] = order[i];
  }
  for (int i = n - 2, lower = h + 1; i >= 0; --i) {  // upper chain
    while (h >= lower && cross2(pts[hull[h - 2]], pts[hull[h - 1]], pts[order[i]]) <= 0.0) --h;
    hull[h++] = order[i];
  }
  hull.resize(n > 1 ? h - 1 : n);
}

}  // namespace

bool delaunay_ring(std::span<const Vec3> points, int v, std::span<const int> candidates,
                   std::vector<int>& ring, RingScratch& s) {
  ring.clear();
  if (candidates.empty()) return true;
  // Least-squares plane of v and its neighbours (Prop. 1.3), Fig. 2.3 left.
  s.local.assign(1, points[v]);
  for (const int w : candidates) s.local.push_back(points[w]);
  const LeastSquaresPlane plane = fit_plane(s.local);
  const Vec2 centre = plane.project(points[v]);
  double scale = 0.0;
  for (const int w : candidates)
    scale = std::max(scale, (plane.project(points[w]) - centre).norm());
  // Inversion about v': the empty circles through v' are the supporting lines of the hull of
  // the inverted points and v' (index 0 below); a neighbour projecting onto v' is left out.
  s.inverted.assign(1, Vec2::Zero());
  std::vector<int>& candidate_of = s.candidate_of;  // inverted index -> candidate index
  candidate_of.assign(1, -1);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const Vec2 d = plane.project(points[candidates[i]]) - centre;
    const double d2 = d.squaredNorm();
    if (!(d2 > 1e-24 * scale * scale)) continue;
    s.inverted.push_back(d / d2);
    candidate_of.push_back(static_cast<int>(i));
  }
  if (s.inverted.size() < 3) {  // one neighbour or all on one line through v': an open ring
    for (std::size_t i = 1; i < s.inverted.size(); ++i) ring.push_back(candidates[candidate_of[i]]);
    return true;
  }
  convex_hull(s.inverted, s.order, s.hull);
  const auto origin = std::find(s.hull.begin(), s.hull.end(), 0);
  const bool open = origin != s.hull.end();
  if (open) std::rotate(s.hull.begin(), origin + 1, s.hull.end());  // start after the gap
  for (const int h : s.hull)
    if (h != 0) ring.push_back(candidates[candidate_of[h]]);
  return open;
}

}  // namespace points_detail

DelaunayNeighbourhoods delaunay_neighbourhoods(std::span<const Vec3> points,
                                               const Neighbourhoods& graph) {
  const int n = graph.size();
  if (static_cast<int>(points.size()) != n)
    throw InputError("delaunay_neighbourhoods: " + std::to_string(points.size()) +
                     " points but a graph of " + std::to_string(n) + "; build it on these points");
  // N'_v is a subset of v's row of E: each ring is written into the row's slots, then the rows
  // are packed (no per-point vectors).
  DelaunayNeighbourhoods result;
  result.open.assign(n, 0);
  std::vector<int> slots(graph.ids.size()), sizes(n);
  struct Scratch {
    points_detail::RingScratch ring_scratch;
    std::vector<int> ring;
  };
  tbb::enumerable_thread_specific<Scratch> scratch;
  core_detail::for_range(n, [&](const tbb::blocked_range<int>& range) {
    auto& s = scratch.local();
    for (int v = range.begin(); v < range.end(); ++v) {
      result.open[v] =
          points_detail::delaunay_ring(points, v, graph.of(v), s.ring, s.ring_scratch) ? 1 : 0;
      sizes[v] = static_cast<int>(s.ring.size());
      std::copy(s.ring.begin(), s.ring.end(), slots.begin() + graph.offsets[v]);
    }
  });
  result.offsets.assign(n + 1, 0);
  for (int v = 0; v < n; ++v) result.offsets[v + 1] = result.offsets[v] + sizes[v];
  result.ids.resize(result.offsets[n]);
  core_detail::for_range(n, [&](const tbb::blocked_range<int>& range) {
    for (int v = range.begin(); v < range.end(); ++v)
      std::copy_n(slots.begin() + graph.offsets[v], sizes[v],
                  result.ids.begin() + result.offsets[v]);
  });
  return result;
}

namespace points_detail {
namespace {

// A monotone function of the angle of d != 0 in [0, 2 pi), with values in [0, 4): sorts
// directions by angle without atan2.
double pseudo_angle(const Vec2& d) {
  const double r = d.x() / (std::abs(d.x()) + std::abs(d.y()));
  return d.y() >= 0.0 ? 1.0 - r : 3.0 + r;
}

// The largest angle between angularly consecutive directions (2 pi for fewer than two distinct
// ones): the directions sorted by pseudo_angle, the steps compared by the pseudo-angle of
// (dot, cross), and one atan2 for the largest. Where the pseudo-angle of a step and the
// difference of its ends' pseudo-angles (p(t + pi) = p(t) + 2) disagree across 0, the step is
// a rounding away from 0 or from a full turn.
double largest_gap(std::vector<std::pair<double, Vec2>>& directions) {
  const std::size_t m = directions.size();
  if (m == 0) return 2.0 * std::numbers::pi;
  std::sort(directions.begin(), directions.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });
  double best_key = -1.0;
  Vec2 best = Vec2::Zero();  // (dot, cross) of the largest step
  for (std::size_t i = 0; i < m; ++i) {
    const auto& [pa, a] = directions[i];
    const auto& [pb, b] = directions[(i + 1) % m];
    const double turn = pb - pa + (i + 1 == m ? 4.0 : 0.0);  // in [0, 4]
    const Vec2 step(a.dot(b), a.x() * b.y() - a.y() * b.x());
    double key = step.squaredNorm() > 0.0 ? pseudo_angle(step) : turn;
    if (key > 3.0 && turn < 1.0) key = 0.0;
    if (key < 1.0 && turn > 3.0) key = 4.0;
    if (key > best_key) best_key = key, best = step;
  }
  if (best_key >= 4.0) return 2.0 * std::numbers::pi;
  if (best_key <= 0.0) return 0.0;
  const double angle = std::atan2(best.y(), best.x());
  return angle < 0.0 ? angle + 2.0 * std::numbers::pi : angle;
}

}  // namespace

std::vector<double> largest_angular_gaps(std::span<const Vec3> points,
                                         const Neighbourhoods& graph) {
  const int n = graph.size();
  if (static_cast<int>(points.size()) != n)
    throw InputError("boundary_points: " + std::to_string(points.size()) +
                     " points but a graph of " + std::to_string(n) + "; build it on these points");
  std::vector<double> gaps(n, 2.0 * std::numbers::pi);
  struct Scratch {
    std::vector<Vec3> local;
    std::vector<std::pair<double, Vec2>> directions;  // (pseudo_angle, direction)
  };
  tbb::enumerable_thread_specific<Scratch> scratch;
  core_detail::for_range(n, [&](const tbb::blocked_range<int>& range) {
    auto& s = scratch.local();
    for (int v = range.begin(); v < range.end(); ++v) {
      const auto nv = graph.of(v);
      if (nv.size() < 3) continue;
      s.local.assign(1, points[v]);
      for (const int w : nv) s.local.push_back(points[w]);
      const LeastSquaresPlane plane = fit_plane(s.local);
      const Vec2 centre = plane.project(points[v]);
      s.directions.clear();
      for (const int w : nv) {
        const Vec2 d = plane.project(points[w]) - centre;
        if (d.squaredNorm() > 0.0) s.directions.emplace_back(pseudo_angle(d), d);
      }
      gaps[v] = largest_gap(s.directions);
    }
  });
  return gaps;
}

}  // namespace points_detail

std::vector<std::uint8_t> boundary_points(std::span<const Vec3> points, const Neighbourhoods& graph,
                                          double min_gap) {
  const std::vector<double> gaps = points_detail::largest_angular_gaps(points, graph);
  std::vector<std::uint8_t> boundary(gaps.size(), 0);
  for (std::size_t v = 0; v < gaps.size(); ++v) boundary[v] = gaps[v] >= min_gap ? 1 : 0;
  return boundary;
}

}  // namespace mercator
