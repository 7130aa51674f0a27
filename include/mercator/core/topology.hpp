//! \file topology.hpp
//! Topology queries every algorithm needs: components, boundary loops, Euler characteristic,
//! genus, disc test, one-rings, bounding box and edge-length statistics.
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <cstddef>
#include <vector>

namespace mercator {

//! One closed boundary curve. Vertices are ordered so that the mesh lies to the left of the walk
//! (counter-clockwise around a disc seen from the side its faces are oriented towards).
struct BoundaryLoop {
  std::vector<Vertex> vertices;  //!< loop order, first vertex not repeated at the end
  //! Border halfedges h with source(h) == vertices[i]. CGAL's border halfedges run against the
  //! loop order, so target(halfedges[i]) == vertices[i-1] (cyclically) and face(h) is null.
  std::vector<Halfedge> halfedges;
  double length = 0.0;  //!< sum of the Euclidean lengths of its edges
};

//! All boundary loops, sorted by decreasing length (the longest, usually the outer one, first).
[[nodiscard]] std::vector<BoundaryLoop> boundary_loops(const SurfaceMesh& mesh);

//! Number of connected components (by faces; isolated vertices count as components).
//! \param[out] vertex_component optional, one component id per vertex index (size
//!             mesh.num_vertices(), ids 0..count-1 in order of the smallest vertex; -1 for
//!             removed vertices).
[[nodiscard]] int connected_components(const SurfaceMesh& mesh,
                                       std::vector<int>* vertex_component = nullptr);

//! chi = V - E + F.
[[nodiscard]] int euler_characteristic(const SurfaceMesh& mesh);

//! Genus of an orientable surface, summed over components: g = (2c - chi - b) / 2, where c, chi
//! and b leave isolated vertices out (a point is no surface).
[[nodiscard]] int genus(const SurfaceMesh& mesh);

//! True when the mesh is one connected component with exactly one boundary loop and genus 0
//! (an isolated vertex is a second component, so a disc with one is not a disc).
[[nodiscard]] bool is_disc(const SurfaceMesh& mesh);

//! Vertices on / off the boundary, in index order. Isolated vertices count as boundary
//! vertices (CGAL's is_border convention).
[[nodiscard]] std::vector<Vertex> boundary_vertices(const SurfaceMesh& mesh);
[[nodiscard]] std::vector<Vertex> interior_vertices(const SurfaceMesh& mesh);

//! The neighbours of v in counter-clockwise order (with respect to the face orientation).
//! Consecutive entries span a face (v, ring[i], ring[i+1]); for an interior vertex also
//! (v, ring.back(), ring.front()). For a boundary vertex the ring starts right after the boundary
//! gap, so ring.front() and ring.back() are its two boundary neighbours. For an interior vertex
//! the ring starts at source(halfedge(v)). Empty for an isolated vertex.
[[nodiscard]] std::vector<Vertex> one_ring_ccw(const SurfaceMesh& mesh, Vertex v);

//! Axis-aligned box of the vertices (zero box for an empty mesh).
struct BoundingBox {
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Zero();
  [[nodiscard]] double diagonal() const { return (max - min).norm(); }
};
[[nodiscard]] BoundingBox bounding_box(const SurfaceMesh& mesh);

//! Lengths of all edges: stddev is the population standard deviation; the median of an even
//! count is the mean of the two middle values. All zero for a mesh without edges.
struct EdgeLengthStats {
  std::size_t count = 0;
  double min = 0.0, max = 0.0, mean = 0.0, median = 0.0, stddev = 0.0;
};
[[nodiscard]] EdgeLengthStats edge_length_stats(const SurfaceMesh& mesh);

//! Everything `mercator info` prints about topology, in one pass.
struct TopologySummary {
  std::size_t vertices = 0, edges = 0, faces = 0;
  int components = 0;
  std::vector<double> boundary_loop_lengths;  //!< one per loop, longest first
  int euler_characteristic = 0;
  int genus = 0;
  bool is_disc = false;
};
[[nodiscard]] TopologySummary summarize_topology(const SurfaceMesh& mesh);

}  // namespace mercator
