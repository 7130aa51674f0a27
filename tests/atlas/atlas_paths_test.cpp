// Tests of trace_surface_paths (include/mercator/atlas/atlas.hpp, thesis 1.4, Fig. 1.38-1.39):
// the paths are disjoint, leave every base vertex in the base's cyclic order, cut the refined mesh
// into one disc per base face bounded by that face's three paths, are close to geodesics, and the
// refinement keeps the input's vertices and surface.
#include <mercator/atlas/atlas.hpp>
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>

#include <gtest/gtest.h>

#include "param/param_test_meshes.hpp"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>

#include <cmath>
#include <map>
#include <set>

namespace mercator {
namespace {

// Octahedron (or tetrahedron) with `levels` midpoint subdivisions, projected to the unit sphere.
// The first vertices are the coarse ones; `coarse` receives the coarse faces (outward).
SurfaceMesh subdivided_sphere(bool octahedron, int levels,
                              std::vector<std::array<int, 3>>* coarse) {
  std::vector<Vec3> p;
  std::vector<std::array<int, 3>> f;
  if (octahedron) {
    p = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    f = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  } else {
    p = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
    f = {{0, 1, 2}, {0, 2, 3}, {0, 3, 1}, {1, 3, 2}};
  }
  for (auto& t : f)  // orient outward
    if ((p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]).dot(p[t[0]] + p[t[1]] + p[t[2]]) < 0)
      std::swap(t[1], t[2]);
  for (Vec3& x : p) x.normalize();
  if (coarse) *coarse = f;
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::pair{std::min(a, b), std::max(a, b)};
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      p.push_back((p[a] + p[b]).normalized());
      return mid[key] = static_cast<int>(p.size()) - 1;
    };
    std::vector<std::array<int, 3>> g;
    for (const auto& t : f) {
      const int a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      g.push_back({t[0], a, c});
      g.push_back({a, t[1], b});
      g.push_back({c, b, t[2]});
      g.push_back({a, b, c});
    }
    f = g;
  }
  return testing::make_mesh(p, f);
}

// The base's neighbours of every base vertex in counter-clockwise order (an independent
// computation from the faces: in face (v, x, y), y follows x).
std::vector<std::vector<int>> base_rings(const BaseMesh& base) {
  const int nv = static_cast<int>(base.vertices.size());
  std::vector<std::map<int, int>> succ(nv);
  std::vector<std::set<int>> has_pred(nv);
  for (const auto& t : base.faces)
    for (int k = 0; k < 3; ++k) {
      succ[t[k]][t[(k + 1) % 3]] = t[(k + 2) % 3];
      has_pred[t[k]].insert(t[(k + 2) % 3]);
    }
  std::vector<std::vector<int>> rings(nv);
  for (int v = 0; v < nv; ++v) {
    int start = succ[v].begin()->first;
    for (const auto& [x, y] : succ[v])
      if (!has_pred[v].contains(x)) start = x;
    int x = start;
    do {
      rings[v].push_back(x);
      const auto it = succ[v].find(x);
      if (it == succ[v].end()) break;
      x = it->second;
    } while (x != start);
  }
  return rings;
}

// Rotates `a` so that it starts with its smallest element (cyclic comparison).
std::vector<int> canonical_cycle(std::vector<int> a) {
  std::rotate(a.begin(), std::min_element(a.begin(), a.end()), a.end());
  return a;
}

struct CheckOptions {
  double max_length_ratio = 0.0;  // path length / reference length, 0: not checked
  std::function<double(int, int)> reference_length;
};

// Every property of the result that the header promises, checked from scratch.
void check_paths(const SurfaceMesh& mesh, const BaseMesh& base, const SurfacePaths& r,
                 const CheckOptions& check = {}) {
  const SurfaceMesh& t = r.refined;
  const int n = static_cast<int>(mesh.num_vertices());
  ASSERT_GE(static_cast<int>(t.num_vertices()), n);
  // first n vertices unmoved
  for (int v = 0; v < n; ++v) ASSERT_EQ(t.point(Vertex(v)), mesh.point(Vertex(v))) << v;
  // same topology
  EXPECT_EQ(genus(t), genus(mesh));
  EXPECT_EQ(boundary_loops(t).size(), boundary_loops(mesh).size());
  EXPECT_EQ(connected_components(t), 1);
  ASSERT_TRUE(CGAL::is_valid_polygon_mesh(t));
  ASSERT_TRUE(CGAL::is_triangle_mesh(t));
  // new vertices lie on the input surface
  {
    using Primitive = CGAL::AABB_face_graph_triangle_primitive<SurfaceMesh>;
    using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
    Tree tree(faces(mesh).first, faces(mesh).second, mesh);
    const double diag = bounding_box(mesh).diagonal();
    double worst = 0.0;
    for (int v = n; v < static_cast<int>(t.num_vertices()); ++v)
      worst = std::max(worst, std::sqrt(tree.squared_distance(t.point(Vertex(v)))));
    EXPECT_LT(worst, 1e-9 * diag);
  }
  // base edges: every base edge once, a < b
  std::set<std::pair<int, int>> expected;
  for (const auto& f : base.faces)
    for (int k = 0; k < 3; ++k)
      expected.insert({std::min(f[k], f[(k + 1) % 3]), std::max(f[k], f[(k + 1) % 3])});
  ASSERT_EQ(r.base_edges.size(), expected.size());
  ASSERT_EQ(r.paths.size(), expected.size());
  std::set<std::pair<int, int>> got;
  for (const auto& e : r.base_edges) {
    EXPECT_LT(e[0], e[1]);
    got.insert({e[0], e[1]});
  }
  EXPECT_EQ(got, expected);
  // paths: right ends, joined by edges, pairwise disjoint except at shared base ends
  std::vector<int> base_of(t.num_vertices(), -1);
  for (std::size_t b = 0; b < base.vertices.size(); ++b)
    base_of[base.vertices[b]] = static_cast<int>(b);
  std::vector<int> owner(t.num_vertices(), -1);
  std::map<std::pair<int, int>, int> path_edge;  // undirected edge -> path
  for (std::size_t e = 0; e < r.paths.size(); ++e) {
    const auto& p = r.paths[e];
    ASSERT_GE(p.size(), 2u);
    ASSERT_EQ(p.front(), base.vertices[r.base_edges[e][0]]);
    ASSERT_EQ(p.back(), base.vertices[r.base_edges[e][1]]);
    for (std::size_t i = 0; i + 1 < p.size(); ++i) {
      ASSERT_TRUE(CGAL::halfedge(Vertex(p[i]), Vertex(p[i + 1]), t).second)
          << "path " << e << " step " << i << " is no edge";
      const auto key = std::pair{std::min(p[i], p[i + 1]), std::max(p[i], p[i + 1])};
      ASSERT_TRUE(path_edge.emplace(key, static_cast<int>(e)).second) << "edge shared, path " << e;
    }
    for (std::size_t i = 1; i + 1 < p.size(); ++i) {
      ASSERT_EQ(base_of[p[i]], -1) << "path " << e << " passes through a base vertex";
      ASSERT_EQ(owner[p[i]], -1) << "paths " << owner[p[i]] << " and " << e << " share a vertex";
      owner[p[i]] = static_cast<int>(e);
    }
    if (check.max_length_ratio > 0) {
      double len = 0;
      for (std::size_t i = 0; i + 1 < p.size(); ++i)
        len += std::sqrt(CGAL::squared_distance(t.point(Vertex(p[i])), t.point(Vertex(p[i + 1]))));
      const double ref = check.reference_length(r.base_edges[e][0], r.base_edges[e][1]);
      EXPECT_LT(len, check.max_length_ratio * ref) << "path " << e;
    }
  }
  // cyclic order at every base vertex: first edges of its paths around it in T'
  const auto rings = base_rings(base);
  for (std::size_t b = 0; b < base.vertices.size(); ++b) {
    std::map<int, int> first_step;  // neighbouring T' vertex -> base neighbour
    for (std::size_t e = 0; e < r.paths.size(); ++e) {
      const auto& p = r.paths[e];
      if (r.base_edges[e][0] == static_cast<int>(b)) first_step[p[1]] = r.base_edges[e][1];
      if (r.base_edges[e][1] == static_cast<int>(b))
        first_step[p[p.size() - 2]] = r.base_edges[e][0];
    }
    std::vector<int> order;
    for (Vertex x : one_ring_ccw(t, Vertex(base.vertices[b])))
      if (first_step.contains(static_cast<int>(x.idx()))) order.push_back(first_step[x.idx()]);
    ASSERT_EQ(order.size(), rings[b].size()) << "base vertex " << b;
    if (base_rings(base)[b].size() && t.is_border(Vertex(base.vertices[b])))
      EXPECT_EQ(order, rings[b]) << "base vertex " << b;
    else
      EXPECT_EQ(canonical_cycle(order), canonical_cycle(rings[b])) << "base vertex " << b;
  }
  // regions: one per base face, connected, a disc, bounded by exactly its three paths with the
  // face on their left
  ASSERT_EQ(r.face_patch.size(), t.num_faces());
  const int nbf = static_cast<int>(base.faces.size());
  std::vector<int> count(nbf, 0);
  for (int p : r.face_patch) {
    ASSERT_GE(p, 0);
    ASSERT_LT(p, nbf);
    ++count[p];
  }
  for (int f = 0; f < nbf; ++f) EXPECT_GT(count[f], 0) << "base face " << f << " has no faces";
  std::map<std::pair<int, int>, int> dir_face;  // directed base edge -> base face
  for (int f = 0; f < nbf; ++f)
    for (int k = 0; k < 3; ++k) dir_face[{base.faces[f][k], base.faces[f][(k + 1) % 3]}] = f;
  std::vector<std::set<int>> verts(nbf);
  std::vector<int> nfaces(nbf, 0), nedges2(nbf, 0);
  std::vector<std::set<int>> boundary_paths(nbf);
  std::vector<int> boundary_edges(nbf, 0);
  for (Face f : t.faces()) {
    const int pf = r.face_patch[f.idx()];
    ++nfaces[pf];
    for (Halfedge h : CGAL::halfedges_around_face(t.halfedge(f), t)) {
      verts[pf].insert(static_cast<int>(t.target(h).idx()));
      const Face o = t.face(t.opposite(h));
      const bool inner = o != t.null_face() && r.face_patch[o.idx()] == pf;
      nedges2[pf] += inner ? 1 : 2;
      if (inner) continue;
      const int s = static_cast<int>(t.source(h).idx()), d = static_cast<int>(t.target(h).idx());
      const auto it = path_edge.find({std::min(s, d), std::max(s, d)});
      ASSERT_NE(it, path_edge.end()) << "patch " << pf << " ends at an edge on no path";
      const int e = it->second;
      const auto& p = r.paths[e];
      const auto at = std::find(p.begin(), p.end(), s);
      const bool forward = at + 1 != p.end() && *(at + 1) == d;
      const int x = forward ? r.base_edges[e][0] : r.base_edges[e][1];
      const int y = forward ? r.base_edges[e][1] : r.base_edges[e][0];
      const auto df = dir_face.find({x, y});
      ASSERT_NE(df, dir_face.end());
      EXPECT_EQ(df->second, pf) << "path " << e << " has the wrong patch on its left";
      boundary_paths[pf].insert(e);
      ++boundary_edges[pf];
    }
  }
  for (int f = 0; f < nbf; ++f) {
    const int chi = static_cast<int>(verts[f].size()) - nedges2[f] / 2 + nfaces[f];
    EXPECT_EQ(chi, 1) << "patch " << f << " is no disc";
    EXPECT_EQ(boundary_paths[f].size(), 3u) << "patch " << f;
    int expected_edges = 0;
    for (int k = 0; k < 3; ++k) {
      const int a = base.faces[f][k], b = base.faces[f][(k + 1) % 3];
      for (std::size_t e = 0; e < r.base_edges.size(); ++e)
        if (r.base_edges[e] == std::array{std::min(a, b), std::max(a, b)}) {
          EXPECT_TRUE(boundary_paths[f].contains(static_cast<int>(e))) << "patch " << f;
          expected_edges += static_cast<int>(r.paths[e].size()) - 1;
        }
    }
    EXPECT_EQ(boundary_edges[f], expected_edges) << "patch " << f;
  }
  // connected patches: flood fill inside each patch reaches all its faces
  std::vector<char> seen(t.num_faces(), 0);
  std::vector<int> comps(nbf, 0);
  for (Face f0 : t.faces()) {
    if (seen[f0.idx()]) continue;
    const int pf = r.face_patch[f0.idx()];
    ++comps[pf];
    std::vector<Face> stack{f0};
    seen[f0.idx()] = 1;
    while (!stack.empty()) {
      const Face f = stack.back();
      stack.pop_back();
      for (Halfedge h : CGAL::halfedges_around_face(t.halfedge(f), t)) {
        const Face o = t.face(t.opposite(h));
        if (o == t.null_face() || seen[o.idx()] || r.face_patch[o.idx()] != pf) continue;
        seen[o.idx()] = 1;
        stack.push_back(o);
      }
    }
  }
  for (int f = 0; f < nbf; ++f) EXPECT_EQ(comps[f], 1) << "patch " << f << " is not connected";
}

BaseMesh coarse_base(const std::vector<std::array<int, 3>>& faces, int nv) {
  BaseMesh base;
  for (int v = 0; v < nv; ++v) base.vertices.push_back(v);
  base.faces = faces;
  return base;
}

double great_circle(const SurfaceMesh& m, const BaseMesh& base, int a, int b) {
  const Point3 p = m.point(Vertex(base.vertices[a])), q = m.point(Vertex(base.vertices[b]));
  const Vec3 x(p.x(), p.y(), p.z()), y(q.x(), q.y(), q.z());
  return std::atan2(x.cross(y).norm(), x.dot(y)) * 0.5 * (x.norm() + y.norm());
}

TEST(SurfacePaths, OctahedronOnSubdividedSphere) {
  std::vector<std::array<int, 3>> coarse;
  const SurfaceMesh m = subdivided_sphere(true, 4, &coarse);
  const BaseMesh base = coarse_base(coarse, 6);
  for (bool straighten : {false, true}) {
    const SurfacePaths r = trace_surface_paths(m, base, {.straighten = straighten});
    check_paths(m, base, r, {.max_length_ratio = 1.001, .reference_length = [&](int a, int b) {
                               return great_circle(m, base, a, b);
                             }});
    EXPECT_EQ(r.face_patch.size(), r.refined.num_faces());
  }
}

// A tetrahedron whose edges do not follow mesh edges: base vertices are the mesh vertices nearest
// to a rotated tetrahedron's corners; Dijkstra's paths zig-zag, straightened ones approach the
// great circles.
TEST(SurfacePaths, RotatedTetrahedronOnSubdividedSphere) {
  const SurfaceMesh m = subdivided_sphere(true, 4, nullptr);
  const Eigen::Matrix3d rot =
      (Eigen::AngleAxisd(0.4, Vec3::UnitZ()) * Eigen::AngleAxisd(0.3, Vec3::UnitX()))
          .toRotationMatrix();
  std::vector<Vec3> corners{{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  BaseMesh base;
  for (Vec3& c : corners) {
    c = rot * c.normalized();
    int best = 0;
    double bd = 1e300;
    for (Vertex v : m.vertices()) {
      const Point3 p = m.point(v);
      const double d = (Vec3(p.x(), p.y(), p.z()) - c).norm();
      if (d < bd) bd = d, best = static_cast<int>(v.idx());
    }
    base.vertices.push_back(best);
  }
  base.faces = {{0, 1, 2}, {0, 2, 3}, {0, 3, 1}, {1, 3, 2}};
  for (auto& t : base.faces) {
    auto P = [&](int i) {
      const Point3 p = m.point(Vertex(base.vertices[i]));
      return Vec3(p.x(), p.y(), p.z());
    };
    if ((P(t[1]) - P(t[0])).cross(P(t[2]) - P(t[0])).dot(P(t[0]) + P(t[1]) + P(t[2])) < 0)
      std::swap(t[1], t[2]);
  }
  auto ref = [&](int a, int b) { return great_circle(m, base, a, b); };
  const SurfacePaths plain = trace_surface_paths(m, base, {.straighten = false});
  // Paths along edges of this triangulation: at most 2/sqrt(3) = 1.155 times the straight line
  // per triangle strip, plus the detours that keep them disjoint (measured up to 1.166).
  check_paths(m, base, plain, {.max_length_ratio = 1.2, .reference_length = ref});
  // Straightened: within 6% of the great circle (measured 1.004-1.052). Straightening is local
  // (one vertex's fan at a time, only where that fan holds no other path), so a path that Dijkstra
  // routed around the wrong side of an earlier path's neighbourhood keeps some of its detour.
  const SurfacePaths straight = trace_surface_paths(m, base, {.straighten = true});
  check_paths(m, base, straight, {.max_length_ratio = 1.06, .reference_length = ref});
  double plain_total = 0.0, straight_total = 0.0;
  for (const auto& [r, total] : {std::pair{&plain, &plain_total}, {&straight, &straight_total}})
    for (const auto& p : r->paths)
      for (std::size_t i = 0; i + 1 < p.size(); ++i)
        *total += std::sqrt(CGAL::squared_distance(r->refined.point(Vertex(p[i])),
                                                   r->refined.point(Vertex(p[i + 1]))));
  EXPECT_LT(straight_total, 0.97 * plain_total) << "straightening shortens the paths";
  EXPECT_GT(straight.edge_splits, plain.edge_splits);
  // same seed, same output
  const SurfacePaths again = trace_surface_paths(m, base, {.straighten = true});
  EXPECT_EQ(again.paths, straight.paths);
  EXPECT_EQ(again.face_patch, straight.face_patch);
}

TEST(SurfacePaths, RejectsBadInput) {
  std::vector<std::array<int, 3>> coarse;
  const SurfaceMesh m = subdivided_sphere(false, 2, &coarse);
  BaseMesh base = coarse_base(coarse, 4);
  base.vertices[0] = static_cast<int>(m.num_vertices());
  EXPECT_THROW((void)trace_surface_paths(m, base), InputError);
  base = coarse_base(coarse, 4);
  base.faces.pop_back();  // a disc base over a closed mesh
  EXPECT_THROW((void)trace_surface_paths(m, base), Error);
}

}  // namespace
}  // namespace mercator
