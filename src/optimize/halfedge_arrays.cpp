// Flat halfedge arrays for the curvatures and the edge swaps (thesis 2.3).
#include "optimize/detail/halfedge_arrays.hpp"

#include <mercator/error.hpp>

#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>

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

[[noreturn]] void throw_not_a_triangle(Face f) {
  throw InputError("face " + std::to_string(f.idx()) +
                   " is not a triangle; triangulate the mesh first");
}

//! The halfedges of face f from halfedge(f) on; false if f is not a triangle.
bool triangle_halfedges(const SurfaceMesh& mesh, Face f, std::array<Halfedge, 3>& out) {
  Halfedge h = mesh.halfedge(f);
  for (int k = 0; k < 3; ++k, h = mesh.next(h)) {
    if (k > 0 && h == mesh.halfedge(f)) return false;
    out[k] = h;
  }
  return h == mesh.halfedge(f);
}

//! The positions of the mesh's vertices, flat. \throw InputError for removed elements or a
//! non-finite coordinate.
std::vector<double> flat_positions(const SurfaceMesh& mesh) {
  if (mesh.has_garbage())
    throw InputError("the mesh has removed elements; call collect_garbage() first");
  std::vector<double> positions(3 * static_cast<std::size_t>(mesh.number_of_vertices()));
  for_each_index(mesh.number_of_vertices(), [&](std::size_t v) {
    const Point3& p = mesh.point(Vertex(static_cast<SurfaceMesh::size_type>(v)));
    for (int k = 0; k < 3; ++k) positions[3 * v + k] = p[k];
  });
  check_finite(positions);
  return positions;
}

// Interleaves the low 21 bits of x, y, z (Morton / Z-order code).
std::uint64_t morton_code(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  auto spread = [](std::uint64_t v) {
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
  };
  return spread(x) | spread(y) << 1 | spread(z) << 2;
}

//! (Z-order code of the centroid, face) of each triangle given by its corners, sorted.
std::vector<std::pair<std::uint64_t, int>> faces_in_z_order(const std::vector<double>& positions,
                                                            const std::vector<int>& corners) {
  auto point = [&](int v) {
    return Vec3(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
  };
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t v = 0; v < positions.size() / 3; ++v) {
    lo = lo.cwiseMin(point(static_cast<int>(v)));
    hi = hi.cwiseMax(point(static_cast<int>(v)));
  }
  const Vec3 scale = (hi - lo).cwiseMax(1e-300).cwiseInverse() * double((1 << 21) - 1) / 3.0;
  std::vector<std::pair<std::uint64_t, int>> keys(corners.size() / 3);
  for_each_index(keys.size(), [&](std::size_t f) {
    const int* t = &corners[3 * f];
    const Vec3 c = (point(t[0]) + point(t[1]) + point(t[2]) - 3.0 * lo).cwiseProduct(scale);
    const auto cell = [](double x) {  // clamped: an overflowing extent gives inf or NaN
      return x > 0.0 ? std::uint32_t(std::min(x, double((1 << 21) - 1))) : 0u;
    };
    keys[f] = {morton_code(cell(c.x()), cell(c.y()), cell(c.z())), static_cast<int>(f)};
  });
  tbb::parallel_sort(keys.begin(), keys.end());  // the keys differ: the same order on any threads
  return keys;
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
  HalfedgeArrays m;
  m.positions = flat_positions(mesh);
  m.num_vertices = static_cast<int>(mesh.number_of_vertices());
  const std::size_t faces = mesh.number_of_faces();
  m.tri.resize(3 * faces);
  m.opp.assign(3 * faces, -1);
  m.edge_of.resize(3 * faces);
  m.edge_half.assign(mesh.number_of_edges(), -1);
  std::vector<int> slot(mesh.number_of_halfedges(), -1);  // CGAL halfedge -> our halfedge
  for (Face f : mesh.faces()) {
    std::array<Halfedge, 3> hs;
    if (!triangle_halfedges(mesh, f, hs)) throw_not_a_triangle(f);
    for (int k = 0; k < 3; ++k) {
      const int s = static_cast<int>(3 * f.idx()) + k;
      m.tri[s] = static_cast<int>(mesh.source(hs[k]).idx());
      m.edge_of[s] = static_cast<int>(mesh.edge(hs[k]).idx());
      m.edge_half[mesh.edge(hs[k]).idx()] = s;
      slot[hs[k].idx()] = s;
    }
  }
  for (Halfedge h : mesh.halfedges()) {
    const int s = slot[h.idx()];
    if (s >= 0) m.opp[s] = slot[mesh.opposite(h).idx()];
  }
  return m;
}

SpatialHalfedges spatial_halfedges_from_mesh(const SurfaceMesh& mesh) {
  SpatialHalfedges out;
  HalfedgeArrays& m = out.arrays;
  std::vector<double> positions = flat_positions(mesh);
  const int n = static_cast<int>(mesh.number_of_vertices());
  const int faces = static_cast<int>(mesh.number_of_faces());
  // face f's halfedges and corners at 3f..3f+2, in the mesh's face order
  std::vector<int> half(3 * static_cast<std::size_t>(faces)), corner(half.size());
  std::vector<std::uint8_t> triangle(faces, 1);
  for_each_index(faces, [&](std::size_t f) {
    std::array<Halfedge, 3> hs;
    triangle[f] = triangle_halfedges(mesh, Face(static_cast<SurfaceMesh::size_type>(f)), hs);
    for (int k = 0; k < 3 && triangle[f]; ++k) {
      half[3 * f + k] = static_cast<int>(hs[k].idx());
      corner[3 * f + k] = static_cast<int>(mesh.source(hs[k]).idx());
    }
  });
  if (const auto bad = std::find(triangle.begin(), triangle.end(), 0); bad != triangle.end())
    throw_not_a_triangle(Face(static_cast<SurfaceMesh::size_type>(bad - triangle.begin())));
  const auto keys = faces_in_z_order(positions, corner);
  std::vector<int> slot(mesh.number_of_halfedges(), -1);  // CGAL halfedge -> our halfedge
  for_each_index(faces, [&](std::size_t i) {
    for (int k = 0; k < 3; ++k) slot[half[3 * keys[i].second + k]] = static_cast<int>(3 * i) + k;
  });
  const std::size_t slots = half.size();
  std::vector<int> mesh_edge_of(slots);
  m.tri.resize(slots);
  m.opp.resize(slots);
  for_each_index(slots, [&](std::size_t s) {
    const std::size_t old = 3 * static_cast<std::size_t>(keys[s / 3].second) + s % 3;
    const Halfedge h(static_cast<SurfaceMesh::size_type>(half[old]));
    m.tri[s] = corner[old];
    m.opp[s] = slot[mesh.opposite(h).idx()];
    mesh_edge_of[s] = static_cast<int>(mesh.edge(h).idx());
  });
  const int edges = static_cast<int>(mesh.number_of_edges());
  std::vector<int> new_edge(edges, -1);
  out.mesh_edge.reserve(edges);
  m.edge_half.assign(edges, -1);
  m.edge_of.resize(slots);
  for (std::size_t s = 0; s < slots; ++s) {
    int& e = new_edge[mesh_edge_of[s]];
    if (e < 0) {
      e = static_cast<int>(out.mesh_edge.size());
      out.mesh_edge.push_back(mesh_edge_of[s]);
      m.edge_half[e] = static_cast<int>(s);
    }
    m.edge_of[s] = e;
  }
  for (int e = 0; e < edges; ++e)  // edges without a triangle keep their place at the end
    if (new_edge[e] < 0) out.mesh_edge.push_back(e);
  std::vector<int> new_vertex(n, -1);
  int next = 0;
  for (int& v : m.tri) {
    if (new_vertex[v] < 0) new_vertex[v] = next++;
    v = new_vertex[v];
  }
  for (int v = 0; v < n; ++v)
    if (new_vertex[v] < 0) new_vertex[v] = next++;
  m.num_vertices = n;
  m.positions.resize(positions.size());
  for_each_index(n, [&](std::size_t v) {
    for (int k = 0; k < 3; ++k) m.positions[3 * new_vertex[v] + k] = positions[3 * v + k];
  });
  return out;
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
