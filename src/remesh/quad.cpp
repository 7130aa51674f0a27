// Regular quadrilateral remeshing of a disc (thesis 3.3): four corners, a grid of dimension
// (m0 2^J, n0 2^J) whose boundary vertices are evenly spaced along each side (the halfway rule
// applied J times to an evenly spaced base), interior vertices by (3.1) with the four grid
// neighbours, lifted with phi.
#include <mercator/error.hpp>
#include <mercator/remesh/quad.hpp>

#include "core/stopwatch.hpp"
#include "remesh/detail/disc.hpp"
#include "remesh/detail/locator.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace mercator {

using namespace remesh_detail;

namespace {

using Clock = std::chrono::steady_clock;

struct Grid {
  int m = 0, n = 0;
  [[nodiscard]] int id(int r, int s) const { return r * (n + 1) + s; }
  [[nodiscard]] int count() const { return (m + 1) * (n + 1); }
  [[nodiscard]] bool boundary(int r, int s) const { return r == 0 || s == 0 || r == m || s == n; }
};

void check_options(const QuadRemeshOptions& o) {
  if (o.base_u < 1 || o.base_v < 1)
    throw InputError("the base grid must be at least 1x1, got " + std::to_string(o.base_u) + "x" +
                     std::to_string(o.base_v));
  if (o.levels < 0 || o.levels > 12)
    throw InputError("levels must be in 0..12, got " + std::to_string(o.levels));
  const double quads = double(o.base_u) * o.base_v * std::pow(4.0, o.levels);
  const double bytes = 300.0 * quads + 64e6;
  if (bytes > o.max_memory_bytes)
    throw InputError("the quad grid would have " + std::to_string(static_cast<long long>(quads)) +
                     " quads, about " + std::to_string(static_cast<long long>(bytes / 1e9 + 0.5)) +
                     " GB, more than the " +
                     std::to_string(static_cast<long long>(o.max_memory_bytes / 1e9)) +
                     " GB allowed; use fewer levels or a smaller base grid");
}

// Boundary parameter of every boundary grid vertex: side k runs from corner k to corner k + 1,
// sides 0 and 2 have m segments, 1 and 3 have n (in t, evenly).
void place_boundary(const Grid& g, const BoundaryCurve& c, const std::vector<int>& corners,
                    std::vector<Vec2>& uv) {
  double t0[4], arc[4];
  for (int k = 0; k < 4; ++k) {
    t0[k] = c.t[corners[k]];
    arc[k] = c.t[corners[(k + 1) % 4]] - t0[k];
    if (arc[k] <= 0.0) arc[k] += c.length;
  }
  for (int r = 0; r <= g.m; ++r) {
    uv[g.id(r, 0)] = c.at(t0[0] + arc[0] * r / g.m);
    uv[g.id(g.m - r, g.n)] = c.at(t0[2] + arc[2] * r / g.m);
  }
  for (int s = 0; s <= g.n; ++s) {
    uv[g.id(g.m, s)] = c.at(t0[1] + arc[1] * s / g.n);
    uv[g.id(0, g.n - s)] = c.at(t0[3] + arc[3] * s / g.n);
  }
}

void grid_adjacency(const Grid& g, std::vector<int>& off, std::vector<int>& adj) {
  off.assign(g.count() + 1, 0);
  adj.clear();
  for (int r = 0; r <= g.m; ++r)
    for (int s = 0; s <= g.n; ++s) {
      if (r < g.m) adj.push_back(g.id(r + 1, s));
      if (s < g.n) adj.push_back(g.id(r, s + 1));
      if (r > 0) adj.push_back(g.id(r - 1, s));
      if (s > 0) adj.push_back(g.id(r, s - 1));
      off[g.id(r, s) + 1] = static_cast<int>(adj.size());
    }
}

double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  return 0.5 * (b - a).cross(c - a).norm();
}

// a_u of thesis 3.3: the fan of triangles [u, n_k, n_k+1] over the quads at u, times rho = 4 at
// corners, 2 on the boundary, 1 inside.
std::vector<double> quad_fan_areas(const Grid& g, const std::vector<Vec3>& p) {
  std::vector<double> a(p.size(), 0.0);
  for (int r = 0; r < g.m; ++r)
    for (int s = 0; s < g.n; ++s) {
      const int q[4] = {g.id(r, s), g.id(r + 1, s), g.id(r + 1, s + 1), g.id(r, s + 1)};
      for (int k = 0; k < 4; ++k)
        a[q[k]] += triangle_area(p[q[k]], p[q[(k + 1) % 4]], p[q[(k + 3) % 4]]);
    }
  for (int r = 0; r <= g.m; ++r)
    for (int s = 0; s <= g.n; ++s) {
      const int sides = (r == 0 || r == g.m) + (s == 0 || s == g.n);
      a[g.id(r, s)] *= sides == 2 ? 4.0 : sides == 1 ? 2.0 : 1.0;
    }
  return a;
}

}  // namespace

QuadRemesh remesh_quad(const SurfaceMesh& mesh, const QuadRemeshOptions& o) {
  const auto start = Clock::now();
  check_options(o);
  BoundaryOptions bo;
  bo.map = BoundaryMap::rectangle;
  bo.corners = o.corners;
  const DiscParam disc = parameterize_disc(mesh, o.param, bo);
  QuadRemesh q;
  q.seconds_param = disc.seconds;
  q.warnings = disc.warnings;
  const BoundaryCurve curve = boundary_curve(disc, o.space);
  for (int c : disc.corners) q.corners.push_back(disc.loop[c]);

  const Grid g{o.base_u << o.levels, o.base_v << o.levels};
  q.m = g.m;
  q.n = g.n;
  q.uv.assign(g.count(), Vec2::Zero());
  place_boundary(g, curve, disc.corners, q.uv);
  std::vector<std::uint8_t> fixed(g.count(), 0);
  for (int r = 0; r <= g.m; ++r)
    for (int s = 0; s <= g.n; ++s) fixed[g.id(r, s)] = g.boundary(r, s);
  std::vector<int> off, adj;
  grid_adjacency(g, off, adj);

  const auto t_solve = Clock::now();
  solve_interior(off, adj, std::vector<double>(adj.size(), 1.0), true, fixed, q.uv);
  q.iterations = 1;
  q.seconds_solve = seconds_since(t_solve);
  const auto t_lift = Clock::now();
  const TriangleLocator locator(disc.uv, disc.flat.triangles);
  auto lift = [&] {
    q.points.resize(q.uv.size());
    for (std::size_t i = 0; i < q.uv.size(); ++i)
      q.points[i] = interpolate(locator.locate(q.uv[i]), disc.flat.triangles, disc.positions);
  };
  lift();
  q.seconds_lift = seconds_since(t_lift);
  if (o.weights == RemeshWeights::area) {
    if (!(o.area_iteration.relaxation > 0.0 && o.area_iteration.relaxation <= 1.0))
      throw InputError("the area-weight relaxation must be in (0, 1]");
    q.converged = false;
    const double size = diameter(q.uv);
    for (int it = 0; it < o.area_iteration.max_iterations && !q.converged; ++it) {
      const auto t0 = Clock::now();
      std::vector<Vec3> where(q.uv.size());
      for (std::size_t i = 0; i < q.uv.size(); ++i)
        where[i] =
            o.space == RemeshSpace::planar ? Vec3(q.uv[i].x(), q.uv[i].y(), 0.0) : q.points[i];
      const std::vector<double> a = quad_fan_areas(g, where);
      std::vector<double> w(adj.size());
      for (std::size_t k = 0; k < adj.size(); ++k) w[k] = a[adj[k]];
      const std::vector<Vec2> before = q.uv;
      solve_interior(off, adj, w, false, fixed, q.uv);
      ++q.iterations;
      double moved = 0.0;
      for (std::size_t i = 0; i < q.uv.size(); ++i) {
        q.uv[i] = before[i] + o.area_iteration.relaxation * (q.uv[i] - before[i]);
        moved = std::max(moved, (q.uv[i] - before[i]).norm());
      }
      q.seconds_solve += seconds_since(t0);
      const auto t1 = Clock::now();
      lift();
      q.seconds_lift += seconds_since(t1);
      q.converged = moved <= o.area_iteration.tolerance * size;
    }
    if (!q.converged)
      q.warnings.push_back("the area weights did not converge in " +
                           std::to_string(o.area_iteration.max_iterations) + " iterations");
  }
  // The corners are lifted exactly onto their vertices.
  const int corner_ids[4] = {g.id(0, 0), g.id(g.m, 0), g.id(g.m, g.n), g.id(0, g.n)};
  for (int k = 0; k < 4; ++k) q.points[corner_ids[k]] = disc.positions[q.corners[k]];
  q.seconds_total = seconds_since(start);
  return q;
}

SurfaceMesh QuadRemesh::mesh() const {
  SurfaceMesh out;
  std::vector<Vertex> v(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    v[i] = out.add_vertex(Point3(points[i].x(), points[i].y(), points[i].z()));
  for (int r = 0; r < m; ++r)
    for (int s = 0; s < n; ++s)
      out.add_face(v[r * (n + 1) + s], v[(r + 1) * (n + 1) + s], v[(r + 1) * (n + 1) + s + 1],
                   v[r * (n + 1) + s + 1]);
  return out;
}

}  // namespace mercator
