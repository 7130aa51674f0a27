// Tests of the remesh's interior system (3.1) (src/remesh/detail/disc.hpp): its dense path for
// small systems (the atlas's patches) and its sparse path give the solution of (3.1).
#include "remesh/detail/disc.hpp"
#include "remesh/detail/split.hpp"

#include <gtest/gtest.h>

#include <random>

namespace mercator::remesh_detail {
namespace {

// A triangle split `levels` times: uv of every vertex (affine image of the barycentric split)
// and the vertices on its boundary.
struct SplitTriangle {
  std::vector<Vec2> uv;
  std::vector<std::uint8_t> on_boundary;
  std::vector<int> off, adj;
};

SplitTriangle split_triangle(int levels, const Vec2& a, const Vec2& b, const Vec2& c) {
  SplitTriangle s;
  std::vector<int> tris = {0, 1, 2};
  s.uv = {a, b, c};
  s.on_boundary = {1, 1, 1};
  for (int j = 0; j < levels; ++j) {
    const Split split = split_one_to_four(static_cast<int>(s.uv.size()), tris);
    for (std::size_t i = 0; i < split.parents.size(); ++i) {
      s.uv.push_back(0.5 * (s.uv[split.parents[i][0]] + s.uv[split.parents[i][1]]));
      s.on_boundary.push_back(split.on_boundary[i]);
    }
    tris = split.triangles;
  }
  triangle_adjacency(static_cast<int>(s.uv.size()), tris, s.off, s.adj);
  return s;
}

int free_vertices(const SplitTriangle& s) {
  int n = 0;
  for (std::uint8_t b : s.on_boundary) n += !b;
  return n;
}

// Uniform weights on the regular split reproduce the affine map (every interior vertex is the
// mean of its six neighbours there): the solve from scrambled starts must return it.
void expect_affine_reproduced(int levels) {
  SplitTriangle s = split_triangle(levels, Vec2(0.1, -0.2), Vec2(2.0, 0.3), Vec2(0.4, 1.7));
  const std::vector<Vec2> exact = s.uv;
  for (std::size_t v = 0; v < s.uv.size(); ++v)
    if (!s.on_boundary[v]) s.uv[v] = Vec2(5.0, -3.0);
  solve_interior(s.off, s.adj, std::vector<double>(s.adj.size(), 1.0), true, s.on_boundary, s.uv);
  for (std::size_t v = 0; v < s.uv.size(); ++v) EXPECT_LT((s.uv[v] - exact[v]).norm(), 1e-12);
}

// With unsymmetric positive weights every free vertex must be its weighted neighbours' mean.
void expect_weighted_means(int levels) {
  SplitTriangle s = split_triangle(levels, Vec2(0, 0), Vec2(1, 0), Vec2(0, 1));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> weight(0.1, 10.0);
  std::vector<double> w(s.adj.size());
  for (double& x : w) x = weight(rng);
  solve_interior(s.off, s.adj, w, false, s.on_boundary, s.uv);
  for (std::size_t v = 0; v < s.uv.size(); ++v) {
    if (s.on_boundary[v]) continue;
    Vec2 sum = Vec2::Zero();
    double total = 0.0;
    for (int k = s.off[v]; k < s.off[v + 1]; ++k) {
      sum += w[k] * s.uv[s.adj[k]];
      total += w[k];
    }
    EXPECT_LT((sum / total - s.uv[v]).norm(), 1e-12);
  }
}

TEST(RemeshInteriorSolve, SmallSystemsAreSolvedExactly) {
  ASSERT_EQ(free_vertices(split_triangle(3, Vec2(0, 0), Vec2(1, 0), Vec2(0, 1))), 21);
  expect_affine_reproduced(3);
  expect_weighted_means(3);
}

TEST(RemeshInteriorSolve, LargeSystemsAreSolvedExactly) {
  ASSERT_EQ(free_vertices(split_triangle(5, Vec2(0, 0), Vec2(1, 0), Vec2(0, 1))), 465);
  expect_affine_reproduced(5);
  expect_weighted_means(5);
}

}  // namespace
}  // namespace mercator::remesh_detail
