// Regular quadrilateral remeshing of a disc (thesis 3.3): four corners, a grid of dimension
// (m0 2^J, n0 2^J) whose boundary vertices are evenly spaced along each side (the halfway rule
// applied J times to an evenly spaced base), interior vertices by (3.1) with the four grid
// neighbours (area weights: nested over the levels k = 0..J), lifted with phi.
#include <mercator/error.hpp>
#include <mercator/remesh/quad.hpp>

#include "core/stopwatch.hpp"
#include "remesh/detail/disc.hpp"
#include "remesh/detail/locator.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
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

// Level k of the nested area iteration: the grid of (base_u 2^k, base_v 2^k) quads, its boundary
// evenly spaced (place_boundary), the CSR grid neighbours and, per vertex, the input triangle of
// S it was last found in.
struct Level {
  Grid g;
  std::vector<Vec2> uv;
  std::vector<std::uint8_t> fixed;
  std::vector<int> off, adj;
  std::vector<int> hint;
};

Level make_level(const QuadRemeshOptions& o, int k, const BoundaryCurve& curve,
                 const std::vector<int>& corners) {
  Level l;
  l.g = {o.base_u << k, o.base_v << k};
  l.uv.assign(l.g.count(), Vec2::Zero());
  place_boundary(l.g, curve, corners, l.uv);
  l.fixed.assign(l.g.count(), 0);
  for (int r = 0; r <= l.g.m; ++r)
    for (int s = 0; s <= l.g.n; ++s) l.fixed[l.g.id(r, s)] = l.g.boundary(r, s);
  grid_adjacency(l.g, l.off, l.adj);
  l.hint.assign(l.g.count(), -1);
  return l;
}

// The interior of `fine` (twice the quads of `coarse` each way) bilinear from the coarse grid:
// coarse vertices kept, edge midpoints, quad centres; each starts its walk at coarse (r/2, s/2).
// The boundary is already evenly spaced: the coarse boundary points are every other fine one.
void prolong(const Level& coarse, Level& fine) {
  const Grid& c = coarse.g;
  const Grid& f = fine.g;
  for (int r = 0; r <= f.m; ++r)
    for (int s = 0; s <= f.n; ++s) {
      const int v = f.id(r, s);
      fine.hint[v] = coarse.hint[c.id(r / 2, s / 2)];
      if (fine.fixed[v]) continue;
      const int r0 = r / 2, r1 = (r + 1) / 2, s0 = s / 2, s1 = (s + 1) / 2;
      fine.uv[v] = 0.25 * (coarse.uv[c.id(r0, s0)] + coarse.uv[c.id(r1, s0)] +
                           coarse.uv[c.id(r0, s1)] + coarse.uv[c.id(r1, s1)]);
    }
}

// phi at every grid vertex, walking from its hint triangle (which it updates), in parallel.
std::vector<Vec3> lift_level(const TriangleLocator& locator, const DiscParam& disc, Level& l) {
  std::vector<Vec3> p(l.uv.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, l.uv.size(), 4096), [&](const auto& range) {
    for (std::size_t i = range.begin(); i < range.end(); ++i) {
      const Location at = locator.locate(l.uv[i], l.hint[i]);
      l.hint[i] = at.face;
      p[i] = interpolate(at, disc.flat.triangles, disc.positions);
    }
  });
  return p;
}

// The sweeps move each vertex half way to its weighted mean: a full Gauss-Seidel step with the
// weights recomputed before each sweep diverges on the grid (lion-head loop1 J = 8: the largest
// move grows from 0.2% to 1.5% of the domain on level 6), as the plain alternation of exact
// solves does (AreaIterationOptions): linearized, a step w multiplies a mode by
// 1 - w (2 + cos k), whose largest magnitude over k is smallest (0.5) for w = 0.5.
constexpr double kSweepStep = 0.5;

void report(const QuadRemeshOptions& o, const std::string& stage, double fraction) {
  if (o.progress) o.progress(stage, fraction);
}

// Area weights (3.2) with rho = 4 / 2 / 1, nested over the levels (as the subdivision remesher,
// AreaIterationOptions): level 0 from the uniform solve, each finer level from the coarser one;
// levels of at most exact_vertices vertices by relaxed exact solves, finer ones by relaxed
// Gauss-Seidel sweeps with the weights recomputed before each. Leaves the finest level in `finest`.
void iterate_area(const QuadRemeshOptions& o, const BoundaryCurve& curve, const DiscParam& disc,
                  const TriangleLocator& locator, Level& finest, QuadRemesh& q) {
  if (!(o.area_iteration.relaxation > 0.0 && o.area_iteration.relaxation <= 1.0))
    throw InputError("the area-weight relaxation must be in (0, 1]");
  const double tol = o.area_iteration.tolerance * diameter(curve.uv);
  q.iterations = 0;
  Level l;
  for (int k = 0; k <= o.levels; ++k) {
    // Level k is about 3/4 of the work up to it (4^k vertices): before it 4^(k - J - 1) is done.
    report(o, "level " + std::to_string(k), 0.3 + 0.6 * std::pow(4.0, k - o.levels - 1));
    Level next = make_level(o, k, curve, disc.corners);
    const bool exact = next.g.count() <= o.area_iteration.exact_vertices;
    if (k == 0) {
      const auto t0 = Clock::now();
      if (!std::all_of(next.fixed.begin(), next.fixed.end(), [](std::uint8_t f) { return f; }))
        solve_interior(next.off, next.adj, std::vector<double>(next.adj.size(), 1.0), true,
                       next.fixed, next.uv);
      ++q.iterations;
      q.seconds_solve += seconds_since(t0);
    } else {
      prolong(l, next);
    }
    l = std::move(next);
    Settling settling{tol};
    bool settled = false;
    for (int it = 0; it < o.area_iteration.max_iterations && !settled; ++it) {
      const auto t0 = Clock::now();
      std::vector<Vec3> where(l.uv.size());
      if (o.space == RemeshSpace::planar)
        for (std::size_t i = 0; i < l.uv.size(); ++i) where[i] = Vec3(l.uv[i].x(), l.uv[i].y(), 0);
      else
        where = lift_level(locator, disc, l);
      q.seconds_lift += seconds_since(t0);
      const auto t1 = Clock::now();
      const std::vector<double> a = quad_fan_areas(l.g, where);
      const double moved =
          exact ? relaxed_area_solve(l.off, l.adj, a, l.fixed, o.area_iteration.relaxation, l.uv)
                : area_sweep(l.off, l.adj, a, l.fixed, kSweepStep, l.uv);
      ++q.iterations;
      q.seconds_solve += seconds_since(t1);
      settled = settling.done(moved);
    }
    q.converged = q.converged && settled;
  }
  finest = std::move(l);
}

}  // namespace

QuadRemesh remesh_quad(const SurfaceMesh& mesh, const QuadRemeshOptions& o) {
  const auto start = Clock::now();
  check_options(o);
  BoundaryOptions bo;
  bo.map = BoundaryMap::rectangle;
  bo.corners = o.corners;
  report(o, "param", 0.0);
  const DiscParam disc = parameterize_disc(mesh, o.param, bo);
  QuadRemesh q;
  q.seconds_param = disc.seconds;
  q.warnings = disc.warnings;
  const BoundaryCurve curve = boundary_curve(disc, o.space);
  for (int c : disc.corners) q.corners.push_back(disc.loop[c]);
  const TriangleLocator locator(disc.uv, disc.flat.triangles);

  Level l;
  if (o.weights == RemeshWeights::area) {
    iterate_area(o, curve, disc, locator, l, q);
    if (!q.converged)
      q.warnings.push_back("the area weights still moved the vertices after " +
                           std::to_string(o.area_iteration.max_iterations) +
                           " iterations on some level; the last positions are used");
  } else {
    l = make_level(o, o.levels, curve, disc.corners);
    const auto t_solve = Clock::now();
    solve_interior(l.off, l.adj, std::vector<double>(l.adj.size(), 1.0), true, l.fixed, l.uv);
    q.iterations = 1;
    q.seconds_solve = seconds_since(t_solve);
  }
  report(o, "lift", 0.9);
  const auto t_lift = Clock::now();
  q.points = lift_level(locator, disc, l);
  q.seconds_lift += seconds_since(t_lift);
  q.m = l.g.m;
  q.n = l.g.n;
  q.uv = std::move(l.uv);
  // The corners are lifted exactly onto their vertices.
  const Grid& g = l.g;
  const int corner_ids[4] = {g.id(0, 0), g.id(g.m, 0), g.id(g.m, g.n), g.id(0, g.n)};
  for (int k = 0; k < 4; ++k) q.points[corner_ids[k]] = disc.positions[q.corners[k]];
  q.seconds_total = seconds_since(start);
  report(o, "done", 1.0);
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
