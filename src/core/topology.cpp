// Topology queries: boundary loops, components, Euler characteristic, genus, one-rings, statistics.
#include <mercator/core/topology.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace mercator {

namespace {

double edge_length(const SurfaceMesh& mesh, Halfedge h) {
  return std::sqrt(CGAL::squared_distance(mesh.point(mesh.source(h)), mesh.point(mesh.target(h))));
}

//! Vertex index range including removed elements (property vectors are indexed by it).
std::size_t vertex_index_range(const SurfaceMesh& mesh) {
  return mesh.num_vertices();
}

//! Component id per vertex index (-1 for removed vertices); returns the number of components.
//! When `face_components` is non-null it receives the number of components that have a face.
int label_components(const SurfaceMesh& mesh, std::vector<int>& label, int* face_components) {
  label.assign(vertex_index_range(mesh), -1);
  std::vector<Vertex> stack;
  int count = 0;
  int with_faces = 0;
  for (Vertex seed : mesh.vertices()) {
    if (label[seed.idx()] >= 0) continue;
    const int id = count++;
    label[seed.idx()] = id;
    if (!mesh.is_isolated(seed)) ++with_faces;
    stack.push_back(seed);
    while (!stack.empty()) {
      const Vertex v = stack.back();
      stack.pop_back();
      if (mesh.is_isolated(v)) continue;
      for (Halfedge h : mesh.halfedges_around_target(mesh.halfedge(v))) {
        const Vertex w = mesh.source(h);
        if (label[w.idx()] < 0) {
          label[w.idx()] = id;
          stack.push_back(w);
        }
      }
    }
  }
  if (face_components) *face_components = with_faces;
  return count;
}

}  // namespace

std::vector<BoundaryLoop> boundary_loops(const SurfaceMesh& mesh) {
  std::vector<BoundaryLoop> loops;
  std::vector<std::uint8_t> visited(mesh.num_halfedges(), 0);
  for (Halfedge start : mesh.halfedges()) {
    if (!mesh.is_border(start) || visited[start.idx()]) continue;
    BoundaryLoop loop;
    // CGAL's border cycles (next()) run clockwise around the hole, with the mesh on the right;
    // walking them backwards (prev()) puts the mesh on the left.
    Halfedge h = start;
    do {
      visited[h.idx()] = 1;
      loop.vertices.push_back(mesh.source(h));
      loop.halfedges.push_back(h);
      loop.length += edge_length(mesh, h);
      h = mesh.prev(h);
    } while (h != start);
    loops.push_back(std::move(loop));
  }
  std::stable_sort(loops.begin(), loops.end(), [](const BoundaryLoop& a, const BoundaryLoop& b) {
    return a.length > b.length;
  });
  return loops;
}

int connected_components(const SurfaceMesh& mesh, std::vector<int>* vertex_component) {
  std::vector<int> label;
  const int count = label_components(mesh, label, nullptr);
  if (vertex_component) *vertex_component = std::move(label);
  return count;
}

int euler_characteristic(const SurfaceMesh& mesh) {
  return static_cast<int>(mesh.number_of_vertices()) - static_cast<int>(mesh.number_of_edges()) +
         static_cast<int>(mesh.number_of_faces());
}

namespace {

int count_boundary_loops(const SurfaceMesh& mesh) {
  std::vector<std::uint8_t> visited(mesh.num_halfedges(), 0);
  int loops = 0;
  for (Halfedge start : mesh.halfedges()) {
    if (!mesh.is_border(start) || visited[start.idx()]) continue;
    ++loops;
    Halfedge h = start;
    do {
      visited[h.idx()] = 1;
      h = mesh.next(h);
    } while (h != start);
  }
  return loops;
}

//! Genus from the components that have faces; isolated vertices (chi = 1, no surface) are left
//! out, so they neither add nor subtract genus.
int genus_from_counts(const SurfaceMesh& mesh, int face_components, int loops) {
  std::size_t isolated = 0;
  for (Vertex v : mesh.vertices())
    if (mesh.is_isolated(v)) ++isolated;
  const int chi = euler_characteristic(mesh) - static_cast<int>(isolated);
  // thesis sec. 1.1: chi = 2c - 2g - b for c orientable components with b boundary loops.
  return (2 * face_components - chi - loops) / 2;
}

}  // namespace

int genus(const SurfaceMesh& mesh) {
  std::vector<int> label;
  int face_components = 0;
  label_components(mesh, label, &face_components);
  return genus_from_counts(mesh, face_components, count_boundary_loops(mesh));
}

bool is_disc(const SurfaceMesh& mesh) {
  if (mesh.number_of_faces() == 0) return false;
  std::vector<int> label;
  int face_components = 0;
  const int components = label_components(mesh, label, &face_components);
  if (components != 1) return false;
  const int loops = count_boundary_loops(mesh);
  return loops == 1 && genus_from_counts(mesh, face_components, loops) == 0;
}

std::vector<Vertex> boundary_vertices(const SurfaceMesh& mesh) {
  std::vector<Vertex> out;
  for (Vertex v : mesh.vertices())
    if (mesh.is_border(v)) out.push_back(v);
  return out;
}

std::vector<Vertex> interior_vertices(const SurfaceMesh& mesh) {
  std::vector<Vertex> out;
  for (Vertex v : mesh.vertices())
    if (!mesh.is_border(v)) out.push_back(v);
  return out;
}

std::vector<Vertex> one_ring_ccw(const SurfaceMesh& mesh, Vertex v) {
  std::vector<Vertex> ring;
  if (mesh.is_isolated(v)) return ring;
  // Outgoing halfedges in counter-clockwise order: h -> opposite(prev(h)). The face of an outgoing
  // h is (v, target(h), target(next(h))); a border h marks the gap after target(h).
  const Halfedge start = mesh.opposite(mesh.halfedge(v));
  Halfedge h = start;
  std::size_t gap_after = ring.max_size();
  do {
    ring.push_back(mesh.target(h));
    if (mesh.is_border(h)) gap_after = ring.size();
    h = mesh.opposite(mesh.prev(h));
  } while (h != start);
  if (gap_after < ring.size())
    std::rotate(ring.begin(), ring.begin() + static_cast<std::ptrdiff_t>(gap_after), ring.end());
  return ring;
}

BoundingBox bounding_box(const SurfaceMesh& mesh) {
  BoundingBox box;
  bool first = true;
  for (Vertex v : mesh.vertices()) {
    const Point3& p = mesh.point(v);
    const Vec3 q(p.x(), p.y(), p.z());
    if (first) {
      box.min = box.max = q;
      first = false;
    } else {
      box.min = box.min.cwiseMin(q);
      box.max = box.max.cwiseMax(q);
    }
  }
  return box;
}

EdgeLengthStats edge_length_stats(const SurfaceMesh& mesh) {
  EdgeLengthStats stats;
  std::vector<double> lengths;
  lengths.reserve(mesh.number_of_edges());
  for (Edge e : mesh.edges()) lengths.push_back(edge_length(mesh, mesh.halfedge(e)));
  stats.count = lengths.size();
  if (lengths.empty()) return stats;
  const auto [lo, hi] = std::minmax_element(lengths.begin(), lengths.end());
  stats.min = *lo;
  stats.max = *hi;
  const double n = static_cast<double>(lengths.size());
  stats.mean = std::accumulate(lengths.begin(), lengths.end(), 0.0) / n;
  double var = 0.0;
  for (double l : lengths) var += (l - stats.mean) * (l - stats.mean);
  stats.stddev = std::sqrt(var / n);  // population standard deviation
  const std::size_t mid = lengths.size() / 2;
  std::nth_element(lengths.begin(), lengths.begin() + static_cast<std::ptrdiff_t>(mid),
                   lengths.end());
  stats.median = lengths[mid];
  if (lengths.size() % 2 == 0) {
    const double below =
        *std::max_element(lengths.begin(), lengths.begin() + static_cast<std::ptrdiff_t>(mid));
    stats.median = 0.5 * (stats.median + below);
  }
  return stats;
}

TopologySummary summarize_topology(const SurfaceMesh& mesh) {
  TopologySummary s;
  s.vertices = mesh.number_of_vertices();
  s.edges = mesh.number_of_edges();
  s.faces = mesh.number_of_faces();
  std::vector<int> label;
  int face_components = 0;
  s.components = label_components(mesh, label, &face_components);
  const std::vector<BoundaryLoop> loops = boundary_loops(mesh);
  for (const BoundaryLoop& loop : loops) s.boundary_loop_lengths.push_back(loop.length);
  s.euler_characteristic = euler_characteristic(mesh);
  s.genus = genus_from_counts(mesh, face_components, static_cast<int>(loops.size()));
  s.is_disc = s.faces > 0 && s.components == 1 && loops.size() == 1 && s.genus == 0;
  return s;
}

}  // namespace mercator
