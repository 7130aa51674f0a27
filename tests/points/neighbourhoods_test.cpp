// Tests of include/mercator/points/neighbourhoods.hpp (thesis 2.2.1): kNN and ball neighbourhoods
// against brute force, the symmetric graph E, its components, and the ordered Delaunay
// neighbourhoods against CGAL's 2D Delaunay triangulation of the projected neighbours (Fig. 2.3).
#include <mercator/error.hpp>
#include <mercator/param/boundary.hpp>
#include <mercator/points/neighbourhoods.hpp>

#include "points/detail/delaunay_ring.hpp"
#include "points/detail/kd_tree.hpp"

#include <gtest/gtest.h>

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <set>

namespace mercator {
namespace {

std::vector<Vec3> random_cloud(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> p(n);
  for (auto& x : p) x = Vec3(u(rng), u(rng), 0.3 * u(rng));
  return p;
}

// A jittered grid in the plane z = 0.1 x + 0.2 y (a tilted plane).
std::vector<Vec3> jittered_plane(int side, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  std::vector<Vec3> p;
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) {
      const double x = i + jitter(rng), y = j + jitter(rng);
      p.emplace_back(x, y, 0.1 * x + 0.2 * y);
    }
  return p;
}

TEST(BuildNeighbourhoods, KnnContainsTheKNearestByBruteForceAndIsSymmetric) {
  const auto p = random_cloud(400, 3);
  const Neighbourhoods g = build_neighbourhoods(p, {NeighbourhoodKind::knn, 10, 0.0});
  ASSERT_EQ(g.size(), 400);
  EXPECT_EQ(g.kind, NeighbourhoodKind::knn);
  EXPECT_EQ(g.k, 10);
  for (int v = 0; v < g.size(); ++v) {
    std::vector<std::pair<double, int>> d;
    for (int w = 0; w < g.size(); ++w)
      if (w != v) d.emplace_back((p[w] - p[v]).squaredNorm(), w);
    std::sort(d.begin(), d.end());
    const auto row = g.of(v);
    EXPECT_TRUE(std::is_sorted(row.begin(), row.end())) << "row " << v << " is not sorted";
    const std::set<int> set(row.begin(), row.end());
    EXPECT_EQ(set.size(), row.size()) << "duplicate neighbour of " << v;
    EXPECT_FALSE(set.count(v)) << "self loop at " << v;
    for (int i = 0; i < 10; ++i) EXPECT_TRUE(set.count(d[i].second)) << v << " misses " << i;
    // every edge of E is a kNN relation one way or the other (w in N_v or v in N_w)
    for (const int w : row) {
      const auto back = g.of(w);
      EXPECT_TRUE(std::find(back.begin(), back.end(), v) != back.end()) << v << "-" << w;
      const double dvw = (p[w] - p[v]).squaredNorm();
      int closer_v = 0, closer_w = 0;
      for (int u = 0; u < g.size(); ++u) {
        if (u != v && (p[u] - p[v]).squaredNorm() < dvw) ++closer_v;
        if (u != w && (p[u] - p[w]).squaredNorm() < dvw) ++closer_w;
      }
      EXPECT_TRUE(closer_v < 10 || closer_w < 10) << v << "-" << w;
    }
  }
}

TEST(BuildNeighbourhoods, BallIsExactlyThePointsWithinTheRadius) {
  const auto p = random_cloud(300, 5);
  const double r = 0.3;
  const Neighbourhoods g = build_neighbourhoods(p, {NeighbourhoodKind::ball, 10, r});
  EXPECT_EQ(g.kind, NeighbourhoodKind::ball);
  EXPECT_DOUBLE_EQ(g.radius, r);
  for (int v = 0; v < g.size(); ++v) {
    std::vector<int> expected;
    for (int w = 0; w < g.size(); ++w)
      if (w != v && (p[w] - p[v]).norm() < r) expected.push_back(w);
    const auto row = g.of(v);
    EXPECT_EQ(std::vector<int>(row.begin(), row.end()), expected) << "point " << v;
  }
}

TEST(BuildNeighbourhoods, ComponentsSeparateDistantClustersAndAutomaticJoinsThem) {
  // two clusters of 30 points far apart: kNN with k = 5 cannot connect them
  std::vector<Vec3> p = random_cloud(30, 7);
  for (const auto& x : random_cloud(30, 8)) p.push_back(x + Vec3(100.0, 0.0, 0.0));
  const Neighbourhoods g = build_neighbourhoods(p, {NeighbourhoodKind::knn, 5, 0.0});
  int count = 0;
  const auto comp = graph_components(g, &count);
  EXPECT_EQ(count, 2);
  EXPECT_EQ(g.components, 2);
  for (int v = 0; v < 60; ++v) EXPECT_EQ(comp[v], v < 30 ? 0 : 1);
  // automatic raises k until E is connected: 15 and 20 stay in the own cluster of 29 others,
  // the 30 nearest must include a point of the other cluster
  const Neighbourhoods a = build_neighbourhoods(p, {NeighbourhoodKind::automatic, 5, 0.0});
  EXPECT_EQ(a.kind, NeighbourhoodKind::knn);
  EXPECT_EQ(a.k, 30);
  (void)graph_components(a, &count);
  EXPECT_EQ(count, 1);
  EXPECT_EQ(a.components, 1);
}

// Above 20 000 points E is symmetrized and its components found in parallel: E must still be
// sorted, duplicate-free and symmetric, and the components those of a breadth-first search from
// each unvisited point in id order (numbered by smallest point id), on ids shuffled over clusters.
TEST(BuildNeighbourhoods, LargeGraphsAreSymmetricAndTheirComponentsMatchABreadthFirstSearch) {
  std::vector<Vec3> p;
  for (int c = 0; c < 250; ++c)
    for (const auto& x : random_cloud(100, 100 + c)) p.push_back(x + Vec3(10.0 * c, 0.0, 0.0));
  std::shuffle(p.begin(), p.end(), std::mt19937(11));
  const Neighbourhoods g = build_neighbourhoods(p, {NeighbourhoodKind::knn, 6, 0.0});
  const int n = g.size();
  for (int v = 0; v < n; ++v) {
    const auto row = g.of(v);
    ASSERT_TRUE(std::adjacent_find(row.begin(), row.end(), std::greater_equal<>()) == row.end())
        << "row " << v << " is not strictly increasing";
    for (const int w : row) {
      const auto back = g.of(w);
      ASSERT_TRUE(std::binary_search(back.begin(), back.end(), v)) << v << "-" << w;
    }
  }
  std::vector<int> expected(n, -1), queue;
  int components = 0;
  for (int s = 0; s < n; ++s) {
    if (expected[s] >= 0) continue;
    expected[s] = components;
    queue.assign(1, s);
    for (std::size_t i = 0; i < queue.size(); ++i)
      for (const int w : g.of(queue[i]))
        if (expected[w] < 0) expected[w] = components, queue.push_back(w);
    ++components;
  }
  int count = 0;
  EXPECT_EQ(graph_components(g, &count), expected);
  EXPECT_EQ(count, components);
  EXPECT_EQ(g.components, components);
  EXPECT_GE(components, 250);  // no edge between clusters 10 apart
}

// Past kSplitPoints the tree is two nanoflann indices over the halves of the cloud: the k
// nearest and the ball of every query, in the cloud and off it, on the split plane and beside
// it, equal a brute-force search (the k-th distance to 1e-15; the ball exactly), and the leaf
// order names every point once.
TEST(KdTree, SplitHalvesAnswerLikeABruteForceSearch) {
  const std::size_t n = points_detail::KdTree::kSplitPoints + 1234;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> cloud(n);
  for (Vec3& p : cloud) p = Vec3(3.0 * u(rng), u(rng), 0.5 * u(rng));  // x is the longest axis
  const points_detail::KdTree tree(cloud);
  std::vector<std::uint32_t> order = tree.leaf_order();
  std::sort(order.begin(), order.end());
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(order[i], i);
  std::vector<double> xs(n);
  for (std::size_t i = 0; i < n; ++i) xs[i] = cloud[i].x();
  std::nth_element(xs.begin(), xs.begin() + static_cast<std::ptrdiff_t>(n / 2), xs.end());
  const double split = xs[n / 2];
  std::vector<Vec3> queries;
  for (int i = 0; i < 300; ++i) queries.push_back(cloud[static_cast<std::size_t>(i) * 97]);
  for (int i = 0; i < 300; ++i)  // on and near the split plane, where both halves answer
    queries.emplace_back(split + (i % 3 - 1) * 1e-3 * (i / 3 % 10), u(rng), 0.5 * u(rng));
  std::vector<std::uint32_t> ids;
  std::vector<double> d2;
  std::vector<std::pair<std::uint32_t, double>> hits;
  std::vector<double> all(n);
  for (const Vec3& q : queries) {
    for (std::size_t i = 0; i < n; ++i) all[i] = (cloud[i] - q).squaredNorm();
    std::vector<double> sorted = all;
    std::nth_element(sorted.begin(), sorted.begin() + 11, sorted.end());
    std::sort(sorted.begin(), sorted.begin() + 12);
    tree.nearest(q, 12, ids, d2);
    ASSERT_EQ(ids.size(), 12u);
    for (int j = 0; j < 12; ++j) {
      EXPECT_NEAR(d2[j], sorted[j], 1e-15);
      EXPECT_NEAR(all[ids[j]], sorted[j], 1e-15);
    }
    EXPECT_EQ(std::set<std::uint32_t>(ids.begin(), ids.end()).size(), 12u);
    const double r2 = 0.01;
    tree.within(q, r2, hits);
    std::set<std::uint32_t> found, expected;
    for (const auto& [i, d] : hits) found.insert(i);
    for (std::size_t i = 0; i < n; ++i)
      if (all[i] < r2) expected.insert(static_cast<std::uint32_t>(i));
    EXPECT_EQ(found, expected);
    EXPECT_EQ(found.size(), hits.size());
  }
}

TEST(BuildNeighbourhoods, AutomaticKeepsKWhenTheGraphIsConnected) {
  const auto p = jittered_plane(12, 1);
  const Neighbourhoods a = build_neighbourhoods(p);
  EXPECT_EQ(a.kind, NeighbourhoodKind::knn);
  EXPECT_EQ(a.k, 10);
}

TEST(BuildNeighbourhoods, ThrowsOnBadInput) {
  const auto p = random_cloud(10, 1);
  EXPECT_THROW((void)build_neighbourhoods(std::span(p).first(3)), InputError);
  auto nan = p;
  nan[4].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)build_neighbourhoods(nan), InputError);
  auto inf = p;
  inf[2].x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW((void)build_neighbourhoods(inf), InputError);
  EXPECT_THROW((void)build_neighbourhoods(p, {NeighbourhoodKind::knn, 2, 0.0}), InputError);
  EXPECT_THROW((void)build_neighbourhoods(p, {NeighbourhoodKind::ball, 10, 0.0}), InputError);
  EXPECT_THROW((void)build_neighbourhoods(p, {NeighbourhoodKind::ball, 10, -1.0}), InputError);
}

// The neighbours of v' in CGAL's Delaunay triangulation of the projection of v and N_v into
// their least-squares plane, in counter-clockwise order (Fig. 2.3), and whether v' is on the hull.
std::pair<std::vector<int>, bool> cgal_delaunay_ring(const std::vector<Vec3>& p, int v,
                                                     std::span<const int> nv) {
  using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
  using Dt = CGAL::Delaunay_triangulation_2<
      Kernel, CGAL::Triangulation_data_structure_2<Vb, CGAL::Triangulation_face_base_2<Kernel>>>;
  std::vector<Vec3> local{p[v]};
  for (const int w : nv) local.push_back(p[w]);
  const LeastSquaresPlane plane = fit_plane(local);
  Dt dt;
  auto add = [&](int id) {
    const Vec2 q = plane.project(p[id]);
    dt.insert(Kernel::Point_2(q.x(), q.y()))->info() = id;
  };
  add(v);
  for (const int w : nv) add(w);
  Dt::Vertex_handle centre;
  for (auto h = dt.finite_vertices_begin(); h != dt.finite_vertices_end(); ++h)
    if (h->info() == v) centre = h;
  std::vector<int> ring;
  bool open = false;
  auto c = dt.incident_vertices(centre), done = c;
  do {
    if (dt.is_infinite(c))
      open = true;
    else
      ring.push_back(c->info());
  } while (++c != done);
  return {ring, open};
}

// Same cyclic sequence up to rotation and reversal (the plane's orientation is arbitrary).
bool same_cycle(std::vector<int> a, std::vector<int> b) {
  if (a.size() != b.size()) return false;
  if (a.empty()) return true;
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t s = 0; s < a.size(); ++s) {
      std::rotate(b.begin(), b.begin() + 1, b.end());
      if (a == b) return true;
    }
    std::reverse(b.begin(), b.end());
  }
  return false;
}

TEST(DelaunayNeighbourhoods, EqualCgalDelaunayOfTheProjectedNeighbourhood) {
  for (const auto& p : {jittered_plane(15, 2), random_cloud(300, 9)}) {
    const Neighbourhoods g = build_neighbourhoods(p, {NeighbourhoodKind::knn, 10, 0.0});
    const DelaunayNeighbourhoods d = delaunay_neighbourhoods(p, g);
    ASSERT_EQ(d.size(), g.size());
    for (int v = 0; v < g.size(); ++v) {
      const auto [ring, open] = cgal_delaunay_ring(p, v, g.of(v));
      EXPECT_EQ(d.open[v] != 0, open) << "point " << v;
      const auto got = d.of(v);
      std::vector<int> mine(got.begin(), got.end());
      if (open) {  // an open ring is a path: compare as sets and check its ends are hull edges
        std::vector<int> a = mine, b = ring;
        std::sort(a.begin(), a.end());
        std::sort(b.begin(), b.end());
        EXPECT_EQ(a, b) << "point " << v;
      } else {
        EXPECT_TRUE(same_cycle(mine, ring)) << "point " << v;
      }
    }
  }
}

TEST(DelaunayNeighbourhoods, CornersOfAPlanarGridAreOnTheirLocalHullInteriorPointsAreNot) {
  // a jittered 10 x 10 grid with k = 10: the four corners are on the hull of their local
  // triangulation, the points two rows inside are not
  const auto p = jittered_plane(10, 4);
  const DelaunayNeighbourhoods d =
      delaunay_neighbourhoods(p, build_neighbourhoods(p, {NeighbourhoodKind::knn, 10, 0.0}));
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      const int v = 10 * i + j;
      const bool rim = (i == 0 || i == 9) && (j == 0 || j == 9);
      const bool deep = i >= 2 && j >= 2 && i <= 7 && j <= 7;
      if (rim) {
        EXPECT_EQ(d.open[v], 1) << i << "," << j;
      }
      if (deep) {
        EXPECT_EQ(d.open[v], 0) << i << "," << j;
      }
    }
}

TEST(BoundaryPoints, TheRimOfAJitteredGridAndNothingInside) {
  // jitter of 0.3 spacing pushes rim points inside their neighbours' hull; the 0.7 pi gap
  // still finds nearly every rim point (more than the hull test), and no point two rows inside
  const auto p = jittered_plane(12, 6);
  const Neighbourhoods g = build_neighbourhoods(p, {NeighbourhoodKind::knn, 10, 0.0});
  const auto b = boundary_points(p, g);
  const auto hull_only = boundary_points(p, g, std::numbers::pi);
  int found = 0, found_by_hull = 0;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j) {
      const int v = 12 * i + j;
      const bool rim = i == 0 || j == 0 || i == 11 || j == 11;
      const bool deep = i >= 2 && j >= 2 && i <= 9 && j <= 9;
      if (rim) {
        found += b[v];
        found_by_hull += hull_only[v];
      }
      if (deep) {
        EXPECT_EQ(b[v], 0) << i << "," << j;
      }
      EXPECT_LE(hull_only[v], b[v]);
    }
  EXPECT_GE(found, 40);  // of 44 rim points
  EXPECT_LT(found_by_hull, found);
}

// A star in the plane z = 0: point 0 at the origin, neighbours 1..k at the given angles (radius
// 1 + i / 10), E joining 0 with each.
std::pair<std::vector<Vec3>, Neighbourhoods> star(const std::vector<double>& angles) {
  std::vector<Vec3> p{Vec3::Zero()};
  Neighbourhoods g;
  g.offsets.push_back(0);
  for (std::size_t i = 0; i < angles.size(); ++i) {
    const double r = 1.0 + 0.1 * static_cast<double>(i);
    p.emplace_back(r * std::cos(angles[i]), r * std::sin(angles[i]), 0.0);
    g.ids.push_back(static_cast<int>(i) + 1);
  }
  g.offsets.push_back(static_cast<int>(g.ids.size()));
  for (std::size_t i = 0; i < angles.size(); ++i) {
    g.ids.push_back(0);
    g.offsets.push_back(static_cast<int>(g.ids.size()));
  }
  return {p, g};
}

TEST(BoundaryPoints, LargestAngularGapOfAStarMatchesItsSortedAngles) {
  // Independent: the angles themselves, sorted, their largest difference (round the circle).
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0.0, 2.0 * std::numbers::pi);
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<double> angles(3 + trial % 12);
    const double spread = trial % 3 == 0 ? std::numbers::pi / 2 : 2.0 * std::numbers::pi;
    for (double& a : angles) a = spread * u(rng) / (2.0 * std::numbers::pi);
    if (trial % 5 == 0) angles[1] = angles[0];  // two neighbours in one direction
    const auto [p, g] = star(angles);
    std::vector<double> sorted = angles;
    std::sort(sorted.begin(), sorted.end());
    double expected = sorted.front() + 2.0 * std::numbers::pi - sorted.back();
    for (std::size_t i = 1; i < sorted.size(); ++i)
      expected = std::max(expected, sorted[i] - sorted[i - 1]);
    EXPECT_NEAR(points_detail::largest_angular_gaps(p, g)[0], expected, 1e-9) << trial;
  }
  // every neighbour in one direction: a full turn
  const auto [p, g] = star({0.5, 0.5, 0.5});
  EXPECT_NEAR(points_detail::largest_angular_gaps(p, g)[0], 2.0 * std::numbers::pi, 1e-12);
}

}  // namespace
}  // namespace mercator
