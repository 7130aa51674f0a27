//! \file flat_mesh.hpp
//! Flat-array views of a SurfaceMesh for numeric hot loops (extracted once, then indexed by int).
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <cstdint>
#include <vector>

namespace mercator {

struct FlatMesh {
  int num_vertices = 0;
  int num_faces = 0;
  std::vector<double> positions;  //!< 3 * num_vertices: x0 y0 z0 x1 ...
  std::vector<int> triangles;     //!< 3 * num_faces, counter-clockwise corners
  //! CSR, num_vertices + 1 entries: the neighbours of v are adjacency[offsets[v] .. offsets[v+1])
  std::vector<int> adjacency_offsets;
  std::vector<int> adjacency;  //!< neighbours in counter-clockwise one-ring order (one_ring_ccw)
  std::vector<std::uint8_t> on_boundary;  //!< 1 for boundary vertices

  [[nodiscard]] Vec3 position(int v) const {
    return {positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]};
  }
  [[nodiscard]] int degree(int v) const { return adjacency_offsets[v + 1] - adjacency_offsets[v]; }
};

//! Extracts the flat arrays in one pass over vertices and faces, in parallel from 20000 of them
//! (0.10-0.17 s at 1.07M faces on two cores: bound by the halfedge walks' scattered loads).
//! Vertex and face ids equal the mesh's indices. Triangle f lists source(halfedge(f)) first, then
//! follows the face. adjacency of v equals one_ring_ccw(mesh, v); isolated vertices have degree 0
//! and on_boundary = 1 (as in boundary_vertices()).
//! \throw InputError if the mesh has removed elements (call collect_garbage() first), a face
//!        that is not a triangle, or a vertex whose halfedges do not form one ring of its edges.
[[nodiscard]] FlatMesh flatten(const SurfaceMesh& mesh);

}  // namespace mercator
