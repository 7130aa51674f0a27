// Flat halfedge arrays for the curvatures and the edge swaps (thesis 2.3).
#include "optimize/detail/halfedge_arrays.hpp"

#include <mercator/error.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

namespace mercator::optimize_detail {
namespace {

void check_finite(const std::vector<double>& positions) {
  for (std::size_t i = 0; i < positions.size(); ++i)
    if (!std::isfinite(positions[i]))
      throw InputError("vertex " + std::to_string(i / 3) +
                       " has a non-finite coordinate; remove or fix it");
}

std::string edge_name(int a, int b) {
  return "(" + std::to_string(a) + ", " + std::to_string(b) + ")";
}

}  // namespace

HalfedgeArrays halfedges_from_triangles(const std::vector<double>& positions,
                                        const std::vector<int>& triangles) {
  if (positions.size() % 3 != 0 || triangles.size() % 3 != 0)
    throw InputError("positions and triangles need 3 entries per vertex / triangle, got " +
                     std::to_string(positions.size()) + " and " + std::to_string(triangles.size()));
  check_finite(positions);
  HalfedgeArrays m;
  m.num_vertices = static_cast<int>(positions.size() / 3);
  m.positions = positions;
  m.tri = triangles;
  const int halfedges = static_cast<int>(triangles.size());
  for (int h = 0; h < halfedges; ++h)
    if (triangles[h] < 0 || triangles[h] >= m.num_vertices)
      throw InputError("triangle " + std::to_string(h / 3) + " has vertex id " +
                       std::to_string(triangles[h]) + " out of range [0, " +
                       std::to_string(m.num_vertices) + ")");
  // Sort halfedges by their undirected edge; pairs become opposite halfedges.
  std::vector<std::uint64_t> keys(halfedges);
  for (int h = 0; h < halfedges; ++h) {
    const auto a = static_cast<std::uint64_t>(triangles[h]);
    const auto b = static_cast<std::uint64_t>(triangles[next_half(h)]);
    keys[h] = std::min(a, b) << 32 | std::max(a, b);
  }
  std::vector<int> order(halfedges);
  for (int h = 0; h < halfedges; ++h) order[h] = h;
  std::sort(order.begin(), order.end(),
            [&](int x, int y) { return keys[x] != keys[y] ? keys[x] < keys[y] : x < y; });
  m.opp.assign(halfedges, -1);
  m.edge_of.assign(halfedges, -1);
  for (int i = 0; i < halfedges;) {
    int j = i + 1;
    while (j < halfedges && keys[order[j]] == keys[order[i]]) ++j;
    const int h = order[i];
    const int a = triangles[h], b = triangles[next_half(h)];
    if (a == b)
      throw InputError("triangle " + std::to_string(h / 3) + " repeats vertex " +
                       std::to_string(a) + "; remove degenerate triangles");
    if (j - i > 2)
      throw InputError("edge " + edge_name(a, b) + " is shared by " + std::to_string(j - i) +
                       " triangles (non-manifold); split it into manifold pieces first");
    const int e = static_cast<int>(m.edge_half.size());
    m.edge_half.push_back(h);
    m.edge_of[h] = e;
    if (j - i == 2) {
      const int g = order[i + 1];
      if (triangles[g] == a)
        throw InputError("triangles " + std::to_string(h / 3) + " and " + std::to_string(g / 3) +
                         " run the same way along edge " + edge_name(a, b) +
                         "; orient the triangles consistently");
      m.opp[h] = g;
      m.opp[g] = h;
      m.edge_of[g] = e;
    }
    i = j;
  }
  return m;
}

HalfedgeArrays halfedges_from_mesh(const SurfaceMesh& mesh) {
  if (mesh.has_garbage())
    throw InputError("the mesh has removed elements; call collect_garbage() first");
  HalfedgeArrays m;
  m.num_vertices = static_cast<int>(mesh.number_of_vertices());
  m.positions.resize(3 * static_cast<std::size_t>(m.num_vertices));
  for (Vertex v : mesh.vertices()) {
    const Point3& p = mesh.point(v);
    for (int k = 0; k < 3; ++k) m.positions[3 * v.idx() + k] = p[k];
  }
  check_finite(m.positions);
  const std::size_t faces = mesh.number_of_faces();
  m.tri.resize(3 * faces);
  m.opp.assign(3 * faces, -1);
  m.edge_of.resize(3 * faces);
  m.edge_half.assign(mesh.number_of_edges(), -1);
  std::vector<int> slot(mesh.number_of_halfedges(), -1);  // CGAL halfedge -> our halfedge
  for (Face f : mesh.faces()) {
    Halfedge h = mesh.halfedge(f);
    for (int k = 0; k < 3; ++k, h = mesh.next(h)) {
      if (k > 0 && h == mesh.halfedge(f))
        throw InputError("face " + std::to_string(f.idx()) +
                         " is not a triangle; triangulate the mesh first");
      const int s = static_cast<int>(3 * f.idx()) + k;
      m.tri[s] = static_cast<int>(mesh.source(h).idx());
      m.edge_of[s] = static_cast<int>(mesh.edge(h).idx());
      m.edge_half[mesh.edge(h).idx()] = s;
      slot[h.idx()] = s;
    }
    if (h != mesh.halfedge(f))
      throw InputError("face " + std::to_string(f.idx()) +
                       " is not a triangle; triangulate the mesh first");
  }
  for (Halfedge h : mesh.halfedges()) {
    const int s = slot[h.idx()];
    if (s >= 0) m.opp[s] = slot[mesh.opposite(h).idx()];
  }
  return m;
}

void swap_edge(HalfedgeArrays& m, int e) {
  const int h = m.edge_half[e], g = m.opp[h];
  const int h1 = next_half(h), h2 = prev_half(h);  // b->c, c->a
  const int g1 = next_half(g), g2 = prev_half(g);  // a->d, d->b
  const int a = m.tri[h], b = m.tri[h1], c = m.tri[h2], d = m.tri[g2];
  const int o_bc = m.opp[h1], o_ca = m.opp[h2], o_ad = m.opp[g1], o_db = m.opp[g2];
  const int e_bc = m.edge_of[h1], e_ca = m.edge_of[h2], e_ad = m.edge_of[g1], e_db = m.edge_of[g2];
  // (c, d, b): h = c->d, h1 = d->b, h2 = b->c;  (d, c, a): g = d->c, g1 = c->a, g2 = a->d.
  m.tri[h] = c, m.tri[h1] = d, m.tri[h2] = b;
  m.tri[g] = d, m.tri[g1] = c, m.tri[g2] = a;
  auto link = [&m](int slot, int outer, int edge) {
    m.opp[slot] = outer;
    if (outer >= 0) m.opp[outer] = slot;
    m.edge_of[slot] = edge;
    m.edge_half[edge] = slot;
  };
  link(h1, o_db, e_db);
  link(h2, o_bc, e_bc);
  link(g1, o_ca, e_ca);
  link(g2, o_ad, e_ad);
  m.edge_half[e] = h;
}

}  // namespace mercator::optimize_detail
