// Helpers of the remesh tests: loading the shared meshes, distances to the input surface and
// its boundary, topology of a remesh.
#pragma once

#include <mercator/core/topology.hpp>
#include <mercator/io/mesh_io.hpp>
#include <mercator/remesh/quality.hpp>

#include <test_data.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

namespace mercator::testing {

inline SurfaceMesh load_mesh(const std::string& name) {
  return read_mesh(mesh_path(name)).mesh;
}

inline std::vector<Vec3> vertex_points(const SurfaceMesh& m) {
  std::vector<Vec3> p;
  for (Vertex v : m.vertices()) p.emplace_back(m.point(v).x(), m.point(v).y(), m.point(v).z());
  return p;
}

inline double diagonal(const SurfaceMesh& m) {
  return bounding_box(m).diagonal();
}

//! Largest distance of the points to the polylines of the mesh's boundary loops (brute force).
inline double max_distance_to_boundary(const SurfaceMesh& m, const std::vector<Vec3>& points) {
  std::vector<std::pair<Vec3, Vec3>> segments;
  for (const BoundaryLoop& loop : boundary_loops(m))
    for (std::size_t i = 0; i < loop.vertices.size(); ++i) {
      const Point3& a = m.point(loop.vertices[i]);
      const Point3& b = m.point(loop.vertices[(i + 1) % loop.vertices.size()]);
      segments.push_back({Vec3(a.x(), a.y(), a.z()), Vec3(b.x(), b.y(), b.z())});
    }
  double worst = 0.0;
  for (const Vec3& p : points) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [a, b] : segments) {
      const Vec3 d = b - a;
      const double s = std::clamp((p - a).dot(d) / std::max(d.squaredNorm(), 1e-300), 0.0, 1.0);
      best = std::min(best, (a + s * d - p).norm());
    }
    worst = std::max(worst, best);
  }
  return worst;
}

}  // namespace mercator::testing
