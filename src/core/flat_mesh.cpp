// Flat-array extraction of a SurfaceMesh: one pass over vertices and faces, no per-vertex vectors.
#include <mercator/core/flat_mesh.hpp>
#include <mercator/error.hpp>

#include <algorithm>
#include <string>

namespace mercator {

FlatMesh flatten(const SurfaceMesh& mesh) {
  if (mesh.has_garbage())
    throw InputError(
        "cannot flatten the mesh: it has removed elements; call collect_garbage() first");
  FlatMesh flat;
  const std::size_t nv = mesh.number_of_vertices();
  const std::size_t nf = mesh.number_of_faces();
  flat.num_vertices = static_cast<int>(nv);
  flat.num_faces = static_cast<int>(nf);

  flat.triangles.resize(3 * nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const Halfedge h = mesh.halfedge(Face(static_cast<SurfaceMesh::size_type>(f)));
    const Halfedge n = mesh.next(h);
    const Halfedge nn = mesh.next(n);
    if (mesh.next(nn) != h)
      throw InputError("face " + std::to_string(f) +
                       " is not a triangle; triangulate the mesh first");
    // Corners in face order, starting at the source of halfedge(f).
    flat.triangles[3 * f] = static_cast<int>(mesh.target(nn).idx());
    flat.triangles[3 * f + 1] = static_cast<int>(mesh.target(h).idx());
    flat.triangles[3 * f + 2] = static_cast<int>(mesh.target(n).idx());
  }

  flat.positions.resize(3 * nv);
  flat.on_boundary.assign(nv, 0);
  flat.adjacency_offsets.resize(nv + 1);
  flat.adjacency.reserve(2 * mesh.number_of_edges());
  flat.adjacency_offsets[0] = 0;
  for (std::size_t i = 0; i < nv; ++i) {
    const Vertex v(static_cast<SurfaceMesh::size_type>(i));
    const Point3& p = mesh.point(v);
    flat.positions[3 * i] = p.x();
    flat.positions[3 * i + 1] = p.y();
    flat.positions[3 * i + 2] = p.z();
    const Halfedge in = mesh.halfedge(v);
    if (in == mesh.null_halfedge()) {  // isolated vertex: no neighbours, counted as boundary
      flat.on_boundary[i] = 1;
      flat.adjacency_offsets[i + 1] = static_cast<int>(flat.adjacency.size());
      continue;
    }
    // Same walk as one_ring_ccw: outgoing halfedges counter-clockwise, rotated to start after
    // the boundary gap.
    const std::size_t begin = flat.adjacency.size();
    std::size_t gap_after = 0;
    bool border = false;
    const Halfedge start = mesh.opposite(in);
    Halfedge h = start;
    do {
      flat.adjacency.push_back(static_cast<int>(mesh.target(h).idx()));
      if (mesh.is_border(h)) {
        border = true;
        gap_after = flat.adjacency.size();
      }
      h = mesh.opposite(mesh.prev(h));
    } while (h != start);
    if (border) {
      flat.on_boundary[i] = 1;
      std::rotate(flat.adjacency.begin() + static_cast<std::ptrdiff_t>(begin),
                  flat.adjacency.begin() + static_cast<std::ptrdiff_t>(gap_after),
                  flat.adjacency.end());
    }
    flat.adjacency_offsets[i + 1] = static_cast<int>(flat.adjacency.size());
  }
  return flat;
}

}  // namespace mercator
