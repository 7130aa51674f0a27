// Triangulating point clouds by meshless parameterization (thesis 2.2): duplicates, E, the
// disc's boundary (Floater-Reimers, dividing plane, univariate parameterization), the patch.
#include <mercator/core/polygon_soup.hpp>
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>
#include <mercator/numerics/linear_solver.hpp>
#include <mercator/points/triangulate.hpp>

#include "core/parallel.hpp"
#include "core/stopwatch.hpp"
#include "points/detail/delaunay_ring.hpp"
#include "points/detail/disc_patch.hpp"
#include "points/detail/local_spacing.hpp"
#include "points/detail/mesh_partition.hpp"
#include "points/detail/sphere.hpp"

#include <CGAL/boost/graph/Euler_operations.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_sort.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>
#include <optional>
#include <tuple>

namespace mercator {
namespace {

using Clock = std::chrono::steady_clock;

struct Merged {
  std::vector<Vec3> points;
  std::vector<int> vertex_of_point;
  int merged = 0;
};

// Points within 1e-12 of the bounding box diagonal of an earlier point join it: in id order, a
// point not yet joined keeps its place and takes the points not yet joined whose x lies in
// [x - tolerance, x + tolerance] and that lie within the tolerance of it. Those close pairs are
// found in parallel by scanning the points sorted along the bounding box's longest axis (a
// kd-tree of the whole cloud for this took 7% of the time at 1M points; the longest axis keeps a
// flat cloud's slabs thin); the joining, in id order, visits only the points of a pair. Exact
// copies of a point share its fate under the rule (whoever takes the earliest copy takes the
// others, or the earliest takes them), so they join the earliest copy and only the earliest
// copies are scanned: m copies cost m, not m(m-1)/2 pairs (scanner exports write (0,0,0) for
// every missing return).
Merged merge_duplicates(std::span<const Vec3> input) {
  Merged m;
  Vec3 lo = input[0], hi = input[0];
  for (const Vec3& p : input) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double tolerance = 1e-12 * (hi - lo).norm();
  Eigen::Index axis = 0;
  (hi - lo).maxCoeff(&axis);
  const auto b_axis = (axis + 1) % 3, c_axis = (axis + 2) % 3;
  const auto n = static_cast<std::uint32_t>(input.size());
  // by (axis value, the other coordinates, id): exact copies are adjacent, the earliest first
  struct Key {
    double a, b, c;
    std::uint32_t id;
    bool operator<(const Key& o) const {
      return std::tie(a, b, c, id) < std::tie(o.a, o.b, o.c, o.id);
    }
  };
  std::vector<Key> keys(n);
  core_detail::for_range(n, [&](const tbb::blocked_range<std::uint32_t>& range) {
    for (std::uint32_t i = range.begin(); i < range.end(); ++i)
      keys[i] = {input[i][axis], input[i][b_axis], input[i][c_axis], i};
  });
  tbb::parallel_sort(keys.begin(), keys.end());  // ids make the keys unique: one result
  std::vector<int> taken_by(n, -1);              // the earlier point that took a point, by id
  // the earliest copies by axis value; a later copy is taken by its earliest (with a tolerance
  // of 0 nothing is within it, not even a copy)
  std::vector<std::pair<double, std::uint32_t>> sorted;
  sorted.reserve(n);
  for (std::uint32_t k = 0; k < n; ++k) {
    const Key& key = keys[k];
    if (k > 0 && tolerance > 0.0 && key.a == keys[k - 1].a && key.b == keys[k - 1].b &&
        key.c == keys[k - 1].c)
      taken_by[key.id] = static_cast<int>(sorted.back().second);
    else
      sorted.emplace_back(key.a, key.id);
  }
  std::vector<Key>().swap(keys);
  const auto heads = static_cast<std::uint32_t>(sorted.size());
  // i takes j: j's x in i's window, and the distance below the tolerance
  const auto takes = [&](std::uint32_t i, std::uint32_t j) {
    const double x = input[i].x(), y = input[j].x();
    return y >= x - tolerance && y <= x + tolerance &&
           (input[j] - input[i]).squaredNorm() < tolerance * tolerance;
  };
  // pairs a < b (by id) of earliest copies either of which may take the other; the scan's window
  // of 2 tolerances holds every pair closer than one tolerance, rounded
  tbb::enumerable_thread_specific<std::vector<std::pair<std::uint32_t, std::uint32_t>>> found;
  core_detail::for_range(
      tolerance > 0.0 ? heads : 0, [&](const tbb::blocked_range<std::uint32_t>& range) {
        auto& pairs = found.local();
        for (std::uint32_t k = range.begin(); k < range.end(); ++k)
          for (std::uint32_t l = k + 1;
               l < heads && sorted[l].first <= sorted[k].first + 2 * tolerance; ++l) {
            const auto [a, b] = std::minmax(sorted[k].second, sorted[l].second);
            if (takes(a, b) || takes(b, a)) pairs.emplace_back(a, b);
          }
      });
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;  // both ways, by id
  for (const auto& part : found)
    for (const auto& [a, b] : part) {
      pairs.emplace_back(a, b);
      pairs.emplace_back(b, a);
    }
  std::sort(pairs.begin(), pairs.end());
  for (std::size_t first = 0; first < pairs.size();) {
    const std::uint32_t i = pairs[first].first;
    std::size_t last = first;
    while (last < pairs.size() && pairs[last].first == i) ++last;
    if (taken_by[i] < 0)
      for (std::size_t q = first; q < last; ++q)
        if (const std::uint32_t j = pairs[q].second; j > i && taken_by[j] < 0 && takes(i, j))
          taken_by[j] = static_cast<int>(i);
    first = last;
  }
  m.vertex_of_point.resize(n);
  m.points.reserve(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    if (taken_by[i] >= 0) {
      m.vertex_of_point[i] = m.vertex_of_point[taken_by[i]];
      ++m.merged;
    } else {
      m.vertex_of_point[i] = static_cast<int>(m.points.size());
      m.points.push_back(input[i]);
    }
  }
  return m;
}

double bounding_diagonal(std::span<const Vec3> points, std::span<const int> ids) {
  if (ids.empty()) return 0.0;
  Vec3 lo = points[ids[0]], hi = lo;
  for (const int v : ids) {
    lo = lo.cwiseMin(points[v]);
    hi = hi.cwiseMax(points[v]);
  }
  return (hi - lo).norm();
}

// Floater-Reimers boundary points (thesis 2.2.2): `seed` is their component in E of the largest
// extent (bounding box diagonal); `loop` is the seed grown by the candidates at most two steps
// in E from it. In a random subset of a surface the true boundary is sparse (its points are
// rarely each other's k nearest), so it falls apart into pieces in E, and interior points with
// a wide angular gap form clusters; counting points picked such a cluster (lion-head loop3 100k
// sample: pieces of 89, 39, 26 points; 1M: 181, 67, 56), the extent picks a piece of the true
// boundary, and two steps join its pieces (213 and 631 points) while an interior cluster stays
// small. Growing only from the seed keeps noise from percolating (sphere_20k: 10% candidates).
// `steps` joins the loop's points that are at most two steps apart in E (rows of the others
// empty): the graph its order is found in.
struct BoundarySet {
  std::vector<int> seed, loop;
  Neighbourhoods steps;
};
BoundarySet boundary_set(std::span<const Vec3> points, const Neighbourhoods& graph,
                         const std::vector<std::uint8_t>& open) {
  const int n = graph.size();
  std::vector<std::uint8_t> seen(n, 0);
  std::vector<int> current, stack;
  BoundarySet set;
  double best_extent = -1.0;
  for (int s = 0; s < n; ++s) {
    if (!open[s] || seen[s]) continue;
    current.clear();
    stack.assign(1, s);
    seen[s] = 1;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      current.push_back(v);
      for (const int w : graph.of(v))
        if (open[w] && !seen[w]) {
          seen[w] = 1;
          stack.push_back(w);
        }
    }
    if (const double extent = bounding_diagonal(points, current); extent > best_extent) {
      best_extent = extent;
      set.seed = current;
    }
  }
  std::vector<std::uint8_t> in(n, 0);
  for (const int v : set.seed) in[v] = 1;
  set.loop = set.seed;
  for (std::size_t i = 0; i < set.loop.size(); ++i)
    for (const int w : graph.of(set.loop[i]))
      for (const int x : graph.of(w))
        for (const int y : {w, x})
          if (open[y] && !in[y]) {
            in[y] = 1;
            set.loop.push_back(y);
          }
  std::sort(set.seed.begin(), set.seed.end());
  std::sort(set.loop.begin(), set.loop.end());
  set.steps.offsets.assign(n + 1, 0);
  std::vector<int> row;
  for (int v = 0, next = 0; v < n; ++v) {
    if (next < static_cast<int>(set.loop.size()) && set.loop[next] == v) {
      ++next;
      row.clear();
      for (const int w : graph.of(v))
        for (const int x : graph.of(w))
          for (const int y : {w, x})
            if (in[y] && y != v) row.push_back(y);
      std::sort(row.begin(), row.end());
      row.erase(std::unique(row.begin(), row.end()), row.end());
      set.steps.ids.insert(set.steps.ids.end(), row.begin(), row.end());
    }
    set.steps.offsets[v + 1] = static_cast<int>(set.steps.ids.size());
  }
  return set;
}

// Univariate meshless parameterization (thesis 2.2.2) of the points `half` between its ends a
// (lambda 0) and b (lambda 1): chord-length weights over E restricted to the half. The points
// without a path in that graph to a or b are left out. Returns the half's points by lambda.
std::vector<int> order_half(std::span<const Vec3> points, const Neighbourhoods& graph,
                            const std::vector<int>& half, int a, int b) {
  std::vector<int> local_of_sorted(half.size());
  auto local = [&](int g) {
    const auto it = std::lower_bound(half.begin(), half.end(), g);
    return it != half.end() && *it == g ? static_cast<int>(it - half.begin()) : -1;
  };
  const int n = static_cast<int>(half.size());
  std::vector<std::uint8_t> reached(n, 0);
  std::vector<int> stack{local(a), local(b)};
  reached[stack[0]] = reached[stack[1]] = 1;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (const int w : graph.of(half[v]))
      if (const int l = local(w); l >= 0 && !reached[l]) {
        reached[l] = 1;
        stack.push_back(l);
      }
  }
  std::vector<int> free_index(n, -1), free_ids;
  for (int v = 0; v < n; ++v)
    if (reached[v] && half[v] != a && half[v] != b) {
      free_index[v] = static_cast<int>(free_ids.size());
      free_ids.push_back(v);
    }
  const int m = static_cast<int>(free_ids.size());
  std::vector<double> lambda(n, 0.0);
  lambda[local(b)] = 1.0;
  if (m > 0) {
    std::vector<Eigen::Triplet<double>> entries;
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(m, 1);
    for (int r = 0; r < m; ++r) {
      const int v = free_ids[r];
      double diag = 0.0;
      for (const int w : graph.of(half[v])) {
        const int l = local(w);
        if (l < 0 || !reached[l]) continue;
        const double c = 1.0 / std::max((points[w] - points[half[v]]).norm(), 1e-300);
        diag += c;
        if (free_index[l] >= 0)
          entries.emplace_back(r, free_index[l], -c);
        else
          rhs(r, 0) += c * lambda[l];
      }
      entries.emplace_back(r, r, diag);
    }
    SparseMatrix A(m, m);
    A.setFromTriplets(entries.begin(), entries.end());
    SolverOptions solver;
    solver.symmetric = true;
    const LinearSolveResult x = solve_linear(A, rhs, solver);
    for (int r = 0; r < m; ++r) lambda[free_ids[r]] = x.x(r, 0);
  }
  std::vector<int> order;
  for (int v = 0; v < n; ++v)
    if (reached[v] && half[v] != a && half[v] != b) order.push_back(v);
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return lambda[x] < lambda[y]; });
  for (int& v : order) v = half[v];
  return order;
}

// Orders the boundary points: the dividing plane through their centroid, spanned by the normal
// and the minor axis of their least-squares plane, splits them into two halves; the ends a and b
// (in both halves) are where the plane meets the boundary: of the points within `band` of the
// plane, the extremes along the major axis (the nearest points to the plane if none is that
// close). Each half is ordered by the univariate parameterization; the loop runs a, the first
// half, b, the second half backwards.
std::vector<int> order_boundary(std::span<const Vec3> points, const Neighbourhoods& graph,
                                const std::vector<int>& boundary) {
  std::vector<Vec3> pts;
  for (const int v : boundary) pts.push_back(points[v]);
  const LeastSquaresPlane plane = fit_plane(pts);
  double band = 0.0;  // twice the mean distance to the nearest boundary neighbour in E
  for (const int v : boundary) {
    double nearest = 0.0;
    for (const int w : graph.of(v)) {
      const double d = (points[w] - points[v]).norm();
      if (nearest == 0.0 || d < nearest) nearest = d;
    }
    band += 2.0 * nearest / static_cast<double>(boundary.size());
  }
  auto end_point = [&](double side) {
    int best = -1, nearest = -1;
    double best_s = 0.0, nearest_t = 1e300;
    for (const int v : boundary) {
      const Vec2 st = plane.project(points[v]);
      if (side * st.x() <= 0.0) continue;
      if (std::abs(st.y()) < nearest_t) nearest_t = std::abs(st.y()), nearest = v;
      if (std::abs(st.y()) <= band && (best < 0 || side * st.x() > best_s))
        best_s = side * st.x(), best = v;
    }
    return best >= 0 ? best : nearest;
  };
  const int a = end_point(-1.0), b = end_point(1.0);
  if (a < 0 || b < 0 || a == b)
    throw TopologyError(
        "the boundary points cannot be split by a dividing plane; give "
        "--topology sphere or larger --neighbours");
  std::vector<int> upper, lower;
  for (const int v : boundary) {
    const double t = plane.project(points[v]).y();
    if (v == a || v == b || t >= 0.0) upper.push_back(v);
    if (v == a || v == b || t < 0.0) lower.push_back(v);
  }
  std::vector<int> loop{a};
  for (const int v : order_half(points, graph, upper, a, b)) loop.push_back(v);
  loop.push_back(b);
  const auto back = order_half(points, graph, lower, a, b);
  loop.insert(loop.end(), back.rbegin(), back.rend());
  return loop;
}

// The cloud is a disc when the seed of its boundary set (8 points or more) spans at least a fifth
// of the cloud's bounding box diagonal and a quarter of its points (at least 4) pass the strict
// Floater-Reimers test (v' on its local hull). Interior clusters and the rings of unevenly sampled
// closed clouds are local (measured, extent / diagonal: sphere_20k 0.13, sphere966 0.12 with none
// of its 34 points on the hull, elephant 0.05) where a boundary spans the surface (lion-head 0.62,
// its 100k and 1M samples 0.47 and 0.37, three_peaks 0.88); unlike a count of points this does
// not shrink against the cloud as it grows.
bool looks_like_disc(std::span<const Vec3> points, const std::vector<double>& gaps,
                     const std::vector<int>& seed) {
  std::vector<int> all(points.size());
  std::iota(all.begin(), all.end(), 0);
  const double extent = bounding_diagonal(points, seed);
  if (seed.size() < 8 || !(extent > 0.0) || extent < 0.2 * bounding_diagonal(points, all))
    return false;
  std::size_t on_hull = 0;
  for (const int v : seed) on_hull += gaps[v] >= std::numbers::pi;
  return on_hull >= std::max<std::size_t>(4, seed.size() / 4);
}

Vec3 position(const SurfaceMesh& mesh, Vertex v) {
  const Point3& p = mesh.point(v);
  return {p.x(), p.y(), p.z()};
}
double angle_at(const Vec3& apex, const Vec3& p, const Vec3& q) {
  const Vec3 a = p - apex, b = q - apex;
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// The two triangles (a, b, c) and (b, a, d) of an interior edge e = (a, b), h from a to b and
// g = opposite(h); nullopt for a border edge.
struct EdgeQuad {
  Halfedge h, g;
  Vertex vc, vd;
  Vec3 a, b, c, d;
};
std::optional<EdgeQuad> interior_quad(const SurfaceMesh& mesh, Edge e) {
  if (mesh.is_border(e)) return std::nullopt;
  const Halfedge h = mesh.halfedge(e), g = mesh.opposite(h);
  const Vertex vc = mesh.target(mesh.next(h)), vd = mesh.target(mesh.next(g));
  return EdgeQuad{h,
                  g,
                  vc,
                  vd,
                  position(mesh, mesh.source(h)),
                  position(mesh, mesh.target(h)),
                  position(mesh, vc),
                  position(mesh, vd)};
}
// The quad's edge may be flipped: c != d, and a and b keep valence 3 or more.
bool flippable(const SurfaceMesh& mesh, const EdgeQuad& q) {
  return q.vc != q.vd && mesh.degree(mesh.source(q.h)) > 3 && mesh.degree(mesh.target(q.h)) > 3;
}
std::optional<EdgeQuad> flippable_quad(const SurfaceMesh& mesh, Edge e) {
  std::optional<EdgeQuad> quad = interior_quad(mesh, e);
  if (quad && !flippable(mesh, *quad)) return std::nullopt;
  return quad;
}

// The angles at c and d opposite the edge ab sum to more than pi + 1e-12 (not locally Delaunay):
// sin(gamma + delta) below -1e-12, from the sines and cosines of the two angles scaled by their
// sides' lengths (no atan2: this runs on every edge).
bool opposite_angles_exceed_pi(const EdgeQuad& q) {
  const Vec3 ca = q.a - q.c, cb = q.b - q.c, da = q.a - q.d, db = q.b - q.d;
  const double sin_c = ca.cross(cb).norm(), cos_c = ca.dot(cb);  // times |ca| |cb|
  const double sin_d = da.cross(db).norm(), cos_d = da.dot(db);  // times |da| |db|
  const double scale =
      std::sqrt(ca.squaredNorm() * cb.squaredNorm() * da.squaredNorm() * db.squaredNorm());
  return sin_c * cos_d + cos_c * sin_d < -1e-12 * scale;
}

// The lifted triangulation made locally Delaunay in 3D by edge flips: an edge whose two opposite
// angles (in the lifted triangles) sum to more than pi is flipped when the flip lowers that sum,
// keeps both new triangles on the side of the old pair's normal (no fold) and creates no
// existing edge. The parameter-domain Delaunay triangulation is Delaunay in the plane only;
// where the map compresses (steep peaks, creases) it joins points that are far apart in 3D, and
// these flips bring such long edges down to short ones before the edge swaps of 2.3. At most
// 10 flips per edge. Returns the flips done.
std::size_t delaunay_flips_3d(SurfaceMesh& mesh) {
  std::vector<Edge> stack(mesh.edges().begin(), mesh.edges().end());
  std::vector<std::uint8_t> queued(mesh.number_of_edges(), 1);
  const std::size_t cap = 10 * mesh.number_of_edges();
  std::size_t flips = 0;
  while (!stack.empty() && flips < cap) {
    const Edge e = stack.back();
    stack.pop_back();
    queued[e.idx()] = 0;
    const std::optional<EdgeQuad> quad = interior_quad(mesh, e);
    if (!quad || !opposite_angles_exceed_pi(*quad) || !flippable(mesh, *quad)) continue;
    const auto& [h, g, vc, vd, a, b, c, d] = *quad;
    const double before = angle_at(c, a, b) + angle_at(d, a, b);
    if (angle_at(a, c, d) + angle_at(b, c, d) >= before) continue;
    const Vec3 old_normal = (b - a).cross(c - a).normalized() + (a - b).cross(d - b).normalized();
    const Vec3 n1 = (a - c).cross(d - c), n2 = (d - c).cross(b - c);  // (c, a, d), (c, d, b)
    if (n1.dot(old_normal) <= 0.0 || n2.dot(old_normal) <= 0.0 || n1.dot(n2) <= 0.0) continue;
    if (CGAL::halfedge(vc, vd, mesh).second) continue;
    CGAL::Euler::flip_edge(h, mesh);
    ++flips;
    for (const Halfedge k : {mesh.next(h), mesh.prev(h), mesh.next(g), mesh.prev(g)})
      if (const Edge f = mesh.edge(k); !queued[f.idx()]) {
        queued[f.idx()] = 1;
        stack.push_back(f);
      }
  }
  return flips;
}

Vec3 face_normal(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = (b - a).cross(c - a);
  const double l = n.norm();
  return l > 0.0 ? Vec3(n / l) : Vec3(Vec3::Zero());
}
Vec3 face_normal(const SurfaceMesh& mesh, Halfedge h) {
  return face_normal(position(mesh, mesh.source(h)), position(mesh, mesh.target(h)),
                     position(mesh, mesh.target(mesh.next(h))));
}
// Two unit normals of neighbouring triangles fold when they differ by more than 120 degrees.
bool folds(const Vec3& n1, const Vec3& n2) {
  return n1.dot(n2) < -0.5;
}

// Per edge index: its two triangles fold. The face normals once each, both loops in parallel.
std::vector<std::uint8_t> folded_edge_flags(const SurfaceMesh& mesh) {
  std::vector<Vec3> normal(mesh.num_faces());
  core_detail::for_range(
      static_cast<int>(normal.size()),
      [&](const tbb::blocked_range<int>& range) {
        for (int f = range.begin(); f < range.end(); ++f)
          normal[f] =
              face_normal(mesh, mesh.halfedge(Face(static_cast<SurfaceMesh::size_type>(f))));
      },
      4096);
  std::vector<std::uint8_t> folded(mesh.num_edges(), 0);
  core_detail::for_range(
      static_cast<int>(folded.size()),
      [&](const tbb::blocked_range<int>& range) {
        for (int i = range.begin(); i < range.end(); ++i) {
          const Edge e(static_cast<SurfaceMesh::size_type>(i));
          if (mesh.is_border(e)) continue;
          const Halfedge h = mesh.halfedge(e);
          folded[i] = folds(normal[mesh.face(h).idx()], normal[mesh.face(mesh.opposite(h)).idx()]);
        }
      },
      4096);
  return folded;
}

int folded_edges(const SurfaceMesh& mesh) {
  const std::vector<std::uint8_t> folded = folded_edge_flags(mesh);
  return static_cast<int>(std::count(folded.begin(), folded.end(), 1));
}

// Fold repair by edge flips: the edge ab of triangles (a, b, c), (b, a, d) is flipped to cd when
// that lowers the number of folded edges among ab and the quad's four sides (so the count of
// folds in the mesh falls with every flip and the loop ends), creating no existing edge, no
// vertex of valence below 3 and no zero-area triangle. Candidates: the folded edges and the
// sides of their quads, again after every flip. Returns the flips done.
std::size_t repair_folds(SurfaceMesh& mesh) {
  auto outer_normal = [&](Halfedge k) {  // normal of the face across k, zero on the border
    const Halfedge o = mesh.opposite(k);
    return mesh.is_border(o) ? Vec3(Vec3::Zero()) : face_normal(mesh, o);
  };
  std::vector<Edge> stack;
  std::vector<std::uint8_t> queued(mesh.number_of_edges(), 0);
  auto push_quad = [&](Edge e) {
    const Halfedge h = mesh.halfedge(e), g = mesh.opposite(h);
    for (const Halfedge k : {h, mesh.next(h), mesh.prev(h), g, mesh.next(g), mesh.prev(g)})
      if (const Edge f = mesh.edge(k); !queued[f.idx()]) {
        queued[f.idx()] = 1;
        stack.push_back(f);
      }
  };
  const std::vector<std::uint8_t> folded = folded_edge_flags(mesh);
  for (const Edge e : mesh.edges())
    if (folded[e.idx()]) push_quad(e);
  std::size_t flips = 0;
  while (!stack.empty()) {
    const Edge e = stack.back();
    stack.pop_back();
    queued[e.idx()] = 0;
    const std::optional<EdgeQuad> quad = flippable_quad(mesh, e);
    if (!quad) continue;
    const auto& [h, g, vc, vd, a, b, c, d] = *quad;
    const Vec3 n_abc = face_normal(a, b, c), n_bad = face_normal(b, a, d);
    const Vec3 n_adc = face_normal(a, d, c), n_dbc = face_normal(d, b, c);
    if (n_adc.isZero() || n_dbc.isZero()) continue;
    // the quad's sides: (b, c) and (c, a) of face abc, (a, d) and (d, b) of face bad
    const std::array<Vec3, 4> side{outer_normal(mesh.next(h)), outer_normal(mesh.prev(h)),
                                   outer_normal(mesh.next(g)), outer_normal(mesh.prev(g))};
    auto count = [&](const Vec3& t1, const Vec3& t2, const Vec3& bc, const Vec3& ca, const Vec3& ad,
                     const Vec3& db) {
      int n = folds(t1, t2);
      const Vec3* inner[4] = {&bc, &ca, &ad, &db};
      for (int k = 0; k < 4; ++k) n += folds(side[k], *inner[k]);  // zero normal: no fold
      return n;
    };
    const int before = count(n_abc, n_bad, n_abc, n_abc, n_bad, n_bad);
    const int after = count(n_adc, n_dbc, n_dbc, n_adc, n_adc, n_dbc);
    if (after >= before || CGAL::halfedge(vc, vd, mesh).second) continue;
    CGAL::Euler::flip_edge(h, mesh);
    ++flips;
    push_quad(e);
  }
  return flips;
}

// The height field of the seed's own loop (connected in E: each step of it must be an edge of
// E), nullopt when the projection is no valid disc or the seed cannot be ordered.
std::optional<points_detail::HeightFieldTriangulation> height_field(std::span<const Vec3> points,
                                                                    const Neighbourhoods& graph,
                                                                    const BoundarySet& set,
                                                                    const std::vector<int>& loop) {
  if (set.loop.size() == set.seed.size())
    return points_detail::triangulate_height_field(points, graph, loop);
  try {
    return points_detail::triangulate_height_field(points, graph,
                                                   order_boundary(points, graph, set.seed));
  } catch (const TopologyError&) {
    return std::nullopt;
  }
}

// The ordered loop is the boundary of a disc: it runs along a boundary, at most 20 times as long
// as its extent (the loop's bounding diagonal), and the cloud reaches no farther across its
// least-squares plane than 1.2 times that extent; a cloud that reaches farther is a tube whose
// end was sampled without a cap (closed). Measured, length / extent: the discs of
// ../shared/data/meshes 2.2-2.8 (a circle 2.2, a square 2.8), lion-head's 10x uneven sample 13,
// elk 29 (closed, genus 1: the candidates of its thin legs and antlers, taken for one loop,
// zigzag across the cloud). The cloud's reach along the plane's normal / extent: the discs
// 0.17-0.55, lion-head 0.83, its 100k sample 0.82, hand 1.44 (closed: its flat wrist is 8 points
// with large triangles and nothing inside, the loop its rim).
bool loop_bounds_a_disc(std::span<const Vec3> points, const std::vector<int>& loop) {
  double length = 0.0;
  std::vector<Vec3> rim;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    length += (points[loop[(i + 1) % loop.size()]] - points[loop[i]]).norm();
    rim.push_back(points[loop[i]]);
  }
  const double extent = bounding_diagonal(points, loop);
  const LeastSquaresPlane plane = fit_plane(rim);
  double lo = 0.0, hi = 0.0;
  for (const Vec3& p : points) {
    const double h = (p - plane.centroid).dot(plane.normal);
    lo = std::min(lo, h);
    hi = std::max(hi, h);
  }
  return length <= 20.0 * extent && hi - lo <= 1.2 * extent;
}

constexpr const char* kTakenForClosed =
    "the boundary candidates' ordered loop bounds no disc (more than 20 times as long as its "
    "extent, or the cloud reaches more than 1.2 times that across its plane): the cloud was taken "
    "for closed";

// Thesis 2.2.2: the ordered Floater-Reimers boundary, then one patch of all points; nullopt for
// an automatic choice whose loop bounds no disc (the cloud is then closed).
std::optional<std::vector<std::array<int, 3>>> disc_triangles(std::span<const Vec3> points,
                                                              const Neighbourhoods& graph,
                                                              const BoundarySet& boundary_set,
                                                              const TriangulateOptions& options,
                                                              PointTriangulation& result) {
  const auto t = Clock::now();
  const std::vector<int>& boundary = boundary_set.loop;
  if (boundary.size() < 3)
    throw TopologyError("found " + std::to_string(boundary.size()) +
                        " boundary points (Floater-Reimers); the cloud looks closed: use "
                        "--topology sphere");
  const std::vector<int> loop = order_boundary(points, boundary_set.steps, boundary);
  if (options.topology == CloudTopology::automatic && !loop_bounds_a_disc(points, loop)) {
    result.seconds.boundary += seconds_since(t);
    return std::nullopt;
  }
  result.boundary_points = static_cast<int>(loop.size());
  if (loop.size() < boundary.size())
    result.warnings.push_back(std::to_string(boundary.size() - loop.size()) +
                              " boundary candidates off the ordered loop were kept as interior "
                              "points");
  result.seconds.boundary += seconds_since(t);

  if (options.height_field)
    if (auto field = height_field(points, graph, boundary_set, loop)) {
      result.height_field = true;
      result.boundary_points = static_cast<int>(field->loop.size());
      result.uv = std::move(field->uv);
      result.seconds.delaunay = seconds_since(t);
      return std::move(field->triangles);
    }
  std::vector<int> all(points.size());
  std::iota(all.begin(), all.end(), 0);
  BoundaryOptions boundary_map;
  boundary_map.map = options.boundary;
  const points_detail::PatchTriangulation patch = points_detail::triangulate_disc_patch(
      points, graph, all, loop, options.weights, boundary_map);
  result.seconds.parameterize = patch.seconds_parameterize;
  result.seconds.delaunay = patch.seconds_delaunay;
  for (const auto& w : patch.warnings) result.warnings.push_back(w);
  result.uv = patch.uv;  // patch = all points in order
  return patch.triangles;
}

// What repaired_closed_surface changed, for the warning ("" when nothing).
std::string repair_note(const points_detail::SurfaceRepair& r) {
  if (!r.any()) return "";
  std::string note = ", repaired: ";
  if (r.dropped_faces > 0)
    note += std::to_string(r.dropped_faces) + " faces of loose pieces, non-manifold fans, " +
            "unfillable holes or cut handles removed (their points joined their nearest region)" +
            (r.filled_holes > 0 ? "; " : "");
  if (r.filled_holes > 0)
    note += std::to_string(r.filled_holes) + " holes of up to " + std::to_string(r.largest_hole) +
            " points filled";
  if (r.cut_handles > 0)
    note += "; " + std::to_string(r.cut_handles) + " false handles (tunnels thinner than the " +
            "sampling) cut";
  return note;
}

// Closed clouds over their advancing-front surface (thesis 2.2.3 over a base of any genus): its
// disc regions are the patches (points_detail::triangulate_over_surface); a base mesh of genus
// >= 1 seeds one region per triangle (at its centroid), else regions of about 100 points.
points_detail::SphereTriangulation surface_triangles(std::span<const Vec3> points,
                                                     const Neighbourhoods& graph,
                                                     const points_detail::SphereOptions& o,
                                                     const points_detail::ClosedSurface& surface,
                                                     PointTriangulation& result) {
  points_detail::SurfacePartitionOptions partition{.seed = o.seed};
  for (const auto& t : o.base_triangles)
    partition.seed_points.push_back((points[t[0]] + points[t[1]] + points[t[2]]) / 3.0);
  points_detail::SphereTriangulation sphere =
      points_detail::triangulate_over_surface(points, graph, surface, o.weights, partition);
  result.base_genus = surface.genus;
  result.surface_base = true;
  sphere.warnings.insert(sphere.warnings.begin(),
                         "the points' advancing-front surface (genus " +
                             std::to_string(surface.genus) + repair_note(surface.repair) +
                             ") was cut into " + std::to_string(sphere.patches) + " disc patches");
  return sphere;
}

// A tetrahedron's partition of a cloud of handles closes over them with triangles much larger
// than the sampling (elephant, genus 3: 4.9% of the edges longer than 3 times the local spacing
// of their points, genus 0); the right ones stay local (bunny00 1.0%, sphere_20k's noise 0.54%,
// hand 0.31%, fandisk 0.22%; oni, genus 0, 3.8%: its surface has no handle either).
constexpr double kLongEdgeRatio = 3.0, kLongEdgeShare = 0.02;

// The share of the triangles' edges (each counted from both of its triangles) longer than
// kLongEdgeRatio times the mean local spacing of their points.
double long_edge_share(std::span<const Vec3> points, const Neighbourhoods& graph,
                       const std::vector<std::array<int, 3>>& triangles) {
  const std::vector<double> spacing = points_detail::local_spacing(points, graph);
  std::size_t long_edges = 0;
  for (const auto& f : triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = f[k], b = f[(k + 1) % 3];
      long_edges +=
          (points[a] - points[b]).norm() > kLongEdgeRatio * 0.5 * (spacing[a] + spacing[b]);
    }
  return triangles.empty() ? 0.0 : double(long_edges) / double(3 * triangles.size());
}

// The tetrahedron's triangulation, or where too many of its edges are long (long_edge_share),
// the disc regions of the points' advancing-front surface when that can be closed with genus >= 1.
points_detail::SphereTriangulation unless_too_coarse(std::span<const Vec3> points,
                                                     const Neighbourhoods& graph,
                                                     const points_detail::SphereOptions& o,
                                                     points_detail::SphereTriangulation sphere,
                                                     PointTriangulation& result) {
  const double share = long_edge_share(points, graph, sphere.triangles);
  if (share <= kLongEdgeShare) return sphere;
  const std::optional<points_detail::ClosedSurface> surface =
      points_detail::advancing_front_surface(points, graph);
  if (!surface || surface->genus == 0) return sphere;  // no handle to keep: the sphere stands
  points_detail::SphereTriangulation over_surface;
  try {
    over_surface = surface_triangles(points, graph, o, *surface, result);
  } catch (const SolverError&) {
    return sphere;
  }
  over_surface.warnings.insert(over_surface.warnings.begin(),
                               std::to_string(int(std::lround(100.0 * share))) +
                                   "% of the tetrahedron partition's edges are longer than " +
                                   std::to_string(int(kLongEdgeRatio)) +
                                   " times the local spacing (handles closed over)");
  return over_surface;
}

// Thesis 2.2.3: base mesh, paths, partition, patches (points_detail::triangulate_sphere), or the
// disc regions of the points' advancing-front surface: for a given base of genus >= 1, and
// automatically when no tetrahedron partitions the cloud (genus >= 1, or paths that wall a base
// edge in), or when its partition closes over handles (unless_too_coarse). The surface is made
// only then: on noisy shells it tunnels and tears, and its repair
// is slow (sphere_20k: 30 CPU s, genus 117, where the tetrahedron takes 1).
std::vector<std::array<int, 3>> sphere_triangles(std::span<const Vec3> points,
                                                 const Neighbourhoods& graph,
                                                 const TriangulateOptions& options,
                                                 PointTriangulation& result) {
  const auto t = Clock::now();
  points_detail::SphereOptions o;
  auto merged_id = [&](int input_id) {
    if (input_id < 0 || input_id >= result.input_points)
      throw InputError("base point id " + std::to_string(input_id) + " is out of range (0.." +
                       std::to_string(result.input_points - 1) + ")");
    return result.vertex_of_point[input_id];
  };
  for (const int id : options.base_ids) o.base_ids.push_back(merged_id(id));
  for (const auto& f : options.base_triangles)
    o.base_triangles.push_back({merged_id(f[0]), merged_id(f[1]), merged_id(f[2])});
  o.weights = options.weights;
  o.seed = options.seed;
  const int base_genus = o.base_triangles.empty()
                             ? 0
                             : points_detail::base_mesh_genus(o.base_triangles, int(points.size()));
  const bool automatic = o.base_ids.empty() && o.base_triangles.empty();
  points_detail::SphereTriangulation sphere;
  if (base_genus > 0) {
    const std::optional<points_detail::ClosedSurface> surface =
        points_detail::advancing_front_surface(points, graph,
                                               base_genus);  // no cut below the base's
    if (!surface || surface->genus != base_genus)
      throw InputError("the base mesh has genus " + std::to_string(base_genus) +
                       " but CGAL's advancing-front surface of the points " +
                       (surface
                            ? "has genus " + std::to_string(surface->genus)
                            : std::string("has no closed manifold piece left after its repair")) +
                       "; give a base of the cloud's genus, or none (--base auto)");
    sphere = surface_triangles(points, graph, o, *surface, result);
  } else {
    try {
      sphere = points_detail::triangulate_sphere(points, graph, o);
      if (automatic) sphere = unless_too_coarse(points, graph, o, std::move(sphere), result);
    } catch (const SolverError& e) {
      if (!automatic) throw;
      const std::optional<points_detail::ClosedSurface> surface =
          points_detail::advancing_front_surface(points, graph);
      if (!surface)
        throw SolverError(std::string(e.what()) +
                          " (CGAL's advancing front of the points has no closed manifold piece "
                          "left after its repair either)");
      sphere = surface_triangles(points, graph, o, *surface, result);
      sphere.warnings.insert(sphere.warnings.begin(), "no tetrahedron partitions the cloud");
    }
  }
  result.base_ids = sphere.base_ids;
  result.patches = sphere.patches;
  for (const auto& w : sphere.warnings) result.warnings.push_back(w);
  result.seconds.sphere = seconds_since(t);
  return std::move(sphere.triangles);
}

}  // namespace

std::string to_string(CloudTopology t) {
  switch (t) {
    case CloudTopology::automatic:
      return "auto";
    case CloudTopology::disc:
      return "disc";
    case CloudTopology::sphere:
      return "sphere";
  }
  return "auto";
}

CloudTopology cloud_topology_from_string(const std::string& name) {
  for (const auto t : {CloudTopology::automatic, CloudTopology::disc, CloudTopology::sphere})
    if (name == to_string(t)) return t;
  throw InputError("unknown topology '" + name + "'; use disc, sphere or auto");
}

namespace {

PointTriangulation triangulate_once(std::span<const Vec3> input,
                                    const TriangulateOptions& options) {
  const auto t_start = Clock::now();
  auto report = [&](const std::string& stage, double f) {
    if (options.progress) options.progress(stage, f);
  };
  if (input.size() < 4)
    throw InputError("a point cloud needs at least 4 points, got " + std::to_string(input.size()));
  for (std::size_t i = 0; i < input.size(); ++i)
    if (!input[i].allFinite())
      throw InputError("point " + std::to_string(i) +
                       " has a non-finite coordinate; remove it from the cloud");
  PointTriangulation result;
  result.input_points = static_cast<int>(input.size());

  auto t = Clock::now();
  Merged merged = merge_duplicates(input);
  result.merged_points = merged.merged;
  result.vertex_of_point = std::move(merged.vertex_of_point);
  if (merged.merged > 0)
    result.warnings.push_back(std::to_string(merged.merged) +
                              " duplicate points (within 1e-12 of the bounding box diagonal) "
                              "were merged");
  const std::span<const Vec3> points(merged.points);
  if (points.size() < 4)
    throw InputError("the cloud has " + std::to_string(points.size()) +
                     " distinct points; at least 4 are needed");
  result.seconds.merge = seconds_since(t);
  report("neighbourhoods", 0.05);

  t = Clock::now();
  const Neighbourhoods graph = build_neighbourhoods(points, options.neighbourhoods);
  result.neighbourhood_kind = graph.kind;
  result.k = graph.k;
  result.radius = graph.radius;
  const int components = graph.components;  // counted by build_neighbourhoods
  if (components > 1)
    throw InputError("the connectivity graph of the points has " + std::to_string(components) +
                     " components; use larger neighbourhoods (a larger k or radius)");
  result.seconds.neighbourhoods = seconds_since(t);
  report("boundary", 0.2);

  t = Clock::now();
  // one pass of the gaps for the candidates (boundary_points' default 0.7 pi) and the hull test
  const std::vector<double> gaps = points_detail::largest_angular_gaps(points, graph);
  std::vector<std::uint8_t> candidates(gaps.size(), 0);
  for (std::size_t v = 0; v < gaps.size(); ++v) candidates[v] = gaps[v] >= 0.7 * std::numbers::pi;
  const BoundarySet boundary = boundary_set(points, graph, candidates);
  result.boundary_candidates =
      static_cast<int>(std::count(candidates.begin(), candidates.end(), 1));
  CloudTopology topology = options.topology;
  if (topology == CloudTopology::automatic)
    topology =
        looks_like_disc(points, gaps, boundary.seed) ? CloudTopology::disc : CloudTopology::sphere;
  auto refuse = [&](const std::string& why) {
    if (options.refuse_closed)
      throw TopologyError("the points sample a closed surface (" + why + ")");
  };
  if (topology == CloudTopology::sphere)
    refuse("no boundary loop spans a fifth of the bounding box diagonal");
  result.seconds.boundary = seconds_since(t);
  std::optional<std::vector<std::array<int, 3>>> disc;
  if (topology == CloudTopology::disc) {
    disc = disc_triangles(points, graph, boundary, options, result);
    if (!disc) {
      refuse("the boundary candidates' ordered loop bounds no disc");
      topology = CloudTopology::sphere;
      result.warnings.emplace_back(kTakenForClosed);
    }
  }
  result.topology = topology;
  const std::vector<std::array<int, 3>> triangles =
      disc ? std::move(*disc) : sphere_triangles(points, graph, options, result);
  report("mesh", 0.9);

  t = Clock::now();
  result.non_manifold_edges =
      points_detail::non_manifold_edges(triangles, static_cast<int>(points.size()));
  if (result.non_manifold_edges > 0)
    throw TopologyError(std::to_string(result.non_manifold_edges) +
                        " edges of the triangulation are in three or more triangles; please "
                        "report this cloud");
  SurfaceMesh& mesh = result.mesh;
  mesh.reserve(static_cast<SurfaceMesh::size_type>(points.size()),
               static_cast<SurfaceMesh::size_type>(3 * triangles.size() / 2 + points.size()),
               static_cast<SurfaceMesh::size_type>(triangles.size()));
  for (const Vec3& p : points) mesh.add_vertex(Point3(p.x(), p.y(), p.z()));
  for (const auto& f : triangles)
    if (mesh.add_face(Vertex(f[0]), Vertex(f[1]), Vertex(f[2])) == SurfaceMesh::null_face())
      throw TopologyError("triangle (" + std::to_string(f[0]) + ", " + std::to_string(f[1]) + ", " +
                          std::to_string(f[2]) +
                          ") would make the mesh non-manifold; please report this cloud");
  // A height field's projection is one-to-one: its Delaunay triangulation is kept as it is (the
  // flips and swaps would cut its coarsely sampled peaks: three_peaks F2 209 against 256 of its
  // own mesh, 2.0% of the diagonal off it against 0.6%).
  const bool post_process = !result.height_field;
  if (options.delaunay_flips && post_process) result.delaunay_flips = delaunay_flips_3d(mesh);
  if (options.repair_folds && post_process) result.fold_flips = repair_folds(mesh);
  result.seconds.mesh = seconds_since(t);
  if (options.optimize && post_process) {
    report("optimize", 0.95);
    t = Clock::now();
    EdgeSwapOptions swap_options;
    swap_options.functional = *options.optimize;
    result.swaps = optimize_edge_swaps(mesh, swap_options);
    for (const auto& w : result.swaps.warnings) result.warnings.push_back(w);
    result.seconds.optimize = seconds_since(t);
  }
  if (options.repair_folds && options.optimize && post_process)
    result.fold_flips += repair_folds(mesh);
  result.folded_edges = folded_edges(mesh);
  if (const int folds = result.folded_edges; folds > 0)
    result.warnings.push_back(std::to_string(folds) +
                              " edges fold by more than 120 degrees between their triangles; "
                              "try larger neighbourhoods");
  result.seconds.total = seconds_since(t_start);
  report("done", 1.0);
  return result;
}

}  // namespace

// Automatic neighbourhoods: a closed cloud whose triangulation still folds at a few places (at
// most 1% of the edges) is triangulated again with k + 2 nearest neighbours, and the one with
// fewer folded edges is kept (fandisk: k = 10 leaves 2 folds and a seam of edges 3-5% of the
// diagonal long, 1.3% off its mesh; k = 12 no fold, 0.05%). Many folds are noise (sphere_20k:
// 3289 of 62 994 edges), which another k does not remove.
PointTriangulation triangulate_points(std::span<const Vec3> input,
                                      const TriangulateOptions& options) {
  PointTriangulation first = triangulate_once(input, options);
  if (options.neighbourhoods.kind != NeighbourhoodKind::automatic ||
      first.topology != CloudTopology::sphere || first.folded_edges == 0 ||
      first.folded_edges > static_cast<int>(first.mesh.number_of_edges() / 100))  // noise
    return first;
  TriangulateOptions retry = options;
  retry.neighbourhoods = {NeighbourhoodKind::knn, first.k + 2, 0.0};
  retry.topology = CloudTopology::sphere;
  try {
    PointTriangulation second = triangulate_once(input, retry);
    if (second.folded_edges >= first.folded_edges) {
      first.seconds.total += second.seconds.total;  // the retry's time counts
      return first;
    }
    second.warnings.insert(second.warnings.begin(),
                           "with k = " + std::to_string(first.k) + " nearest neighbours " +
                               std::to_string(first.folded_edges) +
                               " edges folded; k = " + std::to_string(second.k) + " was used (" +
                               std::to_string(second.folded_edges) + " folds)");
    if (std::find(first.warnings.begin(), first.warnings.end(), kTakenForClosed) !=
        first.warnings.end())  // the retry was asked for the sphere
      second.warnings.insert(second.warnings.begin(), kTakenForClosed);
    second.seconds.total += first.seconds.total;
    return second;
  } catch (const Error&) {  // the first result stands
    return first;
  }
}

}  // namespace mercator
