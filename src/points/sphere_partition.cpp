// Base mesh, shortest paths and the partition of a point cloud into disc patches for spherical
// topology (thesis 2.2.3, Fig. 2.7-2.10, 2.14).
#include "core/stopwatch.hpp"
#include "points/detail/sphere.hpp"

#include <mercator/error.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <random>
#include <utility>

namespace mercator::points_detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kNoPath = -1;    // path_of: the point is on no path
constexpr int kBasePath = -2;  // path_of: the point is a base vertex

bool contains(std::span<const int> ids, int v) {
  return std::find(ids.begin(), ids.end(), v) != ids.end();
}

struct ShortestPaths {
  std::vector<double> dist;
  std::vector<int> prev;
};

//! Dijkstra in E with Euclidean edge lengths from `sources`; the edge u -> w is used only when
//! edge_ok(u, w). Stops once `target` (if >= 0) is settled. Ties settle the smaller id first.
ShortestPaths dijkstra(std::span<const Vec3> points, const Neighbourhoods& graph,
                       std::span<const int> sources, const std::function<bool(int, int)>& edge_ok,
                       int target = -1) {
  const int n = graph.size();
  ShortestPaths sp{std::vector<double>(n, kInf), std::vector<int>(n, -1)};
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  for (int s : sources) {
    sp.dist[s] = 0.0;
    queue.emplace(0.0, s);
  }
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (d > sp.dist[u]) continue;
    if (u == target) break;
    for (int w : graph.of(u)) {
      if (!edge_ok(u, w)) continue;
      const double nd = d + (points[u] - points[w]).norm();
      if (nd < sp.dist[w]) {
        sp.dist[w] = nd;
        sp.prev[w] = u;
        queue.emplace(nd, w);
      }
    }
  }
  return sp;
}

//! The path from the Dijkstra source to `target`, source first; empty when unreachable.
std::vector<int> trace_path(const ShortestPaths& sp, int target) {
  if (sp.dist[target] == kInf) return {};
  std::vector<int> path;
  for (int v = target; v >= 0; v = sp.prev[v]) path.push_back(v);
  std::reverse(path.begin(), path.end());
  return path;
}

int count_components(const Neighbourhoods& graph) {
  const int n = graph.size();
  std::vector<char> seen(n, 0);
  std::vector<int> stack;
  int count = 0;
  for (int s = 0; s < n; ++s) {
    if (seen[s]) continue;
    ++count;
    seen[s] = 1;
    stack.push_back(s);
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      for (int w : graph.of(u))
        if (!seen[w]) seen[w] = 1, stack.push_back(w);
    }
  }
  return count;
}

void check_input(std::span<const Vec3> points, const Neighbourhoods& graph) {
  if (points.size() < 4)
    throw InputError("sphere triangulation: " + std::to_string(points.size()) +
                     " points; give at least 4");
  if (graph.size() != int(points.size()))
    throw InputError("sphere triangulation: the connectivity graph has " +
                     std::to_string(graph.size()) + " points, the cloud " +
                     std::to_string(points.size()) + "; build it from the same points");
  if (const int c = count_components(graph); c > 1)
    throw InputError("sphere triangulation: the connectivity graph has " + std::to_string(c) +
                     " components; use more neighbours (larger K or R)");
}

// ------------------------------------------------------------------ base mesh

std::string base_error(const std::string& what) {
  return "sphere triangulation: the base mesh " + what +
         "; give a closed, connected, consistently oriented genus-0 triangle mesh over point ids "
         "(or four point ids for a tetrahedron)";
}

//! The tetrahedron on four points, oriented so that its normals point outwards (thesis Fig. 2.8).
std::vector<std::array<int, 3>> tetrahedron(std::span<const Vec3> points, std::array<int, 4> v) {
  const Vec3 &a = points[v[0]], &b = points[v[1]], &c = points[v[2]], &d = points[v[3]];
  if ((b - a).cross(c - a).dot(d - a) < 0.0) std::swap(v[2], v[3]);
  return {{v[0], v[2], v[1]}, {v[0], v[1], v[3]}, {v[0], v[3], v[2]}, {v[1], v[2], v[3]}};
}

//! Connected components of a base mesh given by its vertex links.
int base_components(const std::map<int, std::vector<std::pair<int, int>>>& links) {
  std::map<int, int> seen;
  int parts = 0;
  for (const auto& [start, link] : links) {
    if (seen.count(start)) continue;
    ++parts;
    std::vector<int> stack{start};
    seen[start] = parts;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (const auto& [b, c] : links.at(v))
        for (const int w : {b, c})
          if (!seen.count(w)) {
            seen[w] = parts;
            stack.push_back(w);
          }
    }
  }
  return parts;
}

}  // namespace

int base_mesh_genus(const std::vector<std::array<int, 3>>& triangles, int point_count) {
  std::map<std::pair<int, int>, int> directed;
  std::map<int, std::vector<std::pair<int, int>>> links;  // vertex -> link edges
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3], c = t[(k + 2) % 3];
      if (a < 0 || a >= point_count)
        throw InputError("sphere triangulation: base vertex " + std::to_string(a) +
                         " is no point id (0.." + std::to_string(point_count - 1) + ")");
      if (a == b) throw InputError(base_error("has a triangle with a repeated corner"));
      if (++directed[{a, b}] > 1)
        throw InputError(base_error("uses edge (" + std::to_string(a) + ", " + std::to_string(b) +
                                    ") twice in the same direction"));
      links[a].emplace_back(b, c);
    }
  }
  for (const auto& [e, count] : directed)
    if (!directed.count({e.second, e.first}))
      throw InputError(base_error("is open at edge (" + std::to_string(e.first) + ", " +
                                  std::to_string(e.second) + ")"));
  for (const auto& [v, link] : links) {  // the link of each vertex is one cycle
    std::map<int, int> next(link.begin(), link.end());
    int u = link.front().first, steps = 0;
    do {
      u = next[u];
      ++steps;
    } while (u != link.front().first && steps <= int(link.size()));
    if (steps != int(link.size()))
      throw InputError(base_error("is not manifold at vertex " + std::to_string(v)));
  }
  const int vertices = int(links.size()), edges = int(directed.size()) / 2;
  if (const int parts = base_components(links); parts != 1)
    throw InputError(base_error("has " + std::to_string(parts) + " components"));
  return (2 - (vertices - edges + int(triangles.size()))) / 2;
}

namespace {

std::vector<std::array<int, 3>> base_from_options(std::span<const Vec3> points,
                                                  const Neighbourhoods& graph,
                                                  const SphereOptions& options) {
  const int n = int(points.size());
  if (!options.base_triangles.empty()) {
    // another genus: paths in E keep no base edge order around a vertex (2.2.3)
    if (const int g = base_mesh_genus(options.base_triangles, n); g != 0)
      throw InputError("sphere triangulation: the base mesh has genus " + std::to_string(g) +
                       "; the paths need genus 0 (triangulate_points seeds the regions of the "
                       "points' advancing-front surface with a base of higher genus)");
    return options.base_triangles;
  }
  std::vector<int> ids = options.base_ids;
  if (ids.empty()) ids = farthest_point_base(points, graph, 4, options.seed);
  if (ids.size() != 4)
    throw InputError("sphere triangulation: " + std::to_string(ids.size()) +
                     " base ids; give four point ids for a tetrahedron, or a base mesh");
  for (int v : ids)
    if (v < 0 || v >= n)
      throw InputError("sphere triangulation: base id " + std::to_string(v) +
                       " is no point id (0.." + std::to_string(n - 1) + ")");
  std::vector<int> sorted = ids;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
    throw InputError("sphere triangulation: base ids repeat a point; give four distinct ids");
  return tetrahedron(points, {ids[0], ids[1], ids[2], ids[3]});
}

std::vector<int> vertices_of(const std::vector<std::array<int, 3>>& triangles) {
  std::vector<int> v;
  for (const auto& t : triangles) v.insert(v.end(), t.begin(), t.end());
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

std::vector<std::array<int, 2>> edges_of(const std::vector<std::array<int, 3>>& triangles) {
  std::vector<std::array<int, 2>> edges;
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      if (a < b) edges.push_back({a, b});
    }
  std::sort(edges.begin(), edges.end());
  return edges;
}

std::vector<int> base_neighbours(const std::vector<std::array<int, 3>>& triangles, int v) {
  std::vector<int> nb;
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k)
      if (t[k] == v) nb.push_back(t[(k + 1) % 3]);
  std::sort(nb.begin(), nb.end());
  return nb;
}

std::size_t common_prefix(const std::vector<int>& a, const std::vector<int>& b) {
  std::size_t k = 0;
  while (k < a.size() && k < b.size() && a[k] == b[k]) ++k;
  return k;
}

//! Fig. 2.14: the point where the three shortest paths from base vertex v to its base neighbours
//! stop coinciding (v itself when they leave v in three directions).
int divergence_point(std::span<const Vec3> points, const Neighbourhoods& graph, int v,
                     const std::vector<int>& targets, const std::vector<char>& is_base) {
  const int source[] = {v};
  const auto sp =
      dijkstra(points, graph, source, [&](int u, int) { return u == v || !is_base[u]; });
  std::vector<std::vector<int>> p;
  for (int t : targets) {
    p.push_back(trace_path(sp, t));
    if (p.back().empty()) return v;
  }
  // all three share [0, k): omit those edges (Fig. 2.14 b, c); then two may share more (a).
  const std::size_t k = std::min(common_prefix(p[0], p[1]), common_prefix(p[0], p[2]));
  int w = p[0][k - 1];
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j)
      if (const std::size_t shared = common_prefix(p[i], p[j]); shared > k) w = p[i][shared - 1];
  return is_base[w] ? v : w;
}

//! Moves base vertices of valence 3 to where their paths diverge (Fig. 2.14); returns the moves.
int move_coincident_base_vertices(std::span<const Vec3> points, const Neighbourhoods& graph,
                                  std::vector<std::array<int, 3>>& triangles) {
  std::vector<char> is_base(points.size(), 0);
  for (int v : vertices_of(triangles)) is_base[v] = 1;
  int moves = 0;
  for (int v : vertices_of(triangles)) {
    int current = v;
    for (int round = 0; round < 3; ++round) {
      const std::vector<int> targets = base_neighbours(triangles, current);
      if (targets.size() != 3) break;
      const int w = divergence_point(points, graph, current, targets, is_base);
      if (w == current) break;
      for (auto& t : triangles)
        for (int& c : t)
          if (c == current) c = w;
      is_base[current] = 0;
      is_base[w] = 1;
      current = w;
    }
    moves += current != v;
  }
  return moves;
}

// ------------------------------------------------------------------ paths

double cross2(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

//! True when the segments ab and cd cross properly (each separates the other's ends).
bool segments_cross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = cross2(b - a, c - a), d2 = cross2(b - a, d - a);
  const double d3 = cross2(d - c, a - c), d4 = cross2(d - c, b - c);
  return d1 * d2 < 0.0 && d3 * d4 < 0.0;
}

//! Which path each point is on and, for interior path points, their path neighbours and the
//! local frame (least-squares tangent plane) that tells the two sides of the path apart.
struct PathMarks {
  std::vector<int> path_of;
  std::vector<std::array<int, 2>> along;  // previous and next point on the path
  std::vector<Vec3> axis1, axis2;         // tangent-plane basis; axis2 = normal x tangent

  bool on_path(int v) const { return path_of[v] != kNoPath; }

  Vec2 project(std::span<const Vec3> points, int u, const Vec3& x) const {
    return {axis1[u].dot(x - points[u]), axis2[u].dot(x - points[u])};
  }

  //! True when the edge (p, q) jumps over a path: in the tangent plane of an interior path point
  //! u next to p or q, pq crosses one of the path segments at u.
  bool crosses(std::span<const Vec3> points, const Neighbourhoods& graph, int p, int q) const {
    for (int x : {p, q})
      for (int u : graph.of(x)) {
        if (path_of[u] < 0) continue;
        const Vec2 a = project(points, u, points[p]), b = project(points, u, points[q]);
        const Vec2 prev = project(points, u, points[along[u][0]]);
        const Vec2 next = project(points, u, points[along[u][1]]);
        if (segments_cross(a, b, prev, Vec2::Zero()) || segments_cross(a, b, Vec2::Zero(), next))
          return true;
      }
    return false;
  }
};

//! Normal of the least-squares plane of v and its neighbours up to two rings in E (one ring of
//! k nearest points can be nearly collinear on scan-line data).
Vec3 least_squares_normal(std::span<const Vec3> points, const Neighbourhoods& graph, int v) {
  std::vector<int> ids{v};
  for (int w : graph.of(v)) ids.push_back(w);
  const std::size_t first_ring = ids.size();
  for (std::size_t i = 1; i < first_ring; ++i)
    for (int x : graph.of(ids[i])) ids.push_back(x);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  Vec3 mean = Vec3::Zero();
  for (int w : ids) mean += points[w];
  mean /= double(ids.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int w : ids) cov += (points[w] - mean) * (points[w] - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  return eig.eigenvectors().col(0);
}

void mark_path(std::span<const Vec3> points, const Neighbourhoods& graph,
               const std::vector<int>& path, int e, PathMarks& marks) {
  Vec3 previous_normal = Vec3::Zero();
  for (std::size_t i = 1; i + 1 < path.size(); ++i) {
    const int u = path[i];
    marks.path_of[u] = e;
    marks.along[u] = {path[i - 1], path[i + 1]};
    Vec3 normal = least_squares_normal(points, graph, u);
    if (normal.dot(previous_normal) < 0.0) normal = -normal;  // one orientation along the path
    previous_normal = normal;
    // the path's direction over a few points: graph paths zigzag
    const std::size_t back = i >= 3 ? i - 3 : 0, ahead = std::min(i + 3, path.size() - 1);
    Vec3 tangent = points[path[ahead]] - points[path[back]];
    tangent = (tangent - tangent.dot(normal) * normal).normalized();
    marks.axis1[u] = tangent;
    marks.axis2[u] = normal.cross(tangent);
  }
}

//! Shortest path from a to b that avoids other base vertices, the earlier paths and the edges
//! that jump over them.
std::vector<int> path_around(std::span<const Vec3> points, const Neighbourhoods& graph, int a,
                             int b, const PathMarks& marks) {
  const int source[] = {a};
  const auto edge_ok = [&](int u, int w) {
    if (u != a && marks.on_path(u)) return false;  // base vertices are no way through
    if (w != b && marks.on_path(w)) return false;
    if (marks.on_path(u) || marks.on_path(w)) return true;
    return !marks.crosses(points, graph, u, w);
  };
  return trace_path(dijkstra(points, graph, source, edge_ok, b), b);
}

//! One path per base edge, shortest base edges first; paths share only common ends.
std::vector<std::vector<int>> trace_paths(std::span<const Vec3> points, const Neighbourhoods& graph,
                                          const std::vector<std::array<int, 2>>& edges,
                                          PathMarks& marks) {
  std::vector<int> order(edges.size());
  std::iota(order.begin(), order.end(), 0);
  const auto length = [&](int e) { return (points[edges[e][0]] - points[edges[e][1]]).norm(); };
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return length(x) < length(y); });
  std::vector<std::vector<int>> paths(edges.size());
  for (int e : order) {
    const auto [a, b] = edges[e];
    paths[e] = path_around(points, graph, a, b, marks);
    if (paths[e].empty())
      throw SolverError("sphere triangulation: no path in E from base point " + std::to_string(a) +
                        " to " + std::to_string(b) +
                        " around the other paths; choose other base points or more neighbours");
    mark_path(points, graph, paths[e], e, marks);
  }
  return paths;
}

// ------------------------------------------------------------------ partition (Fig. 2.9, 2.10)

struct Band {
  std::vector<int> rings;  // rings from the nearest path point (0 on a path), -1 beyond
  std::vector<int> label;  // the path (edge index) of that nearest path point, -1 for a base one
};

//! V'_B grown by `count` rings of E around the paths (Fig. 2.9 a, 2.10 b).
Band grow_band(const Neighbourhoods& graph, const PathMarks& marks, int count) {
  const int n = graph.size();
  Band band{std::vector<int>(n, -1), std::vector<int>(n, -1)};
  std::vector<int> front;
  for (int v = 0; v < n; ++v)
    if (marks.on_path(v)) {
      band.rings[v] = 0;
      band.label[v] = std::max(marks.path_of[v], -1);
      front.push_back(v);
    }
  for (int ring = 1; ring <= count; ++ring) {
    std::vector<int> next;
    for (int u : front)
      for (int w : graph.of(u))
        if (band.rings[w] < 0) {
          band.rings[w] = ring;
          band.label[w] = band.label[u];
          next.push_back(w);
        }
    front = std::move(next);
  }
  return band;
}

//! Components of E' (E without the edges at V'_B, Fig. 2.9 b): id per point, -1 in the band.
std::vector<int> components_outside(const Neighbourhoods& graph, const Band& band, int& count) {
  const int n = graph.size();
  std::vector<int> comp(n, -1);
  std::vector<int> stack;
  count = 0;
  for (int s = 0; s < n; ++s) {
    if (band.rings[s] >= 0 || comp[s] >= 0) continue;
    comp[s] = count;
    stack.push_back(s);
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      for (int w : graph.of(u))
        if (band.rings[w] < 0 && comp[w] < 0) comp[w] = count, stack.push_back(w);
    }
    ++count;
  }
  return comp;
}

//! Picks the component of E' that lies in each base triangle: the one that touches all three of
//! its paths most, and no other path as much. Empty when some triangle gets none.
std::vector<int> match_components(const Neighbourhoods& graph, const Band& band,
                                  const std::vector<int>& comp, int comps,
                                  const std::vector<std::array<int, 3>>& face_edges, int edges) {
  // touches[c][e]: edges of E from component c to band points nearest to path e
  std::vector<std::vector<int>> touches(comps, std::vector<int>(edges, 0));
  for (int v = 0; v < graph.size(); ++v) {
    if (comp[v] < 0) continue;
    for (int w : graph.of(v))
      if (band.rings[w] >= 0 && band.label[w] >= 0) ++touches[comp[v]][band.label[w]];
  }
  struct Candidate {
    int score, comp, face;
  };
  std::vector<Candidate> candidates;
  for (int c = 0; c < comps; ++c)
    for (int f = 0; f < int(face_edges.size()); ++f) {
      int inside_min = std::numeric_limits<int>::max(), inside_max = 0, outside_max = 0;
      for (int e = 0; e < edges; ++e) {
        const bool own = contains(face_edges[f], e);
        if (own) inside_min = std::min(inside_min, touches[c][e]);
        (own ? inside_max : outside_max) = std::max(own ? inside_max : outside_max, touches[c][e]);
      }
      if (inside_min > 0 && 2 * outside_max <= inside_max) candidates.push_back({inside_min, c, f});
    }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& x, const Candidate& y) { return x.score > y.score; });
  std::vector<int> face_comp(face_edges.size(), -1), comp_face(comps, -1);
  for (const auto& c : candidates)
    if (face_comp[c.face] < 0 && comp_face[c.comp] < 0) {
      face_comp[c.face] = c.comp;
      comp_face[c.comp] = c.face;
    }
  if (std::find(face_comp.begin(), face_comp.end(), -1) != face_comp.end()) return {};
  return comp_face;
}

//! A base triangle with one of the paths `touched` (0 when they are all base points).
int triangle_with_path(const std::vector<std::array<int, 3>>& face_edges,
                       const std::vector<int>& touched) {
  for (int e : touched)
    for (int f = 0; f < int(face_edges.size()); ++f)
      if (e >= 0 && contains(face_edges[f], e)) return f;
  return 0;
}

//! Rounds in which every point without a patch takes the patch of its closest neighbour that
//! has one (`allowed` says which may give theirs), each round deciding on the previous one.
void join_closest_neighbours(std::span<const Vec3> points, const Neighbourhoods& graph,
                             const PathMarks& marks, const std::vector<char>& allowed,
                             std::vector<int>& face) {
  const int n = graph.size();
  std::vector<char> giver = allowed;
  std::vector<std::pair<int, int>> decided;
  do {
    decided.clear();
    for (int v = 0; v < n; ++v) {
      if (face[v] >= 0 || marks.on_path(v)) continue;
      int best = -1;
      double best_d = kInf;
      for (int w : graph.of(v)) {
        if (!giver[w]) continue;
        const double d = (points[v] - points[w]).squaredNorm();
        if (d < best_d && !marks.crosses(points, graph, v, w)) best = w, best_d = d;
      }
      if (best >= 0) decided.emplace_back(v, face[best]);
    }
    for (const auto& [v, f] : decided) face[v] = f, giver[v] = 1;
  } while (!decided.empty());
}

//! Fig. 2.9 c, 2.10 d: the points outside the components of E' are given back to the patches
//! from the components outwards, each taking the patch of its closest neighbour that has one
//! (never over a path). Points walled in by paths alone join a triangle of a path they touch.
std::vector<int> regrow(std::span<const Vec3> points, const Neighbourhoods& graph,
                        const PathMarks& marks, const std::vector<int>& seed_face,
                        const std::vector<std::array<int, 3>>& face_edges) {
  const int n = graph.size();
  std::vector<int> face = seed_face;
  std::vector<char> has_face(n, 0);
  for (int v = 0; v < n; ++v) has_face[v] = face[v] >= 0;
  join_closest_neighbours(points, graph, marks, has_face, face);
  // pockets: points off the paths that no seed reaches
  std::vector<int> stack;
  for (int s = 0; s < n; ++s) {
    if (marks.on_path(s) || face[s] >= 0) continue;
    std::vector<int> pocket{s}, touched;
    face[s] = -2;
    stack.push_back(s);
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      for (int w : graph.of(u)) {
        if (marks.on_path(w))
          touched.push_back(marks.path_of[w]);
        else if (face[w] == -1)
          face[w] = -2, pocket.push_back(w), stack.push_back(w);
      }
    }
    const int target = triangle_with_path(face_edges, touched);
    for (int v : pocket) face[v] = target;
  }
  return face;
}

std::vector<int> loop_of(const std::array<int, 3>& t, const std::vector<std::array<int, 2>>& edges,
                         const std::vector<std::vector<int>>& paths) {
  std::vector<int> loop;
  for (int k = 0; k < 3; ++k) {
    const int a = t[k], b = t[(k + 1) % 3];
    const auto it = std::lower_bound(edges.begin(), edges.end(),
                                     std::array<int, 2>{std::min(a, b), std::max(a, b)});
    const std::vector<int>& path = paths[it - edges.begin()];
    if (a < b)
      loop.insert(loop.end(), path.begin(), path.end() - 1);
    else
      loop.insert(loop.end(), path.rbegin(), path.rend() - 1);
  }
  return loop;
}

std::vector<std::array<int, 3>> edges_of_faces(const std::vector<std::array<int, 3>>& triangles,
                                               const std::vector<std::array<int, 2>>& edges) {
  std::vector<std::array<int, 3>> face_edges(triangles.size());
  for (std::size_t f = 0; f < triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = triangles[f][k], b = triangles[f][(k + 1) % 3];
      face_edges[f][k] = int(std::lower_bound(edges.begin(), edges.end(),
                                              std::array<int, 2>{std::min(a, b), std::max(a, b)}) -
                             edges.begin());
    }
  return face_edges;
}

}  // namespace

std::vector<int> farthest_point_base(std::span<const Vec3> points, const Neighbourhoods& graph,
                                     int count, std::uint64_t seed) {
  check_input(points, graph);
  const int n = graph.size();
  if (count > n)
    throw InputError("sphere triangulation: " + std::to_string(count) + " base points of " +
                     std::to_string(n) + "; give more points");
  const auto all = [](int, int) { return true; };
  std::mt19937_64 rng(seed);
  const int start[] = {int(rng() % std::uint64_t(n))};
  std::vector<double> dist = dijkstra(points, graph, start, all).dist;
  std::vector<int> base;
  while (int(base.size()) < count) {
    const int far = int(std::max_element(dist.begin(), dist.end()) - dist.begin());
    if (base.empty()) std::fill(dist.begin(), dist.end(), kInf);
    base.push_back(far);
    const int source[] = {far};
    const auto sp = dijkstra(points, graph, source, all);
    for (int v = 0; v < n; ++v) dist[v] = std::min(dist[v], sp.dist[v]);
  }
  return base;
}

SpherePartition partition_sphere(std::span<const Vec3> points, const Neighbourhoods& graph,
                                 const SphereOptions& options) {
  check_input(points, graph);
  const int n = int(points.size());
  SpherePartition part;
  auto clock = std::chrono::steady_clock::now();
  part.base_triangles = base_from_options(points, graph, options);
  if (options.move_coincident_base_vertices) {
    part.moved_base = move_coincident_base_vertices(points, graph, part.base_triangles);
    if (part.moved_base > 0)
      part.warnings.push_back(std::to_string(part.moved_base) +
                              " base points moved to where their shortest paths diverge (thesis "
                              "Fig. 2.14)");
  }
  part.base_ids = vertices_of(part.base_triangles);
  part.base_edges = edges_of(part.base_triangles);
  part.seconds.base = seconds_since(clock);

  clock = std::chrono::steady_clock::now();
  PathMarks marks{std::vector<int>(n, kNoPath), std::vector<std::array<int, 2>>(n, {-1, -1}),
                  std::vector<Vec3>(n, Vec3::Zero()), std::vector<Vec3>(n, Vec3::Zero())};
  for (int v : part.base_ids) marks.path_of[v] = kBasePath;
  part.paths = trace_paths(points, graph, part.base_edges, marks);
  part.seconds.paths = seconds_since(clock);

  clock = std::chrono::steady_clock::now();
  const auto face_edges = edges_of_faces(part.base_triangles, part.base_edges);
  const int edges = int(part.base_edges.size());
  std::vector<int> seed_face;
  Band band;
  for (int rings = 1; rings <= std::max(1, options.max_band_rings) && seed_face.empty(); ++rings) {
    band = grow_band(graph, marks, rings);
    int comps = 0;
    const std::vector<int> comp = components_outside(graph, band, comps);
    const std::vector<int> comp_face =
        match_components(graph, band, comp, comps, face_edges, edges);
    if (comp_face.empty()) continue;
    part.band_rings = rings;
    seed_face.assign(n, -1);
    for (int v = 0; v < n; ++v)
      if (comp[v] >= 0) seed_face[v] = comp_face[comp[v]];
  }
  if (seed_face.empty())
    throw SolverError(
        "sphere triangulation: the paths do not cut E into one region per base triangle "
        "(grown by up to " +
        std::to_string(options.max_band_rings) +
        " rings); choose other base points or fewer neighbours");
  part.patch_of = regrow(points, graph, marks, seed_face, face_edges);
  for (const auto& t : part.base_triangles)
    part.boundaries.push_back(loop_of(t, part.base_edges, part.paths));
  part.seconds.partition = seconds_since(clock);
  return part;
}

}  // namespace mercator::points_detail
