// remesh_quad (thesis 3.3): dimension (m0 2^J, n0 2^J), valence 4 inside, corners at the chosen
// vertices, every grid vertex on the input surface and the boundary ones on the input boundary,
// (3.1) with weights 1/4 solved exactly, area weights converge and even out the quad sizes,
// and the documented throws.
#include <mercator/error.hpp>
#include <mercator/remesh/quad.hpp>

#include "remesh/remesh_test_util.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <utility>
#include <vector>

namespace mercator::testing {
namespace {

std::vector<int> loop_ids(const SurfaceMesh& m) {
  std::vector<int> ids;
  const std::vector<BoundaryLoop> loops = boundary_loops(m);
  for (Vertex v : loops[0].vertices) ids.push_back(static_cast<int>(v.idx()));
  return ids;
}

TEST(RemeshQuad, DimensionValenceAndCorners) {
  const SurfaceMesh input = load_mesh("nefertiti.off");
  const std::vector<int> loop = loop_ids(input);
  const std::size_t n = loop.size();
  QuadRemeshOptions o;
  o.base_u = 2;
  o.base_v = 1;
  o.levels = 3;
  o.corners = {loop[0], loop[n / 4], loop[n / 2], loop[3 * n / 4]};
  const QuadRemesh q = remesh_quad(input, o);
  EXPECT_EQ(q.m, 16);
  EXPECT_EQ(q.n, 8);
  ASSERT_EQ(q.points.size(), 17u * 9u);
  ASSERT_EQ(q.uv.size(), q.points.size());
  EXPECT_EQ(std::set<int>(q.corners.begin(), q.corners.end()),
            std::set<int>(o.corners.begin(), o.corners.end()));
  const int grid_corner[4] = {0, q.m * (q.n + 1), q.m * (q.n + 1) + q.n, q.n};
  for (int k = 0; k < 4; ++k) {
    const Point3& c = input.point(Vertex(q.corners[k]));
    EXPECT_EQ(q.points[grid_corner[k]], Vec3(c.x(), c.y(), c.z())) << "corner " << k;
  }
  const SurfaceMesh quads = q.mesh();
  EXPECT_EQ(quads.number_of_faces(), 16u * 8u);
  for (Face f : quads.faces()) EXPECT_EQ(quads.degree(f), 4u);
  std::size_t interior = 0;
  for (Vertex v : quads.vertices())
    if (!quads.is_border(v)) {
      EXPECT_EQ(quads.degree(v), 4u);
      ++interior;
    }
  EXPECT_EQ(interior, 15u * 7u);
  EXPECT_EQ(genus(quads), 0);
  EXPECT_EQ(boundary_loops(quads).size(), 1u);
}

// The progress callback sees every level once, in order, with fractions that never go back,
// and ends at 1.
TEST(RemeshQuad, ProgressReportsEveryLevelInOrder) {
  QuadRemeshOptions o;
  o.levels = 3;
  std::vector<std::pair<std::string, double>> calls;
  o.progress = [&](const std::string& stage, double f) { calls.emplace_back(stage, f); };
  (void)remesh_quad(load_mesh("nefertiti.off"), o);
  std::vector<std::string> levels;
  for (std::size_t i = 0; i < calls.size(); ++i) {
    if (i > 0) {
      EXPECT_GE(calls[i].second, calls[i - 1].second) << calls[i].first;
    }
    if (calls[i].first.rfind("level ", 0) == 0) levels.push_back(calls[i].first);
  }
  EXPECT_EQ(levels, (std::vector<std::string>{"level 0", "level 1", "level 2", "level 3"}));
  ASSERT_FALSE(calls.empty());
  EXPECT_EQ(calls.back().second, 1.0);
}

TEST(RemeshQuad, VerticesLieOnTheSurfaceAndTheBoundaryOnItsBoundary) {
  for (const char* name : {"nefertiti.off", "three_peaks.off"}) {
    SCOPED_TRACE(name);
    const SurfaceMesh input = load_mesh(name);
    QuadRemeshOptions o;
    o.levels = 4;
    const QuadRemesh q = remesh_quad(input, o);
    EXPECT_LE(max_distance_to_surface(input, q.points), 1e-9 * diagonal(input));
    std::vector<Vec3> boundary;
    for (int r = 0; r <= q.m; ++r)
      for (int s = 0; s <= q.n; ++s)
        if (r == 0 || s == 0 || r == q.m || s == q.n)
          boundary.push_back(q.points[r * (q.n + 1) + s]);
    EXPECT_LE(max_distance_to_boundary(input, boundary), 1e-9 * diagonal(input));
  }
}

TEST(RemeshQuad, UniformWeightsSolveTheFourNeighbourSystem) {
  const SurfaceMesh input = load_mesh("nefertiti.off");
  QuadRemeshOptions o;
  o.levels = 3;
  o.weights = RemeshWeights::uniform;
  const QuadRemesh q = remesh_quad(input, o);
  auto uv = [&](int r, int s) { return q.uv[r * (q.n + 1) + s]; };
  for (int r = 1; r < q.m; ++r)
    for (int s = 1; s < q.n; ++s)
      EXPECT_LE(
          (uv(r, s) - 0.25 * (uv(r - 1, s) + uv(r + 1, s) + uv(r, s - 1) + uv(r, s + 1))).norm(),
          1e-10);
}

double quad_area_spread(const QuadRemesh& q) {
  std::vector<double> area;
  for (int r = 0; r < q.m; ++r)
    for (int s = 0; s < q.n; ++s) {
      const Vec3 &a = q.points[r * (q.n + 1) + s], &b = q.points[(r + 1) * (q.n + 1) + s],
                 &c = q.points[(r + 1) * (q.n + 1) + s + 1], &d = q.points[r * (q.n + 1) + s + 1];
      area.push_back(0.5 * ((b - a).cross(c - a).norm() + (c - a).cross(d - a).norm()));
    }
  double mean = 0.0, sd = 0.0;
  for (double x : area) mean += std::log(x) / area.size();
  for (double x : area) sd += (std::log(x) - mean) * (std::log(x) - mean) / area.size();
  return std::sqrt(sd);
}

TEST(RemeshQuad, AreaWeightsConvergeAndEvenOutQuadSizes) {
  const SurfaceMesh input = load_mesh("nefertiti.off");
  QuadRemeshOptions o;
  o.levels = 4;
  o.weights = RemeshWeights::uniform;
  const QuadRemesh uniform = remesh_quad(input, o);
  o.weights = RemeshWeights::area;
  const QuadRemesh area = remesh_quad(input, o);
  EXPECT_TRUE(area.converged);
  EXPECT_GT(area.iterations, 1);
  EXPECT_LT(quad_area_spread(area), quad_area_spread(uniform));
  EXPECT_LE(max_distance_to_surface(input, area.points), 1e-9 * diagonal(input));
}

// a_u of thesis 3.3 from the lifted grid: the triangles [u, next, previous] of the quads at u,
// times rho = 4 / 2 / 1 at corners / boundary / inside.
std::vector<double> grid_fan_areas(const QuadRemesh& q) {
  const auto id = [&](int r, int s) { return r * (q.n + 1) + s; };
  std::vector<double> a(q.points.size(), 0.0);
  for (int r = 0; r < q.m; ++r)
    for (int s = 0; s < q.n; ++s) {
      const int c[4] = {id(r, s), id(r + 1, s), id(r + 1, s + 1), id(r, s + 1)};
      for (int k = 0; k < 4; ++k) {
        const Vec3& u = q.points[c[k]];
        a[c[k]] += 0.5 * (q.points[c[(k + 1) % 4]] - u).cross(q.points[c[(k + 3) % 4]] - u).norm();
      }
    }
  for (int r = 0; r <= q.m; ++r)
    for (int s = 0; s <= q.n; ++s)
      a[id(r, s)] *= double(1 << ((r == 0 || r == q.m) + (s == 0 || s == q.n)));
  return a;
}

// The largest distance of an interior uv from the a_w-weighted mean of its four neighbours.
double area_residual(const QuadRemesh& q) {
  const std::vector<double> a = grid_fan_areas(q);
  const auto id = [&](int r, int s) { return r * (q.n + 1) + s; };
  double worst = 0.0;
  for (int r = 1; r < q.m; ++r)
    for (int s = 1; s < q.n; ++s) {
      const int w[4] = {id(r - 1, s), id(r + 1, s), id(r, s - 1), id(r, s + 1)};
      Vec2 sum = Vec2::Zero();
      double total = 0.0;
      for (int x : w) {
        sum += a[x] * q.uv[x];
        total += a[x];
      }
      worst = std::max(worst, (sum / total - q.uv[id(r, s)]).norm());
    }
  return worst;
}

double uv_diameter(const QuadRemesh& q) {
  Eigen::AlignedBox2d box;
  for (const Vec2& p : q.uv) box.extend(p);
  return box.diagonal().norm();
}

// The nested iteration (exact solves on the coarse levels, sweeps on the finer ones) and relaxed
// exact solves on every level up to the finest both end at a fixed point of (3.1) with the
// weights (3.2): (3.1) holds at their lifted areas within a few tolerances, and the grids agree
// within 1% of the domain (the sweeps leave a smooth error that (3.1)'s residual barely sees;
// measured 0.4%), while the uniform grid is far from satisfying (3.1) with area weights.
TEST(RemeshQuad, NestedAreaIterationReachesTheExactFinestLevelFixedPoint) {
  const SurfaceMesh input = load_mesh("lion-head.off");
  QuadRemeshOptions o;
  o.levels = 5;
  o.weights = RemeshWeights::area;
  o.area_iteration.max_iterations = 300;
  o.area_iteration.exact_vertices = 100;  // levels 0-3 exact, 4 and 5 by sweeps
  const QuadRemesh nested = remesh_quad(input, o);
  o.area_iteration.exact_vertices = 1 << 30;
  const QuadRemesh exact = remesh_quad(input, o);
  ASSERT_TRUE(nested.converged);
  ASSERT_TRUE(exact.converged);
  ASSERT_EQ(nested.uv.size(), exact.uv.size());
  const double tol = o.area_iteration.tolerance * uv_diameter(exact);
  double apart = 0.0;
  for (std::size_t i = 0; i < exact.uv.size(); ++i)
    apart = std::max(apart, (nested.uv[i] - exact.uv[i]).norm());
  EXPECT_LT(apart, 0.01 * uv_diameter(exact));
  EXPECT_LT(area_residual(nested), 5.0 * tol);
  EXPECT_LT(area_residual(exact), 5.0 * tol);
  o.weights = RemeshWeights::uniform;
  EXPECT_GT(area_residual(remesh_quad(input, o)), 100.0 * tol);
}

TEST(RemeshQuad, Throws) {
  const SurfaceMesh disc = load_mesh("nefertiti.off");
  QuadRemeshOptions o;
  EXPECT_THROW((void)remesh_quad(load_mesh("sphere966.off"), o), TopologyError);
  o.base_u = 0;
  EXPECT_THROW((void)remesh_quad(disc, o), InputError);
  o.base_u = 1;
  o.levels = 13;
  EXPECT_THROW((void)remesh_quad(disc, o), InputError);
  o.levels = 11;  // 4^11 = 4M quads
  o.max_memory_bytes = 1e8;
  EXPECT_THROW((void)remesh_quad(disc, o), InputError);
  o = {};
  o.corners = {0, 1, 2};
  EXPECT_THROW((void)remesh_quad(disc, o), InputError);
}

}  // namespace
}  // namespace mercator::testing
