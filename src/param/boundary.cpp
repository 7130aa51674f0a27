// Boundary maps of thesis 1.2.5: circle (chord length, Thm. 1.1 iv), square and rectangle with
// four corners, and the orthogonal projection into the least-squares plane (Prop. 1.3).
#include <mercator/error.hpp>
#include <mercator/param/boundary.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <string>
#include <vector>

namespace mercator {

LeastSquaresPlane fit_plane(std::span<const Vec3> points) {
  if (points.empty()) throw InputError("fit_plane: no points");
  LeastSquaresPlane plane;
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : points) c += p;
  c /= static_cast<double>(points.size());
  // Prop. 1.3: normal = eigenvector of the smallest eigenvalue of sum (v - c)(v - c)^t.
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  for (const Vec3& p : points) a += (p - c) * (p - c).transpose();
  plane.centroid = c;
  if (points.size() >= 2) {
    // closed form (Eigen's computeDirect), eigenvalues ascending; a few times faster than the
    // iterative QR for this 3x3 (called once or twice per point of a cloud, thesis 2.2.1)
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(a);
    plane.normal = eig.eigenvectors().col(0).normalized();
    plane.axis_u = eig.eigenvectors().col(2).normalized();
    plane.axis_v = plane.normal.cross(plane.axis_u).normalized();
  }
  return plane;
}

namespace {

// Twice the signed area of a closed polygon.
double signed_area2(const std::vector<Vec2>& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2& x = p[i];
    const Vec2& y = p[(i + 1) % p.size()];
    a += x.x() * y.y() - x.y() * y.x();
  }
  return a;
}

// Inner angle at boundary vertex v: the sum of the angles of its faces at v.
double inner_angle(const FlatMesh& mesh, int v) {
  const int b = mesh.adjacency_offsets[v], e = mesh.adjacency_offsets[v + 1];
  const Vec3 pv = mesh.position(v);
  double sum = 0.0;
  for (int k = b; k + 1 < e; ++k) {
    const Vec3 e0 = mesh.position(mesh.adjacency[k]) - pv;
    const Vec3 e1 = mesh.position(mesh.adjacency[k + 1]) - pv;
    sum += std::atan2(e0.cross(e1).norm(), e0.dot(e1));
  }
  return sum;
}

std::vector<int> corners_by_angle(const FlatMesh& mesh, std::span<const int> loop,
                                  const std::vector<double>& arc, double length) {
  const int n = static_cast<int>(loop.size());
  std::vector<double> angle(n);
  for (int i = 0; i < n; ++i) angle[i] = inner_angle(mesh, loop[i]);
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return angle[a] < angle[b]; });
  auto cyclic_distance = [&](int a, int b) {
    const double d = std::abs(arc[a] - arc[b]);
    return std::min(d, length - d);
  };
  std::vector<int> chosen;
  for (int i : order) {  // smallest angles first, at least L/8 apart ("reasonably spread")
    if (chosen.size() == 4) break;
    bool far = true;
    for (int c : chosen) far = far && cyclic_distance(i, c) >= length / 8.0;
    if (far) chosen.push_back(i);
  }
  for (int i : order) {  // not enough spread-out corners: take the next smallest angles
    if (chosen.size() == 4) break;
    if (std::find(chosen.begin(), chosen.end(), i) == chosen.end()) chosen.push_back(i);
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

std::vector<int> corners_by_distance(const std::vector<double>& arc, double length) {
  const int n = static_cast<int>(arc.size());
  std::vector<int> chosen{0};
  for (int k = 1; k < 4; ++k) {
    const double target = k * length / 4.0;
    int best = chosen.back() + 1;
    for (int i = chosen.back() + 1; i <= n - (4 - k); ++i)
      if (std::abs(arc[i] - target) < std::abs(arc[best] - target)) best = i;
    chosen.push_back(best);
  }
  return chosen;
}

}  // namespace

BoundaryParameterization map_boundary(const FlatMesh& mesh, std::span<const int> loop,
                                      const BoundaryOptions& options) {
  const int n = static_cast<int>(loop.size());
  const bool polygon = options.map == BoundaryMap::square || options.map == BoundaryMap::rectangle;
  if (n < 3) throw InputError("the boundary loop has " + std::to_string(n) + " vertices; need 3");
  if (polygon && n < 4)
    throw InputError("a " + to_string(options.map) +
                     " boundary needs at least 4 boundary vertices, the loop has 3; use circle");
  for (int v : loop)
    if (v < 0 || v >= mesh.num_vertices)
      throw InputError("boundary vertex id " + std::to_string(v) + " is out of range");
  if (!options.corners.empty() && !polygon)
    throw InputError("corners are only used by the square and rectangle boundaries, not by " +
                     to_string(options.map));

  BoundaryParameterization out;
  out.vertices.assign(loop.begin(), loop.end());
  out.uv.resize(n);
  // arc[i]: chord length from loop[0] to loop[i] along the loop.
  std::vector<double> arc(n + 1, 0.0);
  for (int i = 0; i < n; ++i)
    arc[i + 1] = arc[i] + (mesh.position(loop[(i + 1) % n]) - mesh.position(loop[i])).norm();
  const double length = arc[n];
  if (!(length > 0.0) || !std::isfinite(length))
    throw InputError("the boundary loop has zero or non-finite length; the mesh is degenerate");

  switch (options.map) {
    case BoundaryMap::circle:
    case BoundaryMap::circle_uniform: {
      // Thm. 1.1 (iv) with D_i = 1 / |v_{i+1} - v_i|: alpha_{i+1} = alpha_i + 2 pi |..| / L.
      for (int i = 0; i < n; ++i) {
        const double t =
            options.map == BoundaryMap::circle ? arc[i] / length : static_cast<double>(i) / n;
        const double a = 2.0 * std::numbers::pi * t;
        out.uv[i] = Vec2(std::cos(a), std::sin(a));
      }
      out.width = out.height = 2.0;
      break;
    }
    case BoundaryMap::project: {
      std::vector<Vec3> points(n);
      for (int i = 0; i < n; ++i) points[i] = mesh.position(loop[i]);
      LeastSquaresPlane plane = fit_plane(points);
      for (int i = 0; i < n; ++i) out.uv[i] = plane.project(points[i]);
      if (signed_area2(out.uv) < 0.0) {  // orient the frame so the loop is counter-clockwise
        for (Vec2& p : out.uv) p.y() = -p.y();
      }
      Vec2 lo = out.uv[0], hi = out.uv[0];
      for (const Vec2& p : out.uv) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      out.width = hi.x() - lo.x();
      out.height = hi.y() - lo.y();
      break;
    }
    case BoundaryMap::square:
    case BoundaryMap::rectangle: {
      std::vector<int> corners;
      if (!options.corners.empty()) {
        if (options.corners.size() != 4)
          throw InputError("give exactly four corner vertices, not " +
                           std::to_string(options.corners.size()));
        for (int c : options.corners) {
          const auto it = std::find(loop.begin(), loop.end(), c);
          if (it == loop.end())
            throw InputError("corner vertex " + std::to_string(c) +
                             " is not on the boundary loop; pick boundary vertices");
          corners.push_back(static_cast<int>(it - loop.begin()));
        }
        std::sort(corners.begin(), corners.end());
        if (std::adjacent_find(corners.begin(), corners.end()) != corners.end())
          throw InputError("the four corner vertices must be distinct");
      } else if (options.corner_rule == CornerRule::angle) {
        corners = corners_by_angle(mesh, loop, arc, length);
      } else {
        corners = corners_by_distance(arc, length);
      }
      // Arc lengths of the four sides c_k .. c_{k+1}.
      double side[4];
      for (int k = 0; k < 4; ++k) {
        const int a = corners[k], b = k < 3 ? corners[k + 1] : corners[0] + n;
        side[k] = (b <= n ? arc[b] : length + arc[b - n]) - arc[a];
      }
      double w = 1.0, h = 1.0;
      if (options.map == BoundaryMap::rectangle) {
        w = 0.5 * (side[0] + side[2]);
        h = 0.5 * (side[1] + side[3]);
      }
      const Vec2 corner_uv[5] = {{0, 0}, {w, 0}, {w, h}, {0, h}, {0, 0}};
      for (int k = 0; k < 4; ++k) {
        const int a = corners[k], b = k < 3 ? corners[k + 1] : corners[0] + n;
        const int count = b - a;
        for (int i = a; i < b; ++i) {
          // chord length along the side (thesis: t_{i+1} = t_i + mu / D_i); uniform if the
          // side has zero length.
          const double s = (i <= n ? arc[i] : length + arc[i - n]) - arc[a];
          const double t = side[k] > 0.0 ? s / side[k] : static_cast<double>(i - a) / count;
          out.uv[i % n] = (1.0 - t) * corner_uv[k] + t * corner_uv[k + 1];
        }
        out.uv[a] = corner_uv[k];  // exact corners
      }
      out.corners = corners;
      out.width = w;
      out.height = h;
      break;
    }
  }
  return out;
}

std::vector<std::array<int, 2>> straight_side_chords(const FlatMesh& mesh,
                                                     const BoundaryParameterization& border) {
  std::vector<std::array<int, 2>> chords;
  if (border.corners.size() != 4) return chords;  // circle / project
  const int n = static_cast<int>(border.vertices.size());
  std::vector<int> position(mesh.num_vertices, -1);
  for (int i = 0; i < n; ++i) position[border.vertices[i]] = i;
  const std::vector<int>& c = border.corners;
  // Side k runs along the loop from position c[k] to c[k + 1] (cyclically, corners included).
  auto on_side = [&](int p, int k) {
    const int length = k < 3 ? c[k + 1] - c[k] : c[0] + n - c[3];
    return (p - c[k] + n) % n <= length;
  };
  for (int v : border.vertices) {
    for (int k = mesh.adjacency_offsets[v]; k < mesh.adjacency_offsets[v + 1]; ++k) {
      const int w = mesh.adjacency[k];
      if (w < v || position[w] < 0) continue;
      const int gap = (position[w] - position[v] + n) % n;
      if (gap == 1 || gap == n - 1) continue;  // a boundary edge
      for (int side = 0; side < 4; ++side) {
        if (on_side(position[v], side) && on_side(position[w], side)) {
          chords.push_back({v, w});
          break;
        }
      }
    }
  }
  std::sort(chords.begin(), chords.end());
  return chords;
}

}  // namespace mercator
