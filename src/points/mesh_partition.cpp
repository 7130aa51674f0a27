// Closed clouds of any genus (thesis 2.2.3; the method "extends to a base of any genus"): the
// points' advancing-front surface cut into disc regions, each region's loop and points a patch of
// the meshless parameterization (2.2.2), the patches merged along their shared loops.
#include "points/detail/mesh_partition.hpp"
#include "core/stopwatch.hpp"
#include "points/detail/kd_tree.hpp"
#include "points/detail/local_spacing.hpp"

#include <mercator/core/polygon_soup.hpp>
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>
#include <mercator/param/boundary.hpp>

#include <CGAL/Advancing_front_surface_reconstruction.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <queue>
#include <random>
#include <tuple>

namespace mercator::points_detail {
namespace {

using Triangle = std::array<int, 3>;

std::uint64_t directed_key(int a, int b) {
  return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b);
}

//! Dual adjacency of a closed oriented manifold and its faces per point.
struct FaceGraph {
  std::vector<std::array<int, 3>> across;  //!< across[f][k]: the face beyond (t[k], t[k + 1])
  std::vector<int> offsets, faces;         //!< CSR: point -> its faces
  [[nodiscard]] std::span<const int> faces_of(int v) const {
    return {faces.data() + offsets[v], faces.data() + offsets[v + 1]};
  }
};

FaceGraph face_graph(const std::vector<Triangle>& tris, int n) {
  std::vector<std::pair<std::uint64_t, int>> directed;
  directed.reserve(3 * tris.size());
  for (int f = 0; f < int(tris.size()); ++f)
    for (int k = 0; k < 3; ++k)
      directed.emplace_back(directed_key(tris[f][k], tris[f][(k + 1) % 3]), f);
  std::sort(directed.begin(), directed.end());
  FaceGraph g;
  g.across.resize(tris.size());
  for (int f = 0; f < int(tris.size()); ++f)
    for (int k = 0; k < 3; ++k) {
      const auto it = std::lower_bound(
          directed.begin(), directed.end(),
          std::pair<std::uint64_t, int>{directed_key(tris[f][(k + 1) % 3], tris[f][k]), -1});
      g.across[f][k] = it->second;  // closed and oriented: the reverse edge exists
    }
  g.offsets.assign(n + 1, 0);
  for (const auto& t : tris)
    for (const int v : t) ++g.offsets[v + 1];
  for (int v = 0; v < n; ++v) g.offsets[v + 1] += g.offsets[v];
  g.faces.resize(3 * tris.size());
  std::vector<int> fill(g.offsets.begin(), g.offsets.end() - 1);
  for (int f = 0; f < int(tris.size()); ++f)
    for (const int v : tris[f]) g.faces[fill[v]++] = f;
  return g;
}

//! `count` seed faces: the farthest from a face drawn with `seed`, then each the farthest (in
//! dual-graph steps) from those before.
std::vector<int> farthest_faces(const FaceGraph& g, int count, std::uint64_t seed) {
  const int nf = int(g.across.size());
  std::vector<int> dist(nf, INT_MAX), seeds, queue;
  auto spread = [&](int from) {  // breadth first, only where distances shrink
    dist[from] = 0;
    queue.assign(1, from);
    for (std::size_t i = 0; i < queue.size(); ++i)
      for (const int h : g.across[queue[i]])
        if (dist[h] > dist[queue[i]] + 1) {
          dist[h] = dist[queue[i]] + 1;
          queue.push_back(h);
        }
  };
  std::mt19937_64 rng(seed);
  spread(int(rng() % std::uint64_t(nf)));
  for (int s = 0; s < std::min(count, nf); ++s) {
    const int next = int(std::max_element(dist.begin(), dist.end()) - dist.begin());
    if (s > 0 && dist[next] == 0) break;
    if (s == 0) std::fill(dist.begin(), dist.end(), INT_MAX);
    seeds.push_back(next);
    spread(next);
  }
  return seeds;
}

//! The face of the nearest centroid to each point, each face once (first come).
std::vector<int> nearest_faces(std::span<const Vec3> points, const std::vector<Triangle>& tris,
                               const std::vector<Vec3>& targets) {
  std::vector<Vec3> centroids;
  for (const auto& t : tris)
    centroids.push_back((points[t[0]] + points[t[1]] + points[t[2]]) / 3.0);
  const KdTree tree(centroids);
  std::vector<std::uint32_t> ids;
  std::vector<double> d2;
  std::vector<int> faces;
  for (const Vec3& p : targets) {
    tree.nearest(p, 1, ids, d2);
    if (std::find(faces.begin(), faces.end(), int(ids[0])) == faces.end())
      faces.push_back(int(ids[0]));
  }
  return faces;
}

//! Regions grown from the seeds at once, nearest faces first; a face joins a region only where
//! the region stays a disc with a simple boundary loop: it shares two edges with the region (the
//! corner between them becomes interior), or one edge and its third corner is not yet in the
//! region. Faces left over seed regions of their own, grown alone.
std::vector<int> grow_disc_regions(const std::vector<Triangle>& tris, const FaceGraph& g,
                                   const std::vector<int>& seeds, int& regions) {
  std::vector<int> region(tris.size(), -1);
  auto joins = [&](int f, int r) {
    int shared = 0, edge = -1;
    for (int k = 0; k < 3; ++k)
      if (region[g.across[f][k]] == r) ++shared, edge = k;
    if (shared == 2) return true;
    if (shared != 1) return false;
    for (const int h : g.faces_of(tris[f][(edge + 2) % 3]))
      if (region[h] == r) return false;
    return true;
  };
  using Item = std::tuple<int, int, int>;  // steps from the seed, face, region
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  auto take = [&](int f, int r, int steps) {
    region[f] = r;
    for (const int h : g.across[f])
      if (region[h] < 0) queue.emplace(steps + 1, h, r);
  };
  auto grow = [&] {
    while (!queue.empty()) {
      const auto [steps, f, r] = queue.top();
      queue.pop();
      if (region[f] < 0 && joins(f, r)) take(f, r, steps);
    }
  };
  regions = 0;
  for (const int f : seeds) region[f] = regions++;
  for (int r = 0; r < regions; ++r) take(seeds[r], r, 0);
  grow();
  for (int f = 0; f < int(tris.size()); ++f)
    if (region[f] < 0) {
      take(f, regions++, 0);
      grow();
    }
  return region;
}

//! The loop of region r: its boundary edges (the region on their left) chained.
std::vector<int> region_loop(const std::vector<Triangle>& tris, const FaceGraph& g,
                             const std::vector<int>& region, const std::vector<int>& faces, int r) {
  std::vector<std::pair<int, int>> next;  // boundary edge (a, b), sorted by a
  for (const int f : faces)
    for (int k = 0; k < 3; ++k)
      if (region[g.across[f][k]] != r) next.emplace_back(tris[f][k], tris[f][(k + 1) % 3]);
  std::sort(next.begin(), next.end());
  std::vector<int> loop;
  int v = next.front().first;
  do {
    loop.push_back(v);
    const auto it = std::lower_bound(next.begin(), next.end(), std::pair<int, int>{v, INT_MIN});
    if (it == next.end() || it->first != v || (it + 1 != next.end() && (it + 1)->first == v))
      throw SolverError("surface partition: region " + std::to_string(r) +
                        " has no simple boundary loop");
    v = it->second;
  } while (v != loop.front() && loop.size() <= next.size());
  if (loop.size() != next.size())
    throw SolverError("surface partition: region " + std::to_string(r) +
                      " has more than one boundary loop");
  return loop;
}

//! Each point in no triangle goes to the region of the face (around its nearest surface vertex)
//! whose centroid is nearest; returns (point, nearest surface vertex) per such point.
std::vector<std::pair<int, int>> place_dropped(std::span<const Vec3> points,
                                               const std::vector<Triangle>& tris,
                                               const FaceGraph& g, const std::vector<int>& region,
                                               std::vector<std::vector<int>>& members) {
  std::vector<int> on_surface;
  std::vector<Vec3> surface_points;
  for (int v = 0; v < int(points.size()); ++v)
    if (g.offsets[v + 1] > g.offsets[v]) {
      on_surface.push_back(v);
      surface_points.push_back(points[v]);
    }
  std::vector<std::pair<int, int>> links;
  if (on_surface.size() == points.size()) return links;
  const KdTree tree(surface_points);
  std::vector<std::uint32_t> ids;
  std::vector<double> d2;
  for (int p = 0; p < int(points.size()); ++p) {
    if (g.offsets[p + 1] > g.offsets[p]) continue;
    tree.nearest(points[p], 1, ids, d2);
    const int v = on_surface[ids[0]];
    int best = -1;
    double best_d2 = 0.0;
    for (const int f : g.faces_of(v)) {
      const Vec3 c = (points[tris[f][0]] + points[tris[f][1]] + points[tris[f][2]]) / 3.0;
      if (const double d = (c - points[p]).squaredNorm(); best < 0 || d < best_d2)
        best = f, best_d2 = d;
    }
    members[region[best]].push_back(p);
    links.emplace_back(p, v);
  }
  return links;
}

//! E with the surface's edges and the dropped points' links added (both ways).
Neighbourhoods join_surface_edges(const Neighbourhoods& graph, const std::vector<Triangle>& tris,
                                  const std::vector<std::pair<int, int>>& links) {
  const int n = graph.size();
  std::vector<std::vector<int>> rows(n);
  for (int v = 0; v < n; ++v) rows[v].assign(graph.of(v).begin(), graph.of(v).end());
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k)
      rows[t[k]].push_back(t[(k + 1) % 3]), rows[t[(k + 1) % 3]].push_back(t[k]);
  for (const auto& [p, v] : links) rows[p].push_back(v), rows[v].push_back(p);
  Neighbourhoods joined = graph;
  joined.ids.clear();
  for (int v = 0; v < n; ++v) {
    std::sort(rows[v].begin(), rows[v].end());
    rows[v].erase(std::unique(rows[v].begin(), rows[v].end()), rows[v].end());
    joined.ids.insert(joined.ids.end(), rows[v].begin(), rows[v].end());
    joined.offsets[v + 1] = int(joined.ids.size());
  }
  return joined;
}

//! Each facet with its smallest corner first, the set sorted and oriented so that the facet of
//! the smallest sorted corners reads (a, b, c) with b < c: the same facets in either global
//! orientation or any order give the same list (AFSR's facets are consistently oriented).
void canonicalize_facets(std::vector<std::array<std::size_t, 3>>& facets) {
  for (auto& f : facets) std::rotate(f.begin(), std::min_element(f.begin(), f.end()), f.end());
  const auto sorted_corners = [](const std::array<std::size_t, 3>& f) {
    return std::array{f[0], std::min(f[1], f[2]), std::max(f[1], f[2])};
  };
  const auto first = std::min_element(
      facets.begin(), facets.end(),
      [&](const auto& a, const auto& b) { return sorted_corners(a) < sorted_corners(b); });
  if (first != facets.end() && (*first)[1] > (*first)[2])
    for (auto& f : facets) std::swap(f[1], f[2]);
  std::sort(facets.begin(), facets.end());
}

//! The soup of `tris` over the points as a mesh; vertex i stays point i, copies of non-manifold
//! vertices come after the points.
BuiltMesh mesh_of(std::span<const Vec3> points, const std::vector<Triangle>& tris) {
  PolygonSoup soup;
  soup.points.reserve(points.size());
  for (const Vec3& p : points) soup.points.emplace_back(p.x(), p.y(), p.z());
  soup.triangles = tris;
  return build_mesh(std::move(soup), {});
}

//! Connected components of faces (isolated vertices, the points in no triangle, are no surface).
int face_components(const SurfaceMesh& mesh, std::vector<int>* component = nullptr) {
  int isolated = 0;
  for (const Vertex v : mesh.vertices()) isolated += mesh.is_isolated(v);
  return connected_components(mesh, component) - isolated;
}

//! The mesh's faces as point triangles (its orientation), less those with a corner in `drop`
//! (indexed by vertex, copies included) or, when keep >= 0, outside vertex component `keep`.
std::vector<Triangle> faces_of(const SurfaceMesh& mesh, const std::vector<std::uint8_t>& drop,
                               const std::vector<int>& component, int keep, int& dropped) {
  std::vector<Triangle> tris;
  tris.reserve(mesh.number_of_faces());
  for (const Face f : mesh.faces()) {
    Triangle t{};
    int k = 0;
    bool kept = true;
    for (const Vertex v : vertices_around_face(mesh.halfedge(f), mesh)) {
      t[k++] = int(v.idx());
      kept = kept && !drop[v.idx()] && (keep < 0 || component[v.idx()] == keep);
    }
    if (kept)
      tris.push_back(t);
    else
      ++dropped;
  }
  return tris;
}

//! Cuts a built soup down to one manifold piece: the fans of the vertex copies build_mesh made
//! at non-manifold edges and vertices (ids >= the point count) and the components other than the
//! one of most faces are removed.
std::vector<Triangle> largest_manifold_part(const BuiltMesh& built, int point_count,
                                            SurfaceRepair& repair) {
  const SurfaceMesh& mesh = built.mesh;
  std::vector<int> component;
  (void)connected_components(mesh, &component);
  std::vector<int> faces_in;
  for (const Face f : mesh.faces()) {
    const int c = component[mesh.target(mesh.halfedge(f)).idx()];
    if (c >= int(faces_in.size())) faces_in.resize(c + 1, 0);
    ++faces_in[c];
  }
  const int largest = int(std::max_element(faces_in.begin(), faces_in.end()) - faces_in.begin());
  for (int c = 0; c < int(faces_in.size()); ++c)
    repair.dropped_components += c != largest && faces_in[c] > 0;
  std::vector<std::uint8_t> copy(mesh.num_vertices(), 0);
  for (std::size_t v = point_count; v < copy.size(); ++v) copy[v] = 1;
  return faces_of(mesh, copy, component, largest, repair.dropped_faces);
}

//! Fills every boundary loop of at most `max_loop` points with triangles on its own points
//! (CGAL's triangulate_hole: no new point, no non-manifold edge); the points of a loop it cannot
//! fill are marked in `unfilled`. Returns whether every loop was filled.
bool fill_holes(SurfaceMesh& mesh, std::size_t max_loop, SurfaceRepair& repair,
                std::vector<std::uint8_t>& unfilled) {
  bool all = true;
  for (const BoundaryLoop& loop : boundary_loops(mesh)) {
    std::vector<Face> added;
    if (loop.vertices.size() <= max_loop)
      // No O(n^3) fallback: a loop whose Delaunay fills fail is widened instead (a cubic fill of a
      // loop of thousands of points would take hours and gigabytes).
      CGAL::Polygon_mesh_processing::triangulate_hole(
          mesh, loop.halfedges.front(), std::back_inserter(added),
          CGAL::parameters::do_not_use_cubic_algorithm(true));
    if (added.size() + 2 == loop.vertices.size()) {
      ++repair.filled_holes;
      repair.fill_triangles += int(added.size());
      repair.largest_hole = std::max(repair.largest_hole, int(loop.vertices.size()));
      continue;
    }
    all = false;
    for (const Vertex v : loop.vertices) unfilled[v.idx()] = 1;
  }
  return all;
}

//! Undirected surface edges (a < b) sorted, for their index by binary search.
struct EdgeIndex {
  std::vector<std::uint64_t> keys;
  explicit EdgeIndex(const std::vector<Triangle>& tris) {
    for (const auto& t : tris)
      for (int k = 0; k < 3; ++k)
        if (t[k] < t[(k + 1) % 3]) keys.push_back(directed_key(t[k], t[(k + 1) % 3]));
    std::sort(keys.begin(), keys.end());
  }
  [[nodiscard]] int of(int a, int b) const {
    const std::uint64_t key = directed_key(std::min(a, b), std::max(a, b));
    const auto it = std::lower_bound(keys.begin(), keys.end(), key);
    if (it == keys.end() || *it != key) throw Error("short_handles: an edge of no triangle");
    return int(it - keys.begin());
  }
};

//! Z2 homology classes of the edges of a closed oriented manifold (tree-cotree): a spanning tree
//! T of the vertices and one C of the faces across the other edges leave 2g edges, the
//! generators; an edge's class is that of its cycle through T: 0 on T, a unit vector on a
//! generator, and on C the sum of the generators that cross the boundary of the faces below it
//! in C. A cycle is non-separating exactly when the sum of its edges' classes is not 0.
struct HomologyClasses {
  int words = 0;
  std::vector<std::uint64_t> bits;  //!< edge e: bits[e * words .. (e + 1) * words)
  [[nodiscard]] const std::uint64_t* of(int e) const { return bits.data() + e * words; }
};

HomologyClasses homology_classes(const std::vector<Triangle>& tris, const FaceGraph& g,
                                 const EdgeIndex& edges, int n) {
  const int ne = int(edges.keys.size()), nf = int(tris.size());
  std::vector<std::uint8_t> kind(ne, 0);  // 1: in T, 2: in C, 0: a generator
  std::vector<std::uint8_t> seen(n, 0);
  std::vector<int> queue;
  for (int s = 0; s < n; ++s) {  // T: breadth first over the surface's vertices
    if (seen[s] || g.offsets[s + 1] == g.offsets[s]) continue;
    seen[s] = 1;
    queue.assign(1, s);
    for (std::size_t i = 0; i < queue.size(); ++i)
      for (const int f : g.faces_of(queue[i]))
        for (const int w : tris[f])
          if (!seen[w]) {
            seen[w] = 1;
            kind[edges.of(queue[i], w)] = 1;
            queue.push_back(w);
          }
  }
  std::vector<int> parent_edge(nf, -1), order{0};  // C: breadth first over the faces
  std::vector<std::uint8_t> reached(nf, 0);
  reached[0] = 1;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const int f = order[i];
    for (int k = 0; k < 3; ++k) {
      const int e = edges.of(tris[f][k], tris[f][(k + 1) % 3]), h = g.across[f][k];
      if (kind[e] == 0 && !reached[h]) {
        kind[e] = 2;
        reached[h] = 1;
        parent_edge[h] = e;
        order.push_back(h);
      }
    }
  }
  std::vector<int> generator(ne, -1);
  int count = 0;
  for (int e = 0; e < ne; ++e)
    if (kind[e] == 0) generator[e] = count++;
  HomologyClasses classes;
  classes.words = std::max(1, (count + 63) / 64);
  const int w = classes.words;
  classes.bits.assign(std::size_t(ne) * w, 0);
  for (int e = 0; e < ne; ++e)
    if (generator[e] >= 0) classes.bits[e * w + generator[e] / 64] |= 1ull << (generator[e] % 64);
  std::vector<std::uint64_t> below(std::size_t(nf) * w, 0);  // generators at the faces below
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k)
      if (const int e = edges.of(tris[f][k], tris[f][(k + 1) % 3]); generator[e] >= 0)
        below[f * w + generator[e] / 64] ^= 1ull << (generator[e] % 64);
  for (auto it = order.rbegin(); it != order.rend(); ++it)
    if (const int e = parent_edge[*it]; e >= 0) {
      for (int i = 0; i < w; ++i) classes.bits[e * w + i] = below[*it * w + i];
      // the parent face: the one across e from *it
      for (int k = 0; k < 3; ++k) {
        const int a = tris[*it][k], b = tris[*it][(k + 1) % 3];
        if (edges.of(a, b) == e)
          for (int i = 0; i < w; ++i) below[g.across[*it][k] * w + i] ^= below[*it * w + i];
      }
    }
  return classes;
}

//! The shortest non-separating cycle through each surface vertex v within `radius_factor` times
//! v's local spacing: Dijkstra from v in the surface's edges up to that radius, each edge (a, b)
//! off its tree closing the cycle a..v..b, non-separating when its class is not 0.
struct HandleCycle {
  double length = 0.0, spacing = 0.0;  //!< the cycle's length, v's local spacing
  int v = -1, a = -1, b = -1;
};

std::vector<HandleCycle> shortest_handle_cycles(std::span<const Vec3> points,
                                                std::span<const double> spacings,
                                                const std::vector<Triangle>& tris,
                                                const FaceGraph& g, const EdgeIndex& edges,
                                                const HomologyClasses& classes,
                                                double radius_factor) {
  const int n = int(points.size()), w = classes.words;
  std::vector<double> dist(n, -1.0);
  std::vector<int> parent(n, -1), touched;
  std::vector<std::uint64_t> path_class(std::size_t(n) * w, 0);
  std::vector<HandleCycle> cycles;
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (int v = 0; v < n; ++v) {
    if (g.offsets[v + 1] == g.offsets[v]) continue;
    const double spacing = spacings[v];
    const double radius = radius_factor * spacing;
    for (const int u : touched) dist[u] = -1.0;
    touched.assign(1, v);
    dist[v] = 0.0;
    parent[v] = -1;
    std::fill_n(path_class.begin() + std::size_t(v) * w, w, 0);
    queue.emplace(0.0, v);
    std::vector<int> settled;
    while (!queue.empty()) {
      const auto [d, u] = queue.top();
      queue.pop();
      if (d > dist[u]) continue;
      settled.push_back(u);
      for (const int f : g.faces_of(u))
        for (const int x : tris[f]) {
          const double dx = d + (points[x] - points[u]).norm();
          if (x == u || dx > radius || (dist[x] >= 0.0 && dist[x] <= dx)) continue;
          if (dist[x] < 0.0) touched.push_back(x);
          dist[x] = dx;
          parent[x] = u;
          queue.emplace(dx, x);
        }
    }
    HandleCycle best;
    for (const int u : settled) {  // settled in order: the parent's class is ready
      if (u != v) {
        const std::uint64_t* e = classes.of(edges.of(parent[u], u));
        for (int i = 0; i < w; ++i) path_class[u * w + i] = path_class[parent[u] * w + i] ^ e[i];
      }
    }
    for (const int a : settled)
      for (const int f : g.faces_of(a))
        for (const int b : tris[f]) {
          if (b <= a || dist[b] < 0.0 || parent[a] == b || parent[b] == a) continue;
          const double length = dist[a] + dist[b] + (points[a] - points[b]).norm();
          if (best.v >= 0 && length >= best.length) continue;
          const std::uint64_t* e = classes.of(edges.of(a, b));
          bool nontrivial = false;
          for (int i = 0; i < w && !nontrivial; ++i)
            nontrivial = (path_class[a * w + i] ^ path_class[b * w + i] ^ e[i]) != 0;
          if (nontrivial) best = {length, spacing, v, a, b};
        }
    if (best.v >= 0) cycles.push_back(best);
  }
  return cycles;
}

//! The cycle a..v..b of a HandleCycle: Dijkstra from v again, the two tree paths joined at
//! their last common point.
std::vector<int> cycle_points(std::span<const Vec3> points, const std::vector<Triangle>& tris,
                              const FaceGraph& g, const HandleCycle& c, double radius) {
  std::vector<double> dist(points.size(), -1.0);
  std::vector<int> parent(points.size(), -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  dist[c.v] = 0.0;
  queue.emplace(0.0, c.v);
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (d > dist[u]) continue;
    for (const int f : g.faces_of(u))
      for (const int x : tris[f]) {
        const double dx = d + (points[x] - points[u]).norm();
        if (x == u || dx > radius || (dist[x] >= 0.0 && dist[x] <= dx)) continue;
        dist[x] = dx;
        parent[x] = u;
        queue.emplace(dx, x);
      }
  }
  auto up = [&](int x) {
    std::vector<int> path;
    for (; x >= 0; x = parent[x]) path.push_back(x);
    return path;  // x .. v
  };
  std::vector<int> pa = up(c.a), pb = up(c.b);
  while (pa.size() > 1 && pb.size() > 1 && pa[pa.size() - 2] == pb[pb.size() - 2])
    pa.pop_back(), pb.pop_back();
  std::vector<int> cycle(pa.begin(), pa.end());           // a .. top
  cycle.insert(cycle.end(), pb.rbegin() + 1, pb.rend());  // .. b
  return cycle;
}

//! The triangles of surface edges that are no face and whose cycle is non-separating: a tube
//! three points around, thinner than any sampling resolves (cow's horns joined to the head
//! across 2.4 mean edge lengths, thin tunnels of advancing front), false whatever its length.
//! Each with its length and the local spacing at its first point.
std::vector<ShortHandle> empty_triangle_handles(std::span<const Vec3> points,
                                                std::span<const double> spacing,
                                                const std::vector<Triangle>& tris,
                                                const FaceGraph& g, const EdgeIndex& edges,
                                                const HomologyClasses& classes) {
  const int n = int(points.size()), w = classes.words;
  std::vector<std::vector<int>> ring(n);
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) ring[t[k]].push_back(t[(k + 1) % 3]);
  for (auto& r : ring) std::sort(r.begin(), r.end());
  auto is_face = [&](int a, int b, int c) {
    for (const int f : g.faces_of(a))
      if (std::count(tris[f].begin(), tris[f].end(), b) &&
          std::count(tris[f].begin(), tris[f].end(), c))
        return true;
    return false;
  };
  auto adjacent = [&](int a, int b) {
    return std::binary_search(ring[a].begin(), ring[a].end(), b) ||
           std::binary_search(ring[b].begin(), ring[b].end(), a);
  };
  std::vector<ShortHandle> out;
  for (const std::uint64_t key : edges.keys) {
    const int a = int(key >> 32), b = int(key & 0xffffffffu);
    for (const int c : ring[b]) {  // each empty triangle once: a < b < c
      if (c <= b || !adjacent(a, c) || is_face(a, b, c)) continue;
      bool nontrivial = false;
      const std::uint64_t *ab = classes.of(edges.of(a, b)), *bc = classes.of(edges.of(b, c)),
                          *ca = classes.of(edges.of(c, a));
      for (int i = 0; i < w && !nontrivial; ++i) nontrivial = (ab[i] ^ bc[i] ^ ca[i]) != 0;
      if (!nontrivial) continue;
      const double length = (points[a] - points[b]).norm() + (points[b] - points[c]).norm() +
                            (points[c] - points[a]).norm();
      out.push_back({{a, b, c}, length, spacing[a]});
    }
  }
  return out;
}

}  // namespace

std::vector<ShortHandle> short_handles(std::span<const Vec3> points,
                                       std::span<const double> spacing,
                                       const std::vector<std::array<int, 3>>& tris,
                                       double max_ratio) {
  if (tris.empty()) return {};
  const int n = int(points.size());
  const FaceGraph g = face_graph(tris, n);
  const EdgeIndex edges(tris);
  const HomologyClasses classes = homology_classes(tris, g, edges, n);
  // candidates: the short cycles through each point, and every non-separating empty triangle
  std::vector<ShortHandle> candidates;
  for (const HandleCycle& c :
       shortest_handle_cycles(points, spacing, tris, g, edges, classes, max_ratio / 2.0))
    if (c.length <= max_ratio * c.spacing)
      candidates.push_back(
          {cycle_points(points, tris, g, c, max_ratio / 2.0 * c.spacing), c.length, c.spacing});
  for (ShortHandle& h : empty_triangle_handles(points, spacing, tris, g, edges, classes))
    candidates.push_back(std::move(h));
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const ShortHandle& x, const ShortHandle& y) {
                     const bool tx = x.cycle.size() == 3, ty = y.cycle.size() == 3;
                     if (tx != ty) return tx;  // empty triangles first
                     return x.length / x.spacing < y.length / y.spacing;
                   });
  // greedily: classes independent of those taken (Z2 elimination), one-rings apart
  const int w = classes.words;
  std::vector<std::vector<std::uint64_t>> basis;  // reduced, each with its pivot bit
  std::vector<int> pivots;
  std::vector<std::uint8_t> used(n, 0);
  std::vector<ShortHandle> handles;
  for (ShortHandle& h : candidates) {
    const std::vector<int>& cycle = h.cycle;
    std::vector<std::uint64_t> sum(w, 0);
    bool apart = true;
    for (std::size_t i = 0; i < cycle.size(); ++i) {
      const std::uint64_t* e = classes.of(edges.of(cycle[i], cycle[(i + 1) % cycle.size()]));
      for (int k = 0; k < w; ++k) sum[k] ^= e[k];
      for (const int f : g.faces_of(cycle[i]))
        for (const int u : tris[f]) apart = apart && !used[u];
    }
    if (!apart) continue;
    for (std::size_t i = 0; i < basis.size(); ++i)
      if (sum[pivots[i] / 64] >> (pivots[i] % 64) & 1)
        for (int k = 0; k < w; ++k) sum[k] ^= basis[i][k];
    int pivot = -1;
    for (int k = 0; k < w * 64 && pivot < 0; ++k)
      if (sum[k / 64] >> (k % 64) & 1) pivot = k;
    if (pivot < 0) continue;  // a sum of handles taken (or separating)
    basis.push_back(sum);
    pivots.push_back(pivot);
    for (const int v : cycle)
      for (const int f : g.faces_of(v))
        for (const int u : tris[f]) used[u] = 1;
    handles.push_back(std::move(h));
  }
  return handles;
}

namespace {

//! The reconstruction's largest manifold piece, its holes filled (repaired_closed_surface
//! without the handle cuts).
std::optional<ClosedSurface> closed_manifold(std::span<const Vec3> points,
                                             std::vector<std::array<int, 3>> tris,
                                             SurfaceRepair repair) {
  const int n = int(points.size());
  const std::size_t max_loop = std::max<std::size_t>(64, points.size() / 10);
  ClosedSurface surface;
  // AFSR leaves holes and loose pieces where the sampling is thin or uneven (cow: the horns
  // apart and holes of 3-15 edges; camel: 12 components); the patches are triangulated anew, so
  // the surface gives only the topology and the regions: its largest manifold piece, the holes
  // filled. A hole no fill closes is widened by the faces at its points and filled again.
  for (int round = 0; round < 4; ++round) {
    BuiltMesh built = mesh_of(points, tris);
    for (int cut = 0;
         cut < 3 && (built.repairs.duplicated_vertices > 0 || face_components(built.mesh) > 1);
         ++cut) {
      tris = largest_manifold_part(built, n, repair);
      built = mesh_of(points, tris);
    }
    SurfaceMesh& mesh = built.mesh;
    if (built.repairs.duplicated_vertices > 0 || built.repairs.removed_faces > 0 ||
        face_components(mesh) != 1)
      return std::nullopt;
    std::vector<std::uint8_t> unfilled(mesh.num_vertices(), 0);
    const bool closed = boundary_loops(mesh).empty();
    const bool filled = closed || fill_holes(mesh, max_loop, repair, unfilled);
    if (closed || filled) {
      tris = faces_of(mesh, unfilled, {}, -1, repair.dropped_faces);
      if (!closed) {  // a fill's check: one closed manifold piece
        const BuiltMesh check = mesh_of(points, tris);
        if (check.repairs.duplicated_vertices > 0 || face_components(check.mesh) != 1 ||
            !boundary_loops(check.mesh).empty())
          continue;
      }
      surface.genus = genus(mesh);
      surface.triangles = std::move(tris);
      surface.repair = repair;
      return surface;
    }
    tris = faces_of(mesh, unfilled, {}, -1, repair.dropped_faces);
  }
  return std::nullopt;
}

//! The surface with the faces at the points of `cut` removed and its holes filled, where that
//! lowers the genus and keeps it at least min_genus; nullopt otherwise.
std::optional<ClosedSurface> cut_faces(std::span<const Vec3> points, const ClosedSurface& surface,
                                       const std::vector<std::uint8_t>& cut, int min_genus) {
  std::vector<Triangle> kept;
  SurfaceRepair repair = surface.repair;
  for (const Triangle& t : surface.triangles)
    if (cut[t[0]] || cut[t[1]] || cut[t[2]])
      ++repair.dropped_faces;
    else
      kept.push_back(t);
  std::optional<ClosedSurface> next = closed_manifold(points, std::move(kept), repair);
  if (!next || next->genus >= surface.genus || next->genus < min_genus) return std::nullopt;
  next->repair.cut_handles += surface.genus - next->genus;
  return next;
}

//! False handles: where the reconstruction bridges a thin gap it makes a thin tube, whose
//! meridian is a non-separating cycle a few edges around. The faces at the points of such a
//! cycle are removed and the two holes filled (the genus drops by one); a true handle's
//! shortest cycle is many edges long (elephant's trunk, eight's, knot1's tubes).
void cut_short_handles(std::span<const Vec3> points, std::span<const double> spacing,
                       std::optional<ClosedSurface>& surface, int min_genus) {
  for (int round = 0; surface && surface->genus > min_genus && round < 4; ++round) {
    const std::vector<ShortHandle> handles =
        short_handles(points, spacing, surface->triangles, kFalseHandleRatio);
    if (handles.empty()) break;
    std::vector<std::uint8_t> cut(points.size(), 0);
    for (const ShortHandle& h : handles)
      for (const int v : h.cycle) cut[v] = 1;
    std::optional<ClosedSurface> next = cut_faces(points, *surface, cut, min_genus);
    if (!next) break;
    surface = std::move(next);
  }
}

//! False handles across wider gaps, the second rule: a tube of triangles that the cloud does not
//! support (each with an edge longer than kUnsupportedEdgeRatio times the mean spacing of its
//! points: elk). Their points' faces removed, the holes filled, where that lowers the genus.
std::optional<ClosedSurface> cut_unsupported_tubes(std::span<const Vec3> points,
                                                   const LocalFrames& frames,
                                                   const ClosedSurface& surface, int min_genus) {
  std::vector<std::uint8_t> cut(points.size(), 0);
  for (const Triangle& t : surface.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      if ((points[a] - points[b]).norm() >
          kUnsupportedEdgeRatio * 0.5 * (frames.spacing[a] + frames.spacing[b]))
        cut[a] = cut[b] = 1;
    }
  return cut_faces(points, surface, cut, min_genus);
}

//! False handles across wider gaps, the first rule: a tube of triangles that stands across the
//! cloud's local planes (a corner's plane normal within acos(kAcrossPlaneCos) of 90 degrees to
//! the triangle's: camel's and elephant's bridges). Their points' faces removed, the holes
//! filled, where that lowers the genus. Triangles of no area have no normal and are left.
std::optional<ClosedSurface> cut_tubes_across_planes(std::span<const Vec3> points,
                                                     const LocalFrames& frames,
                                                     const ClosedSurface& surface, int min_genus) {
  std::vector<std::uint8_t> cut(points.size(), 0);
  for (const Triangle& t : surface.triangles) {
    const Vec3 c = (points[t[1]] - points[t[0]]).cross(points[t[2]] - points[t[0]]);
    if (c.squaredNorm() == 0.0) continue;
    const Vec3 n = c.normalized();
    bool across = false;
    for (const int v : t) across = across || std::abs(n.dot(frames.normal[v])) < kAcrossPlaneCos;
    if (across)
      for (const int v : t) cut[v] = 1;
  }
  return cut_faces(points, surface, cut, min_genus);
}

}  // namespace

std::optional<ClosedSurface> repaired_closed_surface(std::span<const Vec3> points,
                                                     const Neighbourhoods& graph,
                                                     std::vector<std::array<int, 3>> tris,
                                                     int min_genus) {
  std::optional<ClosedSurface> surface = closed_manifold(points, std::move(tris), {});
  if (!surface || surface->genus <= min_genus) return surface;
  const LocalFrames frames = local_frames(points, graph);
  cut_short_handles(points, frames.spacing, surface, min_genus);
  for (const auto cut_tubes : {cut_tubes_across_planes, cut_unsupported_tubes})
    if (surface->genus > min_genus)
      if (std::optional<ClosedSurface> next = cut_tubes(points, frames, *surface, min_genus)) {
        surface = std::move(next);
        cut_short_handles(points, frames.spacing, surface, min_genus);
      }
  return surface;
}

std::optional<ClosedSurface> advancing_front_surface(std::span<const Vec3> points,
                                                     const Neighbourhoods& graph, int min_genus) {
  std::vector<std::array<std::size_t, 3>> facets;
  {
    std::vector<Point3> cgal_points;
    cgal_points.reserve(points.size());
    for (const Vec3& p : points) cgal_points.emplace_back(p.x(), p.y(), p.z());
    CGAL::advancing_front_surface_reconstruction(cgal_points.begin(), cgal_points.end(),
                                                 std::back_inserter(facets));
  }
  if (facets.empty()) return std::nullopt;
  // its facets come in an order, and with a global orientation, that depend on the heap's
  // addresses (kitten: another order in a second run in one process, and the other orientation
  // once in seven test runs): smallest corner first, one orientation, sorted, for the same seed's
  // same output
  canonicalize_facets(facets);
  std::vector<Triangle> tris;
  tris.reserve(facets.size());
  for (const auto& f : facets) tris.push_back({int(f[0]), int(f[1]), int(f[2])});
  return repaired_closed_surface(points, graph, std::move(tris), min_genus);
}

SurfacePartition partition_surface(std::span<const Vec3> points, const ClosedSurface& surface,
                                   const SurfacePartitionOptions& options) {
  const auto& tris = surface.triangles;
  if (tris.empty()) throw InputError("partition_surface: the surface has no triangles");
  const FaceGraph g = face_graph(tris, int(points.size()));
  int surface_vertices = 0;
  for (int v = 0; v < int(points.size()); ++v) surface_vertices += g.offsets[v + 1] > g.offsets[v];
  const int seeds = std::max(1, surface_vertices / std::max(1, options.points_per_patch));
  SurfacePartition part;
  const std::vector<int> seed_faces = options.seed_points.empty()
                                          ? farthest_faces(g, seeds, options.seed)
                                          : nearest_faces(points, tris, options.seed_points);
  part.seeded_regions = int(seed_faces.size());
  int regions = 0;
  part.region_of_face = grow_disc_regions(tris, g, seed_faces, regions);
  std::vector<std::vector<int>> faces(regions);
  for (int f = 0; f < int(tris.size()); ++f) faces[part.region_of_face[f]].push_back(f);
  std::vector<int> stamp(points.size(), -1);
  for (int r = 0; r < regions; ++r) {
    part.boundaries.push_back(region_loop(tris, g, part.region_of_face, faces[r], r));
    std::vector<int> members = part.boundaries.back();
    for (const int v : members) stamp[v] = r;
    for (const int f : faces[r])
      for (const int v : tris[f])
        if (stamp[v] != r) stamp[v] = r, members.push_back(v);
    part.members.push_back(std::move(members));
  }
  part.dropped_links = place_dropped(points, tris, g, part.region_of_face, part.members);
  return part;
}

SphereTriangulation triangulate_over_surface(std::span<const Vec3> points,
                                             const Neighbourhoods& graph,
                                             const ClosedSurface& surface, Weights weights,
                                             const SurfacePartitionOptions& options) {
  const auto clock = std::chrono::steady_clock::now();
  const SurfacePartition part = partition_surface(points, surface, options);
  const Neighbourhoods joined = join_surface_edges(graph, surface.triangles, part.dropped_links);
  const double partition_seconds = seconds_since(clock);
  SphereTriangulation out =
      triangulate_patches(points, joined, part.members, part.boundaries, weights);
  out.seconds.partition = partition_seconds;
  return out;
}

}  // namespace mercator::points_detail
