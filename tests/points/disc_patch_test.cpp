// Tests of src/points/detail/disc_patch.hpp (thesis 2.2.2): a planar cloud with a given boundary
// loop is triangulated as a disc that uses every point; shape-preserving and mean value weights
// over the Delaunay neighbourhoods reproduce a planar cloud (Thm. 1.7 carried over to the
// meshless setting: each row is a convex combination that reproduces v from its ring).
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>
#include <mercator/io/mesh_io.hpp>
#include <mercator/points/neighbourhoods.hpp>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "points/detail/disc_patch.hpp"
#include "test_data.hpp"

#include <algorithm>
#include <map>
#include <numeric>
#include <random>
#include <set>

namespace mercator {
namespace {

struct Grid {
  std::vector<Vec3> points;
  std::vector<int> rim;  // counter-clockwise in (x, y)
  int side = 0;
};

// A jittered side x side grid on the tilted plane z = 0.1 x + 0.2 y.
Grid jittered_grid(int side, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  Grid g;
  g.side = side;
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) {
      const double x = i + jitter(rng), y = j + jitter(rng);
      g.points.emplace_back(x, y, 0.1 * x + 0.2 * y);
    }
  auto id = [&](int i, int j) { return i * side + j; };
  for (int i = 0; i < side - 1; ++i) g.rim.push_back(id(i, 0));
  for (int j = 0; j < side - 1; ++j) g.rim.push_back(id(side - 1, j));
  for (int i = side - 1; i > 0; --i) g.rim.push_back(id(i, side - 1));
  for (int j = side - 1; j > 0; --j) g.rim.push_back(id(0, j));
  return g;
}

std::vector<int> all_ids(int n) {
  std::vector<int> ids(n);
  std::iota(ids.begin(), ids.end(), 0);
  return ids;
}

// Disc checks: Euler (F = 2V - B - 2), each directed edge once (oriented, manifold), the edges
// with one triangle are exactly the loop's edges in its direction, every point used, and every
// triangle counter-clockwise in the parameter plane.
void expect_disc(const points_detail::PatchTriangulation& t, std::span<const int> patch,
                 std::span<const int> loop, const std::vector<int>& local_of) {
  const int v = static_cast<int>(patch.size()), b = static_cast<int>(loop.size());
  EXPECT_EQ(static_cast<int>(t.triangles.size()), 2 * v - b - 2);
  std::map<std::pair<int, int>, int> directed;
  std::vector<int> used(local_of.size(), 0);
  for (const auto& f : t.triangles) {
    for (int c = 0; c < 3; ++c) {
      ++directed[{f[c], f[(c + 1) % 3]}];
      ++used[f[c]];
    }
    const Vec2 a = t.uv[local_of[f[0]]], bb = t.uv[local_of[f[1]]], c = t.uv[local_of[f[2]]];
    EXPECT_GT((bb - a).x() * (c - a).y() - (bb - a).y() * (c - a).x(), 0.0);
  }
  for (const auto& [e, count] : directed) EXPECT_EQ(count, 1) << e.first << "-" << e.second;
  int border = 0;
  for (const auto& [e, count] : directed)
    if (!directed.count({e.second, e.first})) ++border;
  EXPECT_EQ(border, b);
  for (int i = 0; i < b; ++i) {
    const std::pair<int, int> e{loop[i], loop[(i + 1) % b]};
    EXPECT_TRUE(directed.count(e) && !directed.count({e.second, e.first})) << "loop edge " << i;
  }
  for (const int p : patch) EXPECT_GT(used[p], 0) << "point " << p << " unused";
}

TEST(TriangulateDiscPatch, PlanarGridIsADiscUsingEveryPointForEveryConvexWeight) {
  const Grid g = jittered_grid(14, 11);
  const Neighbourhoods e = build_neighbourhoods(g.points, {NeighbourhoodKind::knn, 10, 0.0});
  const auto patch = all_ids(static_cast<int>(g.points.size()));
  for (const Weights w :
       {Weights::uniform, Weights::chord, Weights::shape_preserving, Weights::mean_value}) {
    SCOPED_TRACE(to_string(w));
    const auto t = points_detail::triangulate_disc_patch(g.points, e, patch, g.rim, w);
    ASSERT_EQ(t.uv.size(), patch.size());
    // boundary on the unit circle, interior strictly inside (convex combinations)
    std::vector<std::uint8_t> on_rim(patch.size(), 0);
    for (const int r : g.rim) {
      on_rim[r] = 1;
      EXPECT_NEAR(t.uv[r].norm(), 1.0, 1e-12);
    }
    for (std::size_t i = 0; i < patch.size(); ++i)
      if (!on_rim[i]) {
        EXPECT_LT(t.uv[i].norm(), 1.0);
      }
    expect_disc(t, patch, g.rim, patch);
  }
}

TEST(TriangulateDiscPatch, ShapePreservingAndMeanValueReproduceAPlanarCloud) {
  const Grid g = jittered_grid(12, 5);
  const Neighbourhoods e = build_neighbourhoods(g.points, {NeighbourhoodKind::knn, 10, 0.0});
  const auto patch = all_ids(static_cast<int>(g.points.size()));
  BoundaryOptions project;
  project.map = BoundaryMap::project;
  for (const Weights w : {Weights::shape_preserving, Weights::mean_value}) {
    SCOPED_TRACE(to_string(w));
    const auto t = points_detail::triangulate_disc_patch(g.points, e, patch, g.rim, w, project);
    // a rigid motion of the plane: all pairwise distances kept
    double worst = 0.0;
    for (std::size_t i = 0; i < patch.size(); ++i)
      for (std::size_t j = i + 1; j < patch.size(); ++j)
        worst = std::max(worst,
                         std::abs((t.uv[i] - t.uv[j]).norm() - (g.points[i] - g.points[j]).norm()));
    EXPECT_LT(worst, 1e-9);
    expect_disc(t, patch, g.rim, patch);
  }
}

TEST(TriangulateDiscPatch, ShuffledPatchOrderGivesTheSameTriangulation) {
  // The patch is worked on in Hilbert order of its points: uv must still follow `patch`, and the
  // triangles must not depend on the order the ids are given in.
  const Grid g = jittered_grid(13, 21);
  const Neighbourhoods e = build_neighbourhoods(g.points, {NeighbourhoodKind::knn, 10, 0.0});
  const auto patch = all_ids(static_cast<int>(g.points.size()));
  std::vector<int> shuffled = patch;
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(4));
  const auto a =
      points_detail::triangulate_disc_patch(g.points, e, patch, g.rim, Weights::shape_preserving);
  const auto b = points_detail::triangulate_disc_patch(g.points, e, shuffled, g.rim,
                                                       Weights::shape_preserving);
  for (std::size_t i = 0; i < shuffled.size(); ++i)
    EXPECT_LT((b.uv[i] - a.uv[shuffled[i]]).norm(), 1e-12) << "point " << shuffled[i];
  auto corner_sets = [](const points_detail::PatchTriangulation& t) {
    std::vector<std::array<int, 3>> sets;
    for (auto f : t.triangles) {
      std::rotate(f.begin(), std::min_element(f.begin(), f.end()), f.end());  // keeps orientation
      sets.push_back(f);
    }
    std::sort(sets.begin(), sets.end());
    return sets;
  };
  EXPECT_EQ(corner_sets(a), corner_sets(b));
}

TEST(TriangulateDiscPatch, SubsetPatchUsesGlobalIds) {
  // the lower-left 8 x 8 block of a 12 x 12 grid as a patch of the whole graph
  const Grid g = jittered_grid(12, 8);
  const Neighbourhoods e = build_neighbourhoods(g.points, {NeighbourhoodKind::knn, 10, 0.0});
  std::vector<int> patch, loop;
  std::vector<int> local_of(g.points.size(), -1);
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) {
      local_of[i * 12 + j] = static_cast<int>(patch.size());
      patch.push_back(i * 12 + j);
    }
  for (int i = 0; i < 7; ++i) loop.push_back(i * 12);
  for (int j = 0; j < 7; ++j) loop.push_back(7 * 12 + j);
  for (int i = 7; i > 0; --i) loop.push_back(i * 12 + 7);
  for (int j = 7; j > 0; --j) loop.push_back(j);
  const auto t =
      points_detail::triangulate_disc_patch(g.points, e, patch, loop, Weights::shape_preserving);
  expect_disc(t, patch, loop, local_of);
}

TEST(TriangulateDiscPatch, PointWithoutPathToTheBoundaryIsATopologyError) {
  const Grid g = jittered_grid(8, 2);
  Neighbourhoods e = build_neighbourhoods(g.points, {NeighbourhoodKind::knn, 8, 0.0});
  // isolate point (4, 4) in E
  const int lonely = 4 * 8 + 4;
  Neighbourhoods cut;
  cut.offsets.push_back(0);
  for (int v = 0; v < e.size(); ++v) {
    if (v != lonely)
      for (const int w : e.of(v))
        if (w != lonely) cut.ids.push_back(w);
    cut.offsets.push_back(static_cast<int>(cut.ids.size()));
  }
  const auto patch = all_ids(64);
  EXPECT_THROW(
      (void)points_detail::triangulate_disc_patch(g.points, cut, patch, g.rim, Weights::chord),
      TopologyError);
}

TEST(TriangulateDiscPatch, ThrowsOnABoundaryThatIsNotInThePatch) {
  const Grid g = jittered_grid(6, 1);
  const Neighbourhoods e = build_neighbourhoods(g.points, {NeighbourhoodKind::knn, 8, 0.0});
  const std::vector<int> patch{0, 1, 2, 6, 7, 8, 12, 13, 14};
  const std::vector<int> outside{0, 1, 5};
  EXPECT_THROW(
      (void)points_detail::triangulate_disc_patch(g.points, e, patch, outside, Weights::chord),
      InputError);
  const std::vector<int> two{0, 1};
  EXPECT_THROW((void)points_detail::triangulate_disc_patch(g.points, e, patch, two, Weights::chord),
               InputError);
}

// lion-head's vertices with E (k = 10) and its mesh's outer boundary loop.
struct RealCloud {
  std::vector<Vec3> points;
  std::vector<int> loop;
  Neighbourhoods graph;
};
RealCloud lion_head() {
  const SurfaceMesh mesh = read_mesh(testing::mesh_path("lion-head.off")).mesh;
  RealCloud c;
  for (const Vertex v : mesh.vertices()) {
    const Point3& p = mesh.point(v);
    c.points.emplace_back(p.x(), p.y(), p.z());
  }
  const std::vector<BoundaryLoop> loops = boundary_loops(mesh);
  for (const Vertex v : loops.front().vertices) c.loop.push_back(static_cast<int>(v.idx()));
  c.graph = build_neighbourhoods(c.points, {NeighbourhoodKind::knn, 10, 0.0});
  return c;
}

std::set<std::array<int, 3>> sorted_triangles(const points_detail::PatchTriangulation& t) {
  std::set<std::array<int, 3>> out;
  for (auto f : t.triangles) {
    std::sort(f.begin(), f.end());
    out.insert(f);
  }
  return out;
}

// The solver of large patches (AMG-preconditioned BiCGSTAB for the non-symmetric
// shape-preserving system, to patch_solver's tolerance) against the direct factorization on a
// real cloud: the parameter points agree to 1/200 of their spacing (the circle's diameter is 2,
// ~8k points: spacing ~0.02), so the Delaunay triangulations agree but for ties.
TEST(TriangulateDiscPatch, AmgSolveOfLargePatchesAgreesWithTheDirectSolve) {
  const RealCloud c = lion_head();
  const auto patch = all_ids(static_cast<int>(c.points.size()));
  const SolverOptions amg = points_detail::patch_solver(points_detail::kIterativeFrom);
  ASSERT_EQ(amg.kind, SolverKind::amg);
  const auto direct = points_detail::triangulate_disc_patch(
      c.points, c.graph, patch, c.loop, Weights::shape_preserving, {}, SolverOptions{});
  const auto iterative = points_detail::triangulate_disc_patch(c.points, c.graph, patch, c.loop,
                                                               Weights::shape_preserving, {}, amg);
  double worst = 0.0;
  for (std::size_t i = 0; i < patch.size(); ++i)
    worst = std::max(worst, (direct.uv[i] - iterative.uv[i]).norm());
  EXPECT_LT(worst, 1e-4);  // 1.6e-5 seen
  const auto a = sorted_triangles(direct), b = sorted_triangles(iterative);
  std::vector<std::array<int, 3>> shared;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(shared));
  EXPECT_GE(static_cast<double>(shared.size()), 0.999 * static_cast<double>(a.size()));
}

// The AMG solve is the same, bit for bit, on one thread and on all (each column is solved by
// one thread in a fixed order).
TEST(TriangulateDiscPatch, AmgSolveIsTheSameOnAnyNumberOfThreads) {
  const RealCloud c = lion_head();
  const auto patch = all_ids(static_cast<int>(c.points.size()));
  const SolverOptions amg = points_detail::patch_solver(points_detail::kIterativeFrom);
  const auto all = points_detail::triangulate_disc_patch(c.points, c.graph, patch, c.loop,
                                                         Weights::shape_preserving, {}, amg);
  const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const auto single = points_detail::triangulate_disc_patch(c.points, c.graph, patch, c.loop,
                                                            Weights::shape_preserving, {}, amg);
  EXPECT_EQ(all.uv, single.uv);
  EXPECT_EQ(all.triangles, single.triangles);
}

}  // namespace
}  // namespace mercator
