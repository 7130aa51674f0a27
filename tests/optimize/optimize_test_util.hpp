// Meshes for the optimize tests: an icosphere, convex hulls of sampled convex surfaces (CGAL
// convex_hull_3), random valid edge flips with CGAL's Euler::flip_edge (independent of our swaps).
#pragma once

#include <mercator/core/surface_mesh.hpp>
#include <mercator/io/mesh_io.hpp>

#include "test_data.hpp"

#include <CGAL/boost/graph/Euler_operations.h>
#include <CGAL/convex_hull_3.h>
#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <utility>
#include <vector>

namespace mercator::testing {

inline SurfaceMesh shared_mesh(const std::string& name) {
  return read_mesh(mesh_path(name)).mesh;
}

//! Icosahedron refined `levels` times by 4-1 splits, vertices projected to radius r.
inline SurfaceMesh icosphere(int levels, double r) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> p = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      p.push_back(0.5 * (p[a] + p[b]));
      return mid[key] = static_cast<int>(p.size()) - 1;
    };
    std::vector<std::array<int, 3>> g;
    for (const auto& x : f) {
      const int ab = midpoint(x[0], x[1]), bc = midpoint(x[1], x[2]), ca = midpoint(x[2], x[0]);
      g.push_back({x[0], ab, ca});
      g.push_back({x[1], bc, ab});
      g.push_back({x[2], ca, bc});
      g.push_back({ab, bc, ca});
    }
    f = g;
  }
  SurfaceMesh m;
  for (const Vec3& q : p) {
    const Vec3 s = r * q.normalized();
    m.add_vertex(Point3(s.x(), s.y(), s.z()));
  }
  for (const auto& x : f) m.add_face(Vertex(x[0]), Vertex(x[1]), Vertex(x[2]));
  return m;
}

//! The convex hull (CGAL convex_hull_3) of n seeded random points on the ellipsoid with
//! semi-axes (ax, ay, az): the convex triangulation of points of a convex surface.
inline SurfaceMesh ellipsoid_hull(int n, unsigned seed, double ax, double ay, double az) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Point3> points;
  for (int i = 0; i < n; ++i) {
    Vec3 d(normal(rng), normal(rng), normal(rng));
    d.normalize();
    points.emplace_back(ax * d.x(), ay * d.y(), az * d.z());
  }
  SurfaceMesh hull;
  CGAL::convex_hull_3(points.begin(), points.end(), hull);
  return hull;
}

//! True when flipping interior edge e keeps a manifold without repeated edges.
inline bool flippable(const SurfaceMesh& m, Edge e) {
  const Halfedge h = m.halfedge(e);
  if (m.is_border(e)) return false;
  const Vertex a = m.source(h), b = m.target(h);
  const Vertex c = m.target(m.next(h)), d = m.target(m.next(m.opposite(h)));
  if (m.degree(a) <= 3 || m.degree(b) <= 3 || c == d) return false;
  return !CGAL::halfedge(c, d, m).second;
}

//! `count` random flips of flippable edges (CGAL's Euler::flip_edge), seeded.
inline void scramble(SurfaceMesh& m, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, m.number_of_edges() - 1);
  for (int done = 0, tries = 0; done < count && tries < 100 * count; ++tries) {
    const Edge e(static_cast<SurfaceMesh::size_type>(pick(rng)));
    if (!flippable(m, e)) continue;
    CGAL::Euler::flip_edge(m.halfedge(e), m);
    ++done;
  }
}

//! Undirected edges as sorted vertex pairs; a set smaller than the edge count means a repeat.
inline std::set<std::pair<int, int>> vertex_pairs(const SurfaceMesh& m) {
  std::set<std::pair<int, int>> pairs;
  for (Edge e : m.edges()) {
    const auto a = static_cast<int>(m.vertex(e, 0).idx()),
               b = static_cast<int>(m.vertex(e, 1).idx());
    pairs.insert(std::minmax(a, b));
  }
  return pairs;
}

}  // namespace mercator::testing
