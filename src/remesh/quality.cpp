// Quality of a remesh (thesis 3.2.2, Fig. 3.14 / 3.15).
#include <mercator/core/flat_mesh.hpp>
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>
#include <mercator/metrics/histogram.hpp>
#include <mercator/remesh/quality.hpp>

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace mercator {
namespace {

using Primitive = CGAL::AABB_face_graph_triangle_primitive<SurfaceMesh>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

std::vector<Vec3> samples(const FlatMesh& m) {
  std::vector<Vec3> s;
  s.reserve(m.num_vertices + m.adjacency.size() / 2 + m.num_faces);
  for (int v = 0; v < m.num_vertices; ++v) s.push_back(m.position(v));
  for (int v = 0; v < m.num_vertices; ++v)
    for (int k = m.adjacency_offsets[v]; k < m.adjacency_offsets[v + 1]; ++k)
      if (m.adjacency[k] > v) s.push_back(0.5 * (m.position(v) + m.position(m.adjacency[k])));
  for (int f = 0; f < m.num_faces; ++f)
    s.push_back((m.position(m.triangles[3 * f]) + m.position(m.triangles[3 * f + 1]) +
                 m.position(m.triangles[3 * f + 2])) /
                3.0);
  return s;
}

Point3 point_of(const Vec3& p) {
  return Point3(p.x(), p.y(), p.z());
}

double min_angle(const FlatMesh& m) {
  double best = std::numbers::pi;
  for (int f = 0; f < m.num_faces; ++f)
    for (int k = 0; k < 3; ++k) {
      const Vec3 p = m.position(m.triangles[3 * f + k]);
      const Vec3 a = m.position(m.triangles[3 * f + (k + 1) % 3]) - p;
      const Vec3 b = m.position(m.triangles[3 * f + (k + 2) % 3]) - p;
      best = std::min(best, std::atan2(a.cross(b).norm(), a.dot(b)));
    }
  return best * 180.0 / std::numbers::pi;
}

void mean_and_stddev(const std::vector<double>& x, double& mean, double& sd) {
  double s = 0.0, s2 = 0.0;
  std::size_t n = 0;
  for (double v : x)
    if (std::isfinite(v)) {
      s += v;
      s2 += v * v;
      ++n;
    }
  mean = n ? s / double(n) : 0.0;
  sd = n ? std::sqrt(std::max(0.0, s2 / double(n) - mean * mean)) : 0.0;
}

}  // namespace

double max_distance_to_surface(const SurfaceMesh& mesh, const std::vector<Vec3>& points) {
  Tree tree(faces(mesh).first, faces(mesh).second, mesh);
  tree.build();
  tree.accelerate_distance_queries();
  if (points.empty()) return 0.0;
  (void)tree.squared_distance(point_of(points[0]));  // any lazy construction happens here
  // Queries of the built tree are read-only: parallel over the points, largest distance kept.
  const double d2 = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, points.size(), 2048), 0.0,
      [&](const tbb::blocked_range<std::size_t>& range, double best) {
        for (std::size_t i = range.begin(); i < range.end(); ++i)
          best = std::max(best, tree.squared_distance(point_of(points[i])));
        return best;
      },
      [](double a, double b) { return std::max(a, b); });
  return std::sqrt(d2);
}

RemeshQuality measure_remesh_quality(const SurfaceMesh& input, const SurfaceMesh& remesh) {
  if (input.number_of_faces() == 0 || remesh.number_of_faces() == 0)
    throw InputError("measure_remesh_quality: a mesh has no faces");
  const FlatMesh in = flatten(input), re = flatten(remesh);
  const double diag = bounding_box(input).diagonal();
  const double scale = diag > 0.0 ? 1.0 / diag : 1.0;
  RemeshQuality q;
  q.hausdorff_remesh_to_input = scale * max_distance_to_surface(input, samples(re));
  q.hausdorff_input_to_remesh = scale * max_distance_to_surface(remesh, samples(in));
  q.min_angle_degrees = min_angle(re);
  std::vector<double> size = relative_triangle_sizes(remesh);
  for (double& s : size) s = s > 0.0 ? std::log(s) : std::numeric_limits<double>::quiet_NaN();
  double mean = 0.0;
  mean_and_stddev(size, mean, q.relative_size_spread);
  mean_and_stddev(triangle_shape_deformation(remesh), q.shape_mean, q.shape_spread);
  int interior = 0, six = 0;
  for (int v = 0; v < re.num_vertices; ++v)
    if (!re.on_boundary[v]) {
      ++interior;
      six += re.degree(v) == 6;
    }
  q.valence6_share = interior ? double(six) / interior : 0.0;
  return q;
}

}  // namespace mercator
