// Surface paths of the base edges (thesis 1.4, Fig. 1.38, 1.39): every edge of the base mesh T0
// becomes a path of edges of a refinement T' of the input mesh, the paths cut T' into one disc
// per base face.
//
// Design (in the spirit of Praun, Sweldens and Schroeder 2001, written from the description):
//  - T' is a mutable copy of the mesh; vertices carry "base vertex" / "interior of path p" flags,
//    edges "edge of path p".
//  - Base boundary edges are the mesh boundary arcs between consecutive base vertices; they are
//    embedded first.
//  - Every non-path edge whose two ends are both on paths (or base vertices) is split (Fig. 1.39),
//    so that between two paths there is always a free vertex, and every sector at a base vertex
//    between two consecutive paths holds a free outgoing edge.
//  - The other base edges are traced one at a time, a spanning tree of the base graph first, then
//    the rest, each group by increasing length: Dijkstra over free vertices only, leaving v inside
//    the sector between the already traced paths that neighbour (v, w) in the base's cyclic order
//    at v, arriving at w in the corresponding sector there, and first inside the corridor of the
//    base edge (the regions of the base vertices of its two faces, base.region), wider when that
//    fails. With the cyclic order respected at every base vertex and disjoint paths, the paths
//    cut T' into regions whose boundaries are exactly the base faces; an Euler-characteristic
//    count then makes every region a disc (see verify()).
//  - Optionally each path is straightened: a path vertex whose fan of faces on one side spans an
//    angle below pi is replaced by the crossings of the straight segment (in the unfolded fan)
//    with the fan's spokes, inserted by edge splits, until no vertex can be shortened.
//  - The result is verified independently (regions = base faces, each a disc bounded by its three
//    paths with the right orientation); on failure the tracing is repeated with the failed edges
//    first, then on a 1-to-3 refined mesh (Fig. 1.38 b), before a SolverError.
#include <mercator/atlas/atlas.hpp>
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>

#include <CGAL/boost/graph/Euler_operations.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <numeric>
#include <queue>
#include <string>
#include <utility>
#include <vector>

namespace mercator {
namespace {

Vec3 vec(const Point3& p) {
  return {p.x(), p.y(), p.z()};
}

std::uint64_t mix(std::uint64_t x) {  // splitmix64, for seeded tie-breaking
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// The base mesh as a graph with rotation systems.
struct BaseGraph {
  int nv = 0;
  std::vector<std::array<int, 2>> edges;       // a < b, sorted
  std::vector<std::array<int, 2>> edge_faces;  // adjacent base faces, -1 when none
  std::vector<std::vector<int>> ring;          // per base vertex: neighbours, counter-clockwise
  std::vector<std::vector<int>> ring_edge;     // the base edge to ring[v][k]
  std::vector<char> on_boundary;               // base vertex on a base boundary edge
  std::map<std::pair<int, int>, int> edge_of;  // (a, b) with a < b -> edge index
  std::map<std::pair<int, int>, int> face_of;  // directed (x, y) -> face with x->y in ccw order

  int find_edge(int a, int b) const {
    const auto it = edge_of.find({std::min(a, b), std::max(a, b)});
    return it == edge_of.end() ? -1 : it->second;
  }
};

BaseGraph make_base_graph(const BaseMesh& base) {
  BaseGraph g;
  g.nv = static_cast<int>(base.vertices.size());
  for (std::size_t f = 0; f < base.faces.size(); ++f) {
    const auto& t = base.faces[f];
    for (int k = 0; k < 3; ++k) {
      const int x = t[k], y = t[(k + 1) % 3];
      if (x < 0 || x >= g.nv || y < 0 || y >= g.nv || x == y)
        throw InputError("trace_surface_paths: base face " + std::to_string(f) +
                         " has an invalid vertex index");
      if (!g.face_of.emplace(std::pair{x, y}, static_cast<int>(f)).second)
        throw InputError("trace_surface_paths: base edge (" + std::to_string(x) + ", " +
                         std::to_string(y) +
                         ") is used twice in the same direction: the base mesh is not an "
                         "oriented manifold");
      g.edge_of.emplace(std::pair{std::min(x, y), std::max(x, y)}, 0);
    }
  }
  int e = 0;
  for (auto& [key, idx] : g.edge_of) {
    idx = e++;
    g.edges.push_back({key.first, key.second});
    const auto f0 = g.face_of.find({key.first, key.second});
    const auto f1 = g.face_of.find({key.second, key.first});
    g.edge_faces.push_back(
        {f0 == g.face_of.end() ? -1 : f0->second, f1 == g.face_of.end() ? -1 : f1->second});
  }
  // Rotation: in face (v, x, y) the neighbour y follows x counter-clockwise around v.
  std::vector<std::map<int, int>> succ(g.nv), pred(g.nv);
  for (const auto& t : base.faces)
    for (int k = 0; k < 3; ++k) {
      const int v = t[k], x = t[(k + 1) % 3], y = t[(k + 2) % 3];
      succ[v][x] = y;
      pred[v][y] = x;
    }
  g.ring.resize(g.nv);
  g.ring_edge.resize(g.nv);
  g.on_boundary.assign(g.nv, 0);
  for (int v = 0; v < g.nv; ++v) {
    if (succ[v].empty())
      throw InputError("trace_surface_paths: base vertex " + std::to_string(v) +
                       " is in no base face");
    int start = succ[v].begin()->first;
    for (const auto& [x, y] : succ[v])
      if (!pred[v].contains(x)) {  // a fan: start at its first boundary neighbour
        start = x;
        g.on_boundary[v] = 1;
        break;
      }
    int x = start;
    std::size_t count = 0;
    while (true) {
      g.ring[v].push_back(x);
      g.ring_edge[v].push_back(g.find_edge(v, x));
      if (++count > succ[v].size() + 1)
        throw InputError("trace_surface_paths: base vertex " + std::to_string(v) +
                         " is not manifold");
      const auto it = succ[v].find(x);
      if (it == succ[v].end()) break;  // end of a boundary fan
      x = it->second;
      if (x == start) break;
    }
    std::size_t degree = 0;
    for (const auto& [key, idx] : g.edge_of) degree += (key.first == v || key.second == v);
    if (g.ring[v].size() != degree)
      throw InputError("trace_surface_paths: base vertex " + std::to_string(v) +
                       " is not manifold (its faces form more than one fan)");
  }
  return g;
}

struct TraceFailure {
  int edge = -1;
  std::string what;
};

// One attempt at tracing all paths on a fresh copy of the mesh.
class Tracer {
 public:
  Tracer(const SurfaceMesh& mesh, const BaseMesh& base, const BaseGraph& graph, bool straighten)
      : m_(mesh), base_(base), g_(graph), straighten_(straighten) {
    n_input_ = static_cast<int>(m_.num_vertices());
    grow();
    for (int b = 0; b < g_.nv; ++b) vbase_[base_.vertices[b]] = b;
    const bool have_region = base_.region.size() == static_cast<std::size_t>(n_input_);
    for (int v = 0; v < n_input_; ++v) vregion_[v] = have_region ? base_.region[v] : -1;
    paths_.assign(g_.edges.size(), {});
    out_he_.assign(g_.nv, {});
    for (int v = 0; v < g_.nv; ++v) out_he_[v].assign(g_.ring[v].size(), Halfedge());
    corridor_mark_.assign(g_.nv, 0);
    double total = 0.0;
    for (const Edge e : m_.edges())
      total += (pos(m_.source(m_.halfedge(e))) - pos(m_.target(m_.halfedge(e)))).norm();
    min_piece_ = kMinPieceFraction * total / std::max<double>(1.0, double(m_.num_edges()));
  }

  int edge_splits = 0, face_splits = 0, widenings = 0;

  // Fig. 1.38 b on every face: more room for the paths (used on a retry).
  void refine_all_faces() {
    const int nf = static_cast<int>(m_.num_faces());
    for (int f = 0; f < nf; ++f) {
      const Halfedge h = m_.halfedge(Face(f));
      const Vec3 c = (pos(m_.source(h)) + pos(m_.target(h)) + pos(m_.target(m_.next(h)))) / 3.0;
      const int region = vregion_[m_.source(h).idx()];
      const Halfedge hc = CGAL::Euler::add_center_vertex(h, m_);
      const Vertex nv = m_.target(hc);
      m_.point(nv) = Point3(c.x(), c.y(), c.z());
      grow();
      vregion_[nv.idx()] = region;
      ++face_splits;
    }
  }

  // Embeds the base boundary edges as the mesh boundary arcs between consecutive base vertices.
  void embed_boundary() {
    for (std::size_t e = 0; e < g_.edges.size(); ++e) {
      if (g_.edge_faces[e][0] >= 0 && g_.edge_faces[e][1] >= 0) continue;
      // orient as in its face: x -> y with the face on its left, like the mesh along the arc
      int x = g_.edges[e][0], y = g_.edges[e][1];
      if (g_.edge_faces[e][0] < 0) std::swap(x, y);
      const Vertex vx(base_.vertices[x]);
      if (!m_.is_border(vx))
        throw InputError("trace_surface_paths: base boundary edge (" + std::to_string(x) + ", " +
                         std::to_string(y) + ") starts at base vertex " + std::to_string(x) +
                         " (mesh vertex " + std::to_string(vx.idx()) +
                         ") which is not on the mesh boundary");
      // the non-border halfedge x -> next along the boundary has the mesh on its left
      Halfedge h;
      for (Halfedge c : CGAL::halfedges_around_source(vx, m_))
        if (!m_.is_border(c) && m_.is_border(m_.opposite(c))) h = c;
      std::vector<int> path{static_cast<int>(vx.idx())};
      while (true) {
        const Vertex t = m_.target(h);
        path.push_back(static_cast<int>(t.idx()));
        if (vbase_[t.idx()] >= 0) break;
        // next boundary halfedge leaving t: opposite of the border halfedge before opposite(h)
        h = m_.opposite(m_.prev(m_.opposite(h)));
        if (path.size() > m_.num_vertices())
          throw InputError("trace_surface_paths: a mesh boundary loop holds no base vertex");
      }
      if (vbase_[path.back()] != y)
        throw InputError("trace_surface_paths: base boundary edge (" + std::to_string(x) + ", " +
                         std::to_string(y) + ") is not the mesh boundary arc after base vertex " +
                         std::to_string(x) + " (that arc ends at base vertex " +
                         std::to_string(vbase_[path.back()]) +
                         "): the base's boundary vertices must lie on the mesh boundary in loop "
                         "order");
      if (x > y) std::reverse(path.begin(), path.end());
      commit_path(static_cast<int>(e), path);
    }
    for (int v = 0; v < static_cast<int>(m_.num_vertices()); ++v)
      if (m_.is_border(Vertex(v)) && !occupied(v))
        throw InputError("trace_surface_paths: mesh boundary vertex " + std::to_string(v) +
                         " lies on a boundary loop without base vertices");
    split_crowded_edges_all();
  }

  // Traces the interior base edges in `order`. Returns false (with `failure`) when one fails.
  bool trace(const std::vector<int>& order, TraceFailure& failure) {
    for (int e : order) {
      if (!paths_[e].empty()) continue;
      if (!trace_edge(e, failure)) return false;
    }
    return true;
  }

  // Independent check of the partition; fills face_patch. Returns an empty string when valid.
  std::string verify(std::vector<int>& face_patch) const {
    const int nf = static_cast<int>(m_.num_faces());
    face_patch.assign(nf, -1);
    std::vector<int> comp(nf, -1);
    int ncomp = 0;
    std::vector<int> stack;
    for (int f0 = 0; f0 < nf; ++f0) {
      if (comp[f0] >= 0) continue;
      comp[f0] = ncomp;
      stack.assign(1, f0);
      while (!stack.empty()) {
        const Face f(stack.back());
        stack.pop_back();
        for (Halfedge h : CGAL::halfedges_around_face(m_.halfedge(f), m_)) {
          if (epath_[m_.edge(h).idx()] >= 0) continue;
          const Face o = m_.face(m_.opposite(h));
          if (o == m_.null_face() || comp[o.idx()] >= 0) continue;
          comp[o.idx()] = ncomp;
          stack.push_back(static_cast<int>(o.idx()));
        }
      }
      ++ncomp;
    }
    const int nbf = static_cast<int>(base_.faces.size());
    if (ncomp != nbf)
      return "the paths cut the mesh into " + std::to_string(ncomp) + " regions, the base has " +
             std::to_string(nbf) + " faces";
    // Per region: the boundary halfedges by (path, direction) and the Euler characteristic.
    std::vector<int> index_in_path(m_.num_vertices(), -1);
    for (const auto& path : paths_)
      for (std::size_t i = 1; i + 1 < path.size(); ++i)
        index_in_path[path[i]] = static_cast<int>(i);
    std::vector<std::map<std::pair<int, int>, int>> sides(ncomp);  // (path, forward) -> count
    std::vector<int> nfaces(ncomp, 0), nedges2(ncomp, 0);
    std::vector<std::vector<int>> verts(ncomp);
    for (int f = 0; f < nf; ++f) {
      const int c = comp[f];
      ++nfaces[c];
      for (Halfedge h : CGAL::halfedges_around_face(m_.halfedge(Face(f)), m_)) {
        verts[c].push_back(static_cast<int>(m_.target(h).idx()));
        const int p = epath_[m_.edge(h).idx()];
        const Face o = m_.face(m_.opposite(h));
        const bool inner = o != m_.null_face() && comp[o.idx()] == c;
        nedges2[c] += inner ? 1 : 2;  // inner edges are seen twice
        if (p < 0) continue;
        if (inner)
          return "path " + std::to_string(p) + " has region " + std::to_string(c) +
                 " on both sides";
        const auto& path = paths_[p];
        const int s = static_cast<int>(m_.source(h).idx());
        const int i = vbase_[s] >= 0 ? (s == path.front() ? 0 : static_cast<int>(path.size()) - 1)
                                     : index_in_path[s];
        const bool forward = i + 1 < static_cast<int>(path.size()) &&
                             path[i + 1] == static_cast<int>(m_.target(h).idx());
        ++sides[c][{p, forward ? 1 : 0}];
      }
    }
    std::vector<int> face_region(nbf, -1);
    for (int c = 0; c < ncomp; ++c) {
      if (sides[c].size() != 3)
        return "region " + std::to_string(c) + " is bounded by " + std::to_string(sides[c].size()) +
               " path sides instead of 3";
      int bf = -1;
      for (const auto& [key, count] : sides[c]) {
        const auto [p, forward] = key;
        if (count != static_cast<int>(paths_[p].size()) - 1)
          return "region " + std::to_string(c) + " touches only part of path " + std::to_string(p);
        const int x = forward ? g_.edges[p][0] : g_.edges[p][1];
        const int y = forward ? g_.edges[p][1] : g_.edges[p][0];
        const auto it = g_.face_of.find({x, y});
        if (it == g_.face_of.end())
          return "region " + std::to_string(c) + " lies on the wrong side of path " +
                 std::to_string(p);
        if (bf >= 0 && bf != it->second)
          return "region " + std::to_string(c) + " is bounded by paths of different base faces";
        bf = it->second;
      }
      if (face_region[bf] >= 0) return "base face " + std::to_string(bf) + " has two regions";
      face_region[bf] = c;
      std::sort(verts[c].begin(), verts[c].end());
      const int nvc =
          static_cast<int>(std::unique(verts[c].begin(), verts[c].end()) - verts[c].begin());
      const int chi = nvc - nedges2[c] / 2 + nfaces[c];  // edges: inner twice, boundary once x2
      if (chi != 1)
        return "the region of base face " + std::to_string(bf) +
               " is no disc (Euler characteristic " + std::to_string(chi) + ")";
    }
    std::vector<int> comp_face(ncomp);
    for (int f = 0; f < nbf; ++f) comp_face[face_region[f]] = f;
    for (int f = 0; f < nf; ++f) face_patch[f] = comp_face[comp[f]];
    return {};
  }

  SurfaceMesh& mesh() { return m_; }
  const std::vector<std::vector<int>>& paths() const { return paths_; }

 private:
  SurfaceMesh m_;
  const BaseMesh& base_;
  const BaseGraph& g_;
  bool straighten_;
  //! Straightening never splits a spoke into a piece shorter than this (a fraction of the mean
  //! input edge length): repeated straightening at one place would otherwise shrink the new
  //! edges geometrically, down to lengths (1e-11 on knot1) whose patch-map triangles are
  //! numerically degenerate.
  double min_piece_ = 0.0;
  static constexpr double kMinPieceFraction = 1e-3;
  //! A crossing closer than this (fraction of the spoke) to the vertex being removed is refused;
  //! one beyond kThroughEnd goes through the spoke's far end instead of splitting it.
  static constexpr double kMinSplit = 0.02;
  static constexpr double kThroughEnd = 0.98;
  int n_input_ = 0;
  std::vector<int> vbase_, vpath_, vregion_, epath_;
  std::vector<std::vector<int>> paths_;
  std::vector<std::vector<Halfedge>> out_he_;  // per base vertex and ring slot: path's first edge
  std::vector<char> corridor_mark_;
  // Dijkstra scratch
  std::vector<double> dist_;
  std::vector<int> parent_, stamp_;
  int cur_stamp_ = 0;

  Vec3 pos(Vertex v) const { return vec(m_.point(v)); }
  bool occupied(int v) const { return vbase_[v] >= 0 || vpath_[v] >= 0; }

  void grow() {
    vbase_.resize(m_.num_vertices(), -1);
    vpath_.resize(m_.num_vertices(), -1);
    vregion_.resize(m_.num_vertices(), -1);
    epath_.resize(m_.num_edges(), -1);
    dist_.resize(m_.num_vertices(), 0.0);
    parent_.resize(m_.num_vertices(), -1);
    stamp_.resize(m_.num_vertices(), 0);
  }

  Halfedge find_halfedge(int a, int b) const {
    const auto [h, ok] = CGAL::halfedge(Vertex(a), Vertex(b), m_);
    return ok ? h : Halfedge();
  }

  // Fig. 1.39: a new vertex on the edge of h at parameter t from source(h); the two adjacent
  // faces are split into triangles. Returns the new vertex.
  Vertex split_edge(Halfedge h, double t) {
    const Vertex s = m_.source(h), d = m_.target(h);
    const Vec3 p = (1.0 - t) * pos(s) + t * pos(d);
    const int region = vregion_[(t < 0.5 ? s : d).idx()];
    const Halfedge hn = CGAL::Euler::split_edge(h, m_);
    const Vertex nv = m_.target(hn);
    m_.point(nv) = Point3(p.x(), p.y(), p.z());
    Halfedge in[2];
    int k = 0;
    for (Halfedge c : CGAL::halfedges_around_target(nv, m_))
      if (!m_.is_border(c) && k < 2) in[k++] = c;
    for (int i = 0; i < k; ++i) {
      const Halfedge c = in[i];
      if (CGAL::halfedges_around_face(c, m_).size() == 4)
        CGAL::Euler::split_face(c, m_.next(m_.next(c)), m_);
    }
    grow();
    vregion_[nv.idx()] = region;
    ++edge_splits;
    return nv;
  }

  // Every non-path edge with both ends occupied (on a path or a base vertex) gets a midpoint,
  // so that a free vertex separates any two paths (Praun et al.'s "no touching").
  void split_crowded_edges_all() {
    const int ne = static_cast<int>(m_.num_edges());
    for (int e = 0; e < ne; ++e) split_if_crowded(Edge(e));
  }
  void split_if_crowded(Edge e) {
    if (epath_[e.idx()] >= 0) return;
    const Halfedge h = m_.halfedge(e);
    if (occupied(m_.source(h).idx()) && occupied(m_.target(h).idx())) split_edge(h, 0.5);
  }
  void split_crowded_around(const std::vector<int>& verts) {
    std::vector<Edge> edges;
    for (int v : verts)
      for (Halfedge h : CGAL::halfedges_around_source(Vertex(v), m_)) edges.push_back(m_.edge(h));
    for (Edge e : edges) split_if_crowded(e);
  }

  void commit_path(int e, const std::vector<int>& path) {
    for (std::size_t i = 1; i + 1 < path.size(); ++i) vpath_[path[i]] = e;
    for (std::size_t i = 0; i + 1 < path.size(); ++i)
      epath_[m_.edge(find_halfedge(path[i], path[i + 1])).idx()] = e;
    paths_[e] = path;
    const int a = g_.edges[e][0], b = g_.edges[e][1];
    set_out(a, b, find_halfedge(path[0], path[1]));
    set_out(b, a, find_halfedge(path.back(), path[path.size() - 2]));
  }
  void set_out(int v, int w, Halfedge h) {
    const auto& r = g_.ring[v];
    const auto k = std::find(r.begin(), r.end(), w) - r.begin();
    out_he_[v][k] = h;
  }

  static Halfedge ccw_next(const SurfaceMesh& m, Halfedge h) {  // h outgoing from v
    return m.opposite(m.prev(h));
  }

  // The outgoing halfedges of base vertex v (in T') through which the path to base neighbour w
  // may leave v: strictly between the traced paths to the base neighbours before and after w in
  // the base's counter-clockwise order.
  std::vector<Halfedge> sector(int v, int w) const {
    const auto& r = g_.ring[v];
    const int deg = static_cast<int>(r.size());
    const int k = static_cast<int>(std::find(r.begin(), r.end(), w) - r.begin());
    int prev = -1, next = -1;
    for (int i = 1; i < deg; ++i)
      if (out_he_[v][(k - i + deg) % deg] != Halfedge()) {
        prev = (k - i + deg) % deg;
        break;
      }
    for (int i = 1; i < deg; ++i)
      if (out_he_[v][(k + i) % deg] != Halfedge()) {
        next = (k + i) % deg;
        break;
      }
    std::vector<Halfedge> out;
    const Vertex vv(base_.vertices[v]);
    if (prev < 0) {
      for (Halfedge h : CGAL::halfedges_around_source(vv, m_)) out.push_back(h);
      return out;
    }
    const Halfedge hp = out_he_[v][prev], hs = out_he_[v][next];
    for (Halfedge h = ccw_next(m_, hp); h != hs; h = ccw_next(m_, h)) {
      out.push_back(h);
      if (out.size() > m_.num_halfedges())
        throw SolverError("trace_surface_paths: internal error (broken rotation at base vertex " +
                          std::to_string(v) + ")");
    }
    return out;
  }

  bool in_corridor(int x) const {
    const int r = vregion_[x];
    return r < 0 || corridor_mark_[r];
  }

  // level 0: the base vertices of the edge's faces; 1: and the base neighbours of both ends;
  // 2: everywhere.
  bool set_corridor(int e, int level) {
    std::fill(corridor_mark_.begin(), corridor_mark_.end(), level >= 2 ? 1 : 0);
    if (level >= 2) return true;
    const int a = g_.edges[e][0], b = g_.edges[e][1];
    for (int f : g_.edge_faces[e])
      if (f >= 0)
        for (int c : base_.faces[f]) corridor_mark_[c] = 1;
    if (level >= 1) {
      for (int c : g_.ring[a]) corridor_mark_[c] = 1;
      for (int c : g_.ring[b]) corridor_mark_[c] = 1;
    }
    return true;
  }

  bool dijkstra(int e, std::vector<int>& path) {
    const int a = g_.edges[e][0], b = g_.edges[e][1];
    const int v = base_.vertices[a], w = base_.vertices[b];
    const std::vector<Halfedge> sv = sector(a, b), sw = sector(b, a);
    std::vector<int> arrive;  // neighbours of w from which the path may enter w
    for (Halfedge h : sw) arrive.push_back(static_cast<int>(m_.target(h).idx()));
    auto can_arrive = [&](int u) {
      return std::find(arrive.begin(), arrive.end(), u) != arrive.end();
    };
    ++cur_stamp_;
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    auto relax = [&](int from, int to, double d) {
      if (stamp_[to] == cur_stamp_ && dist_[to] <= d) return;
      stamp_[to] = cur_stamp_;
      dist_[to] = d;
      parent_[to] = from;
      queue.push({d, to});
    };
    const Vec3 pv = pos(Vertex(v));
    for (Halfedge h : sv) {
      const int x = static_cast<int>(m_.target(h).idx());
      const double len = (pos(Vertex(x)) - pv).norm();
      if (x == w) {
        if (can_arrive(v)) relax(v, w, len);
      } else if (!occupied(x) && in_corridor(x)) {
        relax(v, x, len);
      }
    }
    bool found = false;
    while (!queue.empty()) {
      const auto [d, u] = queue.top();
      queue.pop();
      if (d > dist_[u]) continue;
      if (u == w) {
        found = true;
        break;
      }
      const Vec3 pu = pos(Vertex(u));
      for (Halfedge h : CGAL::halfedges_around_source(Vertex(u), m_)) {
        const int x = static_cast<int>(m_.target(h).idx());
        if (x == w) {
          if (can_arrive(u)) relax(u, w, d + (pos(Vertex(x)) - pu).norm());
        } else if (!occupied(x) && in_corridor(x)) {
          relax(u, x, d + (pos(Vertex(x)) - pu).norm());
        }
      }
    }
    if (!found) return false;
    path.clear();
    for (int x = w; x != v; x = parent_[x]) path.push_back(x);
    path.push_back(v);
    std::reverse(path.begin(), path.end());
    return true;
  }

  bool trace_edge(int e, TraceFailure& failure) {
    std::vector<int> path;
    const bool have_region = !base_.region.empty();
    int level = have_region ? 0 : 2;
    for (; level <= 2; ++level) {
      set_corridor(e, level);
      if (dijkstra(e, path)) break;
    }
    if (level > 2) {
      failure.edge = e;
      failure.what = "no path between base vertices " + std::to_string(g_.edges[e][0]) + " and " +
                     std::to_string(g_.edges[e][1]) +
                     " leaves and enters them in the base's cyclic order without touching "
                     "other paths";
      return false;
    }
    if (level > 0 && have_region) ++widenings;
    commit_path(e, path);
    if (straighten_) straighten(e);
    split_crowded_around(paths_[e]);
    return true;
  }

  // -- straightening ----------------------------------------------------------------------

  void uncommit_vertex(int u) { vpath_[u] = -1; }

  // Tries to replace path vertex i (0 < i < size-1) by the straight segment across the fan on
  // one side; returns true if the path got shorter.
  bool shorten_at(int e, std::size_t i) {
    auto& path = paths_[e];
    const int up = path[i - 1], u = path[i], un = path[i + 1];
    const Vertex vu(u);
    const Halfedge hi = find_halfedge(u, up), ho = find_halfedge(u, un);
    const Vec3 pu = pos(vu);
    struct Side {
      std::vector<Halfedge> spokes;  // counter-clockwise from ho towards hi
      double angle = 0.0;
      bool free = true;
    };
    auto angle_between = [&](Halfedge h0, Halfedge h1) {
      const Vec3 a = pos(m_.target(h0)) - pu, b = pos(m_.target(h1)) - pu;
      return std::atan2(a.cross(b).norm(), a.dot(b));
    };
    auto make_side = [&](Halfedge from, Halfedge to) {
      Side s;
      Halfedge h = from;
      for (int guard = 0; guard < 1000; ++guard) {
        const Halfedge nx = ccw_next(m_, h);
        s.angle += angle_between(h, nx);
        if (nx == to) break;
        s.spokes.push_back(nx);
        const int x = static_cast<int>(m_.target(nx).idx());
        if (occupied(x)) s.free = false;
        h = nx;
      }
      return s;
    };
    Side sa = make_side(ho, hi), sb = make_side(hi, ho);
    // side b runs counter-clockwise from hi to ho: reverse it so both run from ho to hi
    std::reverse(sb.spokes.begin(), sb.spokes.end());
    Side* best = nullptr;
    for (Side* s : {&sa, &sb})
      if (s->free && s->angle < std::numbers::pi - 1e-6 && (!best || s->angle < best->angle))
        best = s;
    if (!best) return false;
    // Unfold the fan around u: ho along the x axis, the spokes at their cumulative angles.
    const double lo = (pos(Vertex(un)) - pu).norm(), li = (pos(Vertex(up)) - pu).norm();
    std::vector<double> theta;
    double acc = 0.0;
    Halfedge prev = ho;
    for (Halfedge h : best->spokes) {
      acc += angle_between(prev, h);
      theta.push_back(acc);
      prev = h;
    }
    acc += angle_between(prev, hi);
    const Vec2 p0(lo, 0.0), p1 = li * Vec2(std::cos(acc), std::sin(acc));
    const double straight = (p1 - p0).norm();
    if (straight > (lo + li) * (1.0 - 1e-9)) return false;
    const Vec2 dseg = p1 - p0;
    auto cross = [](const Vec2& x, const Vec2& y) { return x.x() * y.y() - x.y() * y.x(); };
    // Where the segment crosses each spoke: a split at t, or (t >= kThroughEnd, or the piece
    // beyond the crossing would be shorter than min_piece_) through the spoke's far end.
    std::vector<double> tpar;
    double piece_length = 0.0;
    Vec2 last = p0;
    for (std::size_t j = 0; j < theta.size(); ++j) {
      const Vec2 d(std::cos(theta[j]), std::sin(theta[j]));
      const double den = cross(d, dseg);
      if (std::abs(den) < 1e-300) return false;
      const double r = cross(p0, dseg) / den;
      const Halfedge h = best->spokes[j];
      const double len = (pos(m_.target(h)) - pu).norm();
      double t = r / len;
      if (!(t > kMinSplit) || !(t * len >= min_piece_)) return false;
      if (t >= kThroughEnd || !((1.0 - t) * len >= min_piece_)) t = 1.0;
      tpar.push_back(t);
      const Vec2 at = t * len * d;
      piece_length += (at - last).norm();
      last = at;
    }
    piece_length += (p1 - last).norm();
    if (!(piece_length < (lo + li) * (1.0 - 1e-9))) return false;
    // Apply: split the spokes (by vertex pairs, halfedges change with the splits).
    std::vector<int> spoke_end;
    for (Halfedge h : best->spokes) spoke_end.push_back(static_cast<int>(m_.target(h).idx()));
    std::vector<int> mids;
    for (std::size_t j = 0; j < spoke_end.size(); ++j) {
      if (tpar[j] == 1.0) {
        mids.push_back(spoke_end[j]);
        continue;
      }
      const Halfedge h = find_halfedge(u, spoke_end[j]);
      mids.push_back(static_cast<int>(split_edge(h, tpar[j]).idx()));
    }
    // new piece from up to un: the crossings in reverse spoke order (spokes run from ho to hi)
    std::vector<int> piece{up};
    for (auto it = mids.rbegin(); it != mids.rend(); ++it) piece.push_back(*it);
    piece.push_back(un);
    for (std::size_t k = 0; k + 1 < piece.size(); ++k)
      if (find_halfedge(piece[k], piece[k + 1]) == Halfedge())
        throw SolverError("trace_surface_paths: internal error while straightening path " +
                          std::to_string(e));
    // unmark the old edges and u, mark the new piece
    epath_[m_.edge(find_halfedge(u, up)).idx()] = -1;
    epath_[m_.edge(find_halfedge(u, un)).idx()] = -1;
    uncommit_vertex(u);
    for (std::size_t k = 1; k + 1 < piece.size(); ++k) vpath_[piece[k]] = e;
    for (std::size_t k = 0; k + 1 < piece.size(); ++k)
      epath_[m_.edge(find_halfedge(piece[k], piece[k + 1])).idx()] = e;
    path.erase(path.begin() + static_cast<std::ptrdiff_t>(i));
    path.insert(path.begin() + static_cast<std::ptrdiff_t>(i), piece.begin() + 1, piece.end() - 1);
    return true;
  }

  void straighten(int e) {
    for (int pass = 0; pass < 64; ++pass) {
      bool changed = false;
      for (std::size_t i = 1; i + 1 < paths_[e].size(); ++i)
        if (shorten_at(e, i)) changed = true;
      if (!changed) break;
    }
    const auto& path = paths_[e];
    const int a = g_.edges[e][0], b = g_.edges[e][1];
    set_out(a, b, find_halfedge(path[0], path[1]));
    set_out(b, a, find_halfedge(path.back(), path[path.size() - 2]));
  }
};

// Spanning tree (Kruskal, boundary arcs pre-joined) by increasing length, then the other edges
// by increasing length; `first` edges go ahead of everything (retries).
std::vector<int> trace_order(const SurfaceMesh& mesh, const BaseMesh& base, const BaseGraph& g,
                             std::uint64_t seed, const std::vector<int>& first) {
  const int ne = static_cast<int>(g.edges.size());
  std::vector<double> len(ne);
  std::vector<std::uint64_t> tie(ne);
  for (int e = 0; e < ne; ++e) {
    len[e] = (vec(mesh.point(Vertex(base.vertices[g.edges[e][0]]))) -
              vec(mesh.point(Vertex(base.vertices[g.edges[e][1]]))))
                 .norm();
    tie[e] = mix(seed ^ mix(static_cast<std::uint64_t>(e)));
  }
  std::vector<int> idx(ne);
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(),
            [&](int x, int y) { return len[x] != len[y] ? len[x] < len[y] : tie[x] < tie[y]; });
  std::vector<int> parent(g.nv);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<char> interior(ne);
  for (int e = 0; e < ne; ++e) {
    interior[e] = g.edge_faces[e][0] >= 0 && g.edge_faces[e][1] >= 0;
    if (!interior[e]) parent[find(g.edges[e][0])] = find(g.edges[e][1]);
  }
  std::vector<int> order(first.begin(), first.end()), rest;
  std::vector<char> used(ne, 0);
  for (int e : first) used[e] = 1;
  for (int e : first) parent[find(g.edges[e][0])] = find(g.edges[e][1]);
  for (int e : idx) {
    if (!interior[e] || used[e]) continue;
    const int ra = find(g.edges[e][0]), rb = find(g.edges[e][1]);
    if (ra != rb) {
      parent[ra] = rb;
      order.push_back(e);
    } else {
      rest.push_back(e);
    }
  }
  order.insert(order.end(), rest.begin(), rest.end());
  return order;
}

}  // namespace

SurfacePaths trace_surface_paths(const SurfaceMesh& mesh, const BaseMesh& base,
                                 const SurfacePathsOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (mesh.has_garbage())
    throw InputError("trace_surface_paths: the mesh has removed elements (collect_garbage first)");
  for (Face f : mesh.faces())
    if (CGAL::halfedges_around_face(mesh.halfedge(f), mesh).size() != 3)
      throw InputError("trace_surface_paths: face " + std::to_string(f.idx()) +
                       " is not a triangle");
  const int n = static_cast<int>(mesh.num_vertices());
  if (base.vertices.size() < 3 || base.faces.empty())
    throw InputError("trace_surface_paths: the base mesh is empty");
  {
    std::vector<char> seen(n, 0);
    for (std::size_t i = 0; i < base.vertices.size(); ++i) {
      const int v = base.vertices[i];
      if (v < 0 || v >= n)
        throw InputError("trace_surface_paths: base vertex " + std::to_string(i) +
                         " names mesh vertex " + std::to_string(v) + ", out of range");
      if (seen[v]++)
        throw InputError("trace_surface_paths: mesh vertex " + std::to_string(v) +
                         " is two base vertices");
    }
  }
  if (!base.region.empty() && base.region.size() != static_cast<std::size_t>(n))
    throw InputError("trace_surface_paths: base.region has " + std::to_string(base.region.size()) +
                     " entries, the mesh " + std::to_string(n) + " vertices");
  for (int r : base.region)
    if (r >= static_cast<int>(base.vertices.size()))
      throw InputError("trace_surface_paths: base.region names base vertex " + std::to_string(r) +
                       ", out of range");
  const BaseGraph graph = make_base_graph(base);
  {
    const int chi_base =
        graph.nv - static_cast<int>(graph.edges.size()) + static_cast<int>(base.faces.size());
    if (chi_base != euler_characteristic(mesh))
      throw TopologyError("trace_surface_paths: the base mesh has Euler characteristic " +
                          std::to_string(chi_base) + ", the mesh " +
                          std::to_string(euler_characteristic(mesh)) +
                          ": they must have the same genus and boundary loops");
  }

  SurfacePaths out;
  std::vector<int> first;
  std::string last_error;
  constexpr int attempts = 4;
  for (int attempt = 0; attempt < attempts; ++attempt) {
    Tracer tracer(mesh, base, graph, options.straighten);
    if (attempt >= 2) tracer.refine_all_faces();
    tracer.embed_boundary();
    const std::vector<int> order =
        trace_order(mesh, base, graph, options.seed + static_cast<std::uint64_t>(attempt), first);
    TraceFailure failure;
    bool ok = tracer.trace(order, failure);
    std::string error;
    std::vector<int> face_patch;
    if (ok) {
      error = tracer.verify(face_patch);
      ok = error.empty();
    } else {
      error = failure.what;
      if (std::find(first.begin(), first.end(), failure.edge) == first.end())
        first.insert(first.begin(), failure.edge);
    }
    out.reroutes += tracer.widenings;
    if (ok) {
      out.refined = std::move(tracer.mesh());
      out.base_edges = graph.edges;
      out.paths = tracer.paths();
      out.face_patch = std::move(face_patch);
      out.edge_splits += tracer.edge_splits;
      out.face_splits += tracer.face_splits;
      if (attempt > 0)
        out.warnings.push_back("surface paths needed " + std::to_string(attempt + 1) +
                               " attempts (last failure: " + last_error + ")");
      out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return out;
    }
    last_error = error;
    // every path of the failed attempt is traced again
    out.reroutes += static_cast<int>(order.size());
  }
  throw SolverError("trace_surface_paths: no valid set of surface paths after " +
                    std::to_string(attempts) + " attempts (" + last_error +
                    "); try a larger base mesh (more base faces)");
}

}  // namespace mercator
