// A hand-made base mesh and surface paths for the atlas tests (thesis 1.4): the octahedron,
// midpoint-subdivided (1-to-4 splits, the same as an n x n triangle grid per face) into a base
// mesh and further into the mesh, optionally projected to the unit sphere. The chains of fine
// vertices along the base edges are the surface paths, and each fine face belongs to the base
// face it came from. With `upper_half` only the half z >= 0 is kept (a disc bounded by the
// equator: base edges on the mesh boundary).
#pragma once

#include <mercator/atlas/atlas.hpp>

#include <array>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>
#include <utility>
#include <vector>

namespace mercator::testing {

//! Every triangle of (corners, faces) split into an n x n grid of triangles (the same as
//! log2(n) rounds of 1-to-4 midpoint splits when n is a power of two), oriented like its face.
struct GridSubdivision {
  std::vector<Vec3> points;  //!< the corners first (same ids), then the new vertices
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> parent;  //!< per triangle: the face it came from
  //! per edge {a, b} (a < b) of the faces: its n + 1 vertices from a to b
  std::map<std::pair<int, int>, std::vector<int>> edge_chains;
};

inline GridSubdivision grid_subdivide(const std::vector<Vec3>& corners,
                                      const std::vector<std::array<int, 3>>& faces, int n) {
  GridSubdivision g;
  g.points = corners;
  std::map<std::tuple<int, int, int>, int> on_edge;
  const auto edge_vertex = [&](int a, int b, int s) -> int {
    if (s == 0) return a;
    if (s == n) return b;
    if (a > b) std::swap(a, b), s = n - s;
    const auto key = std::make_tuple(a, b, s);
    const auto it = on_edge.find(key);
    if (it != on_edge.end()) return it->second;
    g.points.push_back(corners[a] + (corners[b] - corners[a]) * (double(s) / n));
    on_edge.emplace(key, static_cast<int>(g.points.size()) - 1);
    return static_cast<int>(g.points.size()) - 1;
  };
  for (std::size_t c = 0; c < faces.size(); ++c) {
    const auto [a, b, d] = faces[c];
    // grid point (i, j) = a + i/n (b - a) + j/n (d - a), i + j <= n
    std::vector<std::vector<int>> id(n + 1, std::vector<int>(n + 1, -1));
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i + j <= n; ++i) {
        if (j == 0) {
          id[i][j] = edge_vertex(a, b, i);
        } else if (i == 0) {
          id[i][j] = edge_vertex(a, d, j);
        } else if (i + j == n) {
          id[i][j] = edge_vertex(b, d, j);
        } else {
          g.points.push_back(corners[a] + (corners[b] - corners[a]) * (double(i) / n) +
                             (corners[d] - corners[a]) * (double(j) / n));
          id[i][j] = static_cast<int>(g.points.size()) - 1;
        }
      }
    for (int j = 0; j < n; ++j)
      for (int i = 0; i + j < n; ++i) {
        g.triangles.push_back({id[i][j], id[i + 1][j], id[i][j + 1]});
        g.parent.push_back(static_cast<int>(c));
        if (i + j + 1 < n) {
          g.triangles.push_back({id[i + 1][j], id[i + 1][j + 1], id[i][j + 1]});
          g.parent.push_back(static_cast<int>(c));
        }
      }
    for (int k = 0; k < 3; ++k) {
      const int u = std::min(faces[c][k], faces[c][(k + 1) % 3]);
      const int w = std::max(faces[c][k], faces[c][(k + 1) % 3]);
      if (g.edge_chains.count({u, w})) continue;
      std::vector<int> chain;
      for (int s = 0; s <= n; ++s) chain.push_back(edge_vertex(u, w, s));
      g.edge_chains.emplace(std::make_pair(u, w), std::move(chain));
    }
  }
  return g;
}

struct OctahedronAtlasInput {
  SurfaceMesh mesh;    //!< the subdivided octahedron (= paths.refined)
  BaseMesh base;       //!< base vertex i is mesh vertex i
  SurfacePaths paths;  //!< refined = mesh, paths along the base edges, face_patch
};

//! \param base_levels the base mesh: the octahedron after this many 1-to-4 splits (8 * 4^b faces)
//! \param levels 1-to-4 splits of each base face for the mesh (2^levels segments per base edge)
//! \param sphere project every vertex to the unit sphere (the base vertices first; paths become
//!        arcs, chord-length parameters non-uniform, patches curved)
//! \param upper_half keep the half with z >= 0 only (a disc bounded by the equator)
inline OctahedronAtlasInput octahedron_atlas_input(int base_levels, int levels, bool sphere,
                                                   bool upper_half = false) {
  std::vector<Vec3> corners = {Vec3(1, 0, 0),  Vec3(0, 1, 0), Vec3(-1, 0, 0),
                               Vec3(0, -1, 0), Vec3(0, 0, 1), Vec3(0, 0, -1)};
  // Counter-clockwise seen from outside.
  std::vector<std::array<int, 3>> coarse = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4},
                                            {1, 0, 5}, {2, 1, 5}, {3, 2, 5}, {0, 3, 5}};
  if (upper_half) {
    coarse.resize(4);
    corners.pop_back();
  }
  GridSubdivision b = grid_subdivide(corners, coarse, 1 << base_levels);
  if (sphere)
    for (Vec3& p : b.points) p.normalize();
  GridSubdivision g = grid_subdivide(b.points, b.triangles, 1 << levels);
  if (sphere)
    for (Vec3& p : g.points) p.normalize();

  OctahedronAtlasInput out;
  for (const Vec3& p : g.points) out.mesh.add_vertex(Point3(p.x(), p.y(), p.z()));
  for (const auto& t : g.triangles)
    if (out.mesh.add_face(Vertex(t[0]), Vertex(t[1]), Vertex(t[2])) == out.mesh.null_face())
      throw std::runtime_error("subdivided_octahedron: CGAL rejected a face");

  const int nb = static_cast<int>(b.points.size());
  for (int v = 0; v < nb; ++v) out.base.vertices.push_back(v);
  out.base.faces = b.triangles;
  out.base.region.assign(g.points.size(), -1);
  for (int v = 0; v < nb; ++v) out.base.region[v] = v;
  out.base.genus = 0;
  out.base.boundary_loops = upper_half ? 1 : 0;
  for (const auto& [edge, chain] : g.edge_chains) {
    out.paths.base_edges.push_back({edge.first, edge.second});
    out.paths.paths.push_back(chain);
  }
  out.paths.refined = out.mesh;
  out.paths.face_patch = g.parent;
  return out;
}

//! The octahedron as the base mesh, each face split into 4^levels faces.
inline OctahedronAtlasInput subdivided_octahedron(int levels, bool sphere,
                                                  bool upper_half = false) {
  return octahedron_atlas_input(0, levels, sphere, upper_half);
}

}  // namespace mercator::testing
