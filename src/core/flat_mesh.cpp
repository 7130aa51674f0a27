// Flat-array extraction of a SurfaceMesh: one pass over vertices and faces, no per-vertex vectors.
#include <mercator/core/flat_mesh.hpp>
#include <mercator/error.hpp>

#include "core/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <string>

namespace mercator {

using core_detail::for_range;
using core_detail::keep_least;
using Range = tbb::blocked_range<std::size_t>;

//! Chunk size of the parallel walks.
constexpr std::size_t kGrain = 4096;

FlatMesh flatten(const SurfaceMesh& mesh) {
  if (mesh.has_garbage())
    throw InputError(
        "cannot flatten the mesh: it has removed elements; call collect_garbage() first");
  FlatMesh flat;
  const std::size_t nv = mesh.number_of_vertices();
  const std::size_t nf = mesh.number_of_faces();
  flat.num_vertices = static_cast<int>(nv);
  flat.num_faces = static_cast<int>(nf);

  // Faces and vertices in parallel: the walks through the halfedge arrays are bound by their
  // scattered loads (0.12-0.24 s serial at 1.07M faces).
  flat.triangles.resize(3 * nf);
  std::atomic<std::size_t> first_polygon{nf};
  for_range(
      nf,
      [&](const Range& faces) {
        for (std::size_t f = faces.begin(); f < faces.end(); ++f) {
          const Halfedge h = mesh.halfedge(Face(static_cast<SurfaceMesh::size_type>(f)));
          const Halfedge n = mesh.next(h);
          const Halfedge nn = mesh.next(n);
          if (mesh.next(nn) != h) {
            keep_least(first_polygon, f);
            continue;
          }
          // Corners in face order, starting at the source of halfedge(f).
          flat.triangles[3 * f] = static_cast<int>(mesh.target(nn).idx());
          flat.triangles[3 * f + 1] = static_cast<int>(mesh.target(h).idx());
          flat.triangles[3 * f + 2] = static_cast<int>(mesh.target(n).idx());
        }
      },
      kGrain);
  if (first_polygon.load() < nf)
    throw InputError("face " + std::to_string(first_polygon.load()) +
                     " is not a triangle; triangulate the mesh first");

  // Degrees from the edges (both halfedges of edge e are 2e and 2e + 1), then each ring walked
  // into its own slice.
  flat.adjacency_offsets.assign(nv + 1, 0);
  const std::size_t ne = mesh.number_of_edges();
  for (std::size_t e = 0; e < ne; ++e) {
    const auto h = static_cast<SurfaceMesh::size_type>(2 * e);
    ++flat.adjacency_offsets[mesh.target(Halfedge(h)).idx() + 1];
    ++flat.adjacency_offsets[mesh.target(Halfedge(h + 1)).idx() + 1];
  }
  for (std::size_t i = 0; i < nv; ++i) flat.adjacency_offsets[i + 1] += flat.adjacency_offsets[i];
  flat.adjacency.resize(static_cast<std::size_t>(flat.adjacency_offsets[nv]));
  flat.positions.resize(3 * nv);
  flat.on_boundary.assign(nv, 0);
  std::atomic<std::size_t> first_bad_ring{nv};
  for_range(
      nv,
      [&](const Range& vertices) {
        for (std::size_t i = vertices.begin(); i < vertices.end(); ++i) {
          const Vertex v(static_cast<SurfaceMesh::size_type>(i));
          const Point3& p = mesh.point(v);
          flat.positions[3 * i] = p.x();
          flat.positions[3 * i + 1] = p.y();
          flat.positions[3 * i + 2] = p.z();
          const Halfedge in = mesh.halfedge(v);
          if (in == mesh.null_halfedge()) {  // isolated vertex: no neighbours, counted as boundary
            flat.on_boundary[i] = 1;
            continue;
          }
          // Same walk as one_ring_ccw: outgoing halfedges counter-clockwise, rotated to start after
          // the boundary gap.
          const auto begin = static_cast<std::size_t>(flat.adjacency_offsets[i]);
          const auto end = static_cast<std::size_t>(flat.adjacency_offsets[i + 1]);
          std::size_t at = begin, gap_after = begin;
          bool border = false;
          const Halfedge start = mesh.opposite(in);
          Halfedge h = start;
          do {
            if (at == end) break;  // more halfedges around v than edges at v: not a valid mesh
            flat.adjacency[at++] = static_cast<int>(mesh.target(h).idx());
            if (mesh.is_border(h)) {
              border = true;
              gap_after = at;
            }
            h = mesh.opposite(mesh.prev(h));
          } while (h != start);
          if (at != end || h != start) {
            keep_least(first_bad_ring, i);
            continue;
          }
          if (border) {
            flat.on_boundary[i] = 1;
            std::rotate(flat.adjacency.begin() + static_cast<std::ptrdiff_t>(begin),
                        flat.adjacency.begin() + static_cast<std::ptrdiff_t>(gap_after),
                        flat.adjacency.begin() + static_cast<std::ptrdiff_t>(end));
          }
        }
      },
      kGrain);
  if (first_bad_ring.load() < nv)
    throw InputError("the halfedges around vertex " + std::to_string(first_bad_ring.load()) +
                     " do not form one ring of its edges; the mesh is not valid (repair it)");
  return flat;
}

}  // namespace mercator
