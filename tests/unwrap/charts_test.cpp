// Tests of the chart and flattening steps of unwrap() (src/unwrap/charts.cpp, flatten.cpp, via
// src/unwrap/detail/unwrap_detail.hpp): the disc test and the boundary-overlap test on exact
// small examples, an isometric flattening of a planar patch, and the greedy merge of flattened
// charts on real meshes, whose every chart is checked here independently (disc by Euler
// characteristic and one boundary loop, counter-clockwise uv by exact orientation, uv area equal to
// the 3D area, E_M mean within max_distortion, no crease inside, the faces a partition).
#include "unwrap/detail/unwrap_detail.hpp"

#include <mercator/io/mesh_io.hpp>
#include <mercator/param/linear.hpp>
#include <mercator/param/mips.hpp>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <gtest/gtest.h>
#include <test_data.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace mercator::unwrap_detail {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

SurfaceMesh mesh_of(const std::vector<Point3>& points,
                    const std::vector<std::array<int, 3>>& tris) {
  SurfaceMesh m;
  for (const Point3& p : points) m.add_vertex(p);
  for (const auto& t : tris) m.add_face(Vertex(t[0]), Vertex(t[1]), Vertex(t[2]));
  return m;
}

//! An n x n grid of squares in the plane z = 0, two triangles each.
SurfaceMesh planar_grid(int n) {
  std::vector<Point3> points;
  std::vector<std::array<int, 3>> tris;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) points.emplace_back(i, 0.7 * j, 0.0);
  auto id = [n](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      tris.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      tris.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return mesh_of(points, tris);
}

//! The n x n grid lifted to the saddle z = 0.05 (x^2 - y^2): not developable, so that E_M stays
//! above 2 and MIPS has work to do.
SurfaceMesh saddle_grid(int n) {
  SurfaceMesh m = planar_grid(n);
  for (const Vertex v : m.vertices()) {
    const Point3 p = m.point(v);
    const double x = p.x() - 0.5 * n, y = p.y() - 0.35 * n;
    m.point(v) = Point3(p.x(), p.y(), 0.05 * (x * x - y * y));
  }
  return m;
}

std::vector<int> all_faces(const FaceGraph& g) {
  std::vector<int> faces(g.num_faces);
  for (int f = 0; f < g.num_faces; ++f) faces[f] = f;
  return faces;
}

TEST(UnwrapCharts, DiscTestOnSmallExamples) {
  const SurfaceMesh grid = planar_grid(3);
  const FaceGraph g = build_face_graph(grid, {});
  EXPECT_TRUE(is_disc(g, all_faces(g)));
  EXPECT_TRUE(is_disc(g, {0}));
  EXPECT_TRUE(is_disc(g, {0, 1}));
  // The ring around the centre square (faces 8, 9 in the middle of the 3 x 3 grid): an annulus.
  std::vector<int> ring;
  for (int f = 0; f < g.num_faces; ++f)
    if (f != 8 && f != 9) ring.push_back(f);
  EXPECT_FALSE(is_disc(g, ring));
  // Faces 0 and 8 touch at one vertex only: not edge-connected.
  EXPECT_FALSE(is_disc(g, {0, 8}));
  // Two squares meeting at a vertex through a connecting strip would be fine; two faces meeting
  // only at the corner vertex (1,1) with the square (0,0) and (1,1): a pinched vertex.
  EXPECT_FALSE(is_disc(g, {0, 1, 8, 9}));
  // A closed tetrahedron is a sphere, no disc.
  const SurfaceMesh tet = mesh_of({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
                                  {{{0, 2, 1}}, {{0, 1, 3}}, {{1, 2, 3}}, {{0, 3, 2}}});
  const FaceGraph t = build_face_graph(tet, {});
  EXPECT_FALSE(is_disc(t, all_faces(t)));
  EXPECT_TRUE(is_disc(t, {0, 1, 2}));
}

TEST(UnwrapCharts, ScratchIndexScopesNestAndClear) {
  // Nested scopes on one thread hold separate maps; a scope's values are gone when it closes.
  {
    ScratchIndex outer(10);
    outer.set(3, 7);
    {
      ScratchIndex inner(20);
      EXPECT_EQ(inner.get(3), -1);
      inner.set(3, 1);
      inner.set(19, 0);
      EXPECT_EQ(outer.get(3), 7);
    }
    EXPECT_EQ(outer.get(3), 7);
    EXPECT_EQ(outer.get(-1), -1);
    outer.set(3, 2);
    EXPECT_EQ(outer.get(3), 2);
  }
  ScratchIndex again(20);
  for (int id = 0; id < 20; ++id) EXPECT_EQ(again.get(id), -1) << id;
  ScratchIndex second(20);
  EXPECT_EQ(second.get(19), -1);
}

//! True when the faces are connected across shared edges.
bool edge_connected(const FaceGraph& g, const std::vector<int>& faces) {
  const std::set<int> in(faces.begin(), faces.end());
  std::set<int> seen{faces.front()};
  std::vector<int> stack{faces.front()};
  while (!stack.empty()) {
    const int f = stack.back();
    stack.pop_back();
    for (int k = 0; k < 3; ++k) {
      const int o = g.across[3 * f + k];
      if (in.count(o) && seen.insert(o).second) stack.push_back(o);
    }
  }
  return seen.size() == in.size();
}

TEST(UnwrapCharts, SplitInTwoCutsAStripNearItsMiddleAndStaysInsideTheChart) {
  // The 8 x 8 grid's left and right halves (columns 0-3 and 4-7, 64 faces each) are strips 4
  // wide and 5.6 high: split, each gives two connected halves of its own faces, the cut across
  // the strip near its middle (the seeds are its far ends). The second chart's split runs on the
  // scratch arrays the first one used: none of the first chart's faces may reach its halves.
  const SurfaceMesh grid = planar_grid(8);
  const FaceGraph g = build_face_graph(grid, {});
  std::array<std::vector<int>, 2> strips;
  for (int f = 0; f < g.num_faces; ++f) strips[(f / 2) % 8 < 4 ? 0 : 1].push_back(f);
  for (int round = 0; round < 2; ++round)
    for (const auto& strip : strips) {
      const auto halves = split_in_two(g, strip);
      std::vector<int> both(halves[0]);
      both.insert(both.end(), halves[1].begin(), halves[1].end());
      std::sort(both.begin(), both.end());
      EXPECT_EQ(both, strip);
      for (const auto& half : halves) {
        ASSERT_FALSE(half.empty());
        EXPECT_TRUE(edge_connected(g, half));
        EXPECT_GE(half.size(), 24u);
        EXPECT_LE(half.size(), 40u);
      }
    }
}

TEST(UnwrapCharts, BoundaryOverlapOnSmallExamples) {
  const std::vector<Vec2> square{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_FALSE(boundary_overlaps(square, {{{0, 1}}, {{1, 2}}, {{2, 3}}, {{3, 0}}}));
  // The same points as a bow tie: 0-1-3-2 crosses itself.
  EXPECT_TRUE(boundary_overlaps(square, {{{0, 1}}, {{1, 3}}, {{3, 2}}, {{2, 0}}}));
  // A vertex of one segment on another (touching, exact): overlap.
  const std::vector<Vec2> touch{{0, 0}, {2, 0}, {1, 0}, {1, 1}};
  EXPECT_TRUE(boundary_overlaps(touch, {{{0, 1}}, {{2, 3}}}));
  // Adjacent segments that fold back onto each other.
  const std::vector<Vec2> fold{{0, 0}, {2, 0}, {1, 0}};
  EXPECT_TRUE(boundary_overlaps(fold, {{{0, 1}}, {{1, 2}}}));
}

TEST(UnwrapCharts, PlanarPatchFlattensIsometrically) {
  const SurfaceMesh grid = planar_grid(6);
  const FaceGraph g = build_face_graph(grid, {});
  UnwrapOptions options;
  options.mips_tolerance = 1e-10;  // MIPS run to its minimum 2 (a similarity)
  const FlatChart chart = flatten_chart(g, all_faces(g), options);
  ASSERT_TRUE(chart.ok) << chart.failure;
  EXPECT_NEAR(chart.mips_mean, 2.0, 1e-8);
  // uv area = 3D area and E_M = 2 make the map an isometry: every edge keeps its length (the
  // shape-preserving start onto a circle is off by tens of percent).
  for (std::size_t i = 0; i < chart.faces.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const int f = chart.faces[i];
      const double len3 = (g.point(g.tri[3 * f + k]) - g.point(g.tri[3 * f + (k + 1) % 3])).norm();
      EXPECT_NEAR((chart.uv[i][k] - chart.uv[i][(k + 1) % 3]).norm(), len3, 1e-4 * len3);
    }
  EXPECT_EQ(chart.boundary_edges, 4 * 6);
}

//! Start maps per corner: the mesh's (x, y), a flip-free projection of the saddle.
std::vector<std::array<Vec2, 3>> projection_start(const FaceGraph& g,
                                                  const std::vector<int>& faces) {
  std::vector<std::array<Vec2, 3>> start(faces.size());
  for (std::size_t i = 0; i < faces.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const Vec3 p = g.point(g.tri[3 * faces[i] + k]);
      start[i][k] = Vec2(p.x(), p.y());
    }
  return start;
}

//! The start with one interior vertex (of face `face`) thrown far out: it flips its faces.
std::vector<std::array<Vec2, 3>> flipped_start(const FaceGraph& g, int face) {
  auto start = projection_start(g, all_faces(g));
  const int moved = g.tri[3 * face];
  for (std::size_t i = 0; i < start.size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (g.tri[3 * i + k] == moved) start[i][k] += Vec2(40.0, 40.0);
  return start;
}

TEST(UnwrapCharts, WarmStartReachesTheColdMinimum) {
  // Projected Newton from a flip-free start and the hierarchical optimizer from the
  // shape-preserving map minimize the same E_M: the same mean E_2 at a tight tolerance.
  const SurfaceMesh saddle = saddle_grid(10);
  const FaceGraph g = build_face_graph(saddle, {});
  UnwrapOptions options;
  options.mips_tolerance = 1e-9;
  const FlatChart cold = flatten_chart(g, all_faces(g), options);
  ASSERT_TRUE(cold.ok) << cold.failure;
  ASSERT_GT(cold.mips_mean, 2.0 + 1e-6);
  const auto start = projection_start(g, all_faces(g));
  const FlatChart warm = flatten_chart(g, all_faces(g), options, &start);
  ASSERT_TRUE(warm.ok) << warm.failure;
  EXPECT_NEAR(warm.mips_mean, cold.mips_mean, 1e-6 * cold.mips_mean);
  // A start that flips faces (one interior vertex thrown far out) falls back to the cold start.
  const auto flipped = flipped_start(g, 50);
  const FlatChart fallback = flatten_chart(g, all_faces(g), options, &flipped);
  ASSERT_TRUE(fallback.ok) << fallback.failure;
  EXPECT_NEAR(fallback.mips_mean, cold.mips_mean, 1e-6 * cold.mips_mean);
}

TEST(UnwrapCharts, MergeOfGluedHalvesReachesTheWholeChartsMinimum) {
  // Two flattened halves of the saddle, the second turned and moved away in uv: the merge glues
  // them back (rigid fit, seam closed), and the union's MIPS from there ends where the whole
  // patch's cold flattening does.
  const SurfaceMesh saddle = saddle_grid(10);
  UnwrapOptions options;
  options.mips_tolerance = 1e-9;
  const FaceGraph g = build_face_graph(saddle, options);
  const FlatChart whole = flatten_chart(g, all_faces(g), options);
  ASSERT_TRUE(whole.ok) << whole.failure;
  std::array<std::vector<int>, 2> halves;
  for (int f = 0; f < g.num_faces; ++f) halves[g.centroid[f].x() < 4.3 ? 0 : 1].push_back(f);
  std::vector<FlatChart> charts;
  for (const auto& half : halves) {
    charts.push_back(flatten_chart(g, half, options));
    ASSERT_TRUE(charts.back().ok) << charts.back().failure;
  }
  const double c = std::cos(2.0), s = std::sin(2.0);
  for (auto& tri : charts[1].uv)
    for (Vec2& p : tri) p = Vec2(c * p.x() - s * p.y() + 5.0, s * p.x() + c * p.y() - 3.0);
  ASSERT_EQ(merge_flat_charts(g, charts, options), 1);
  ASSERT_EQ(charts.size(), 1u);
  EXPECT_NEAR(charts[0].mips_mean, whole.mips_mean, 1e-6 * whole.mips_mean);
}

TEST(UnwrapCharts, MergeTrialStartsColdOnlyWhenSmall) {
  // A merge trial whose start flips a face starts cold up to 4096 faces; a larger one is refused
  // without MIPS ("flip", no map kept), while the same start as a polish start falls back to the
  // cold start and flattens.
  const UnwrapOptions options;
  const FaceGraph small = build_face_graph(saddle_grid(10), {});  // 200 faces
  const auto small_start = flipped_start(small, 50);
  const FlatChart small_trial =
      flatten_chart(small, all_faces(small), options, &small_start, StartUse::pretest);
  EXPECT_TRUE(small_trial.ok) << small_trial.failure;
  const FaceGraph large = build_face_graph(saddle_grid(46), {});  // 4232 faces
  const auto large_start = flipped_start(large, 2000);
  const FlatChart refused =
      flatten_chart(large, all_faces(large), options, &large_start, StartUse::pretest);
  EXPECT_FALSE(refused.ok);
  EXPECT_EQ(refused.failure, "flip");
  EXPECT_TRUE(refused.uv.empty());
  const FlatChart polished = flatten_chart(large, all_faces(large), options, &large_start);
  EXPECT_TRUE(polished.ok) << polished.failure;
}

//! Area-weighted 99th percentile of max(r, 1/r), r = (uv area share) / (3D area share) per face.
double area_ratio_p99(const FaceGraph& g, const std::vector<std::array<Vec2, 3>>& uv) {
  std::vector<double> uv_area(g.num_faces);
  double uv_total = 0.0, total = 0.0;
  for (int f = 0; f < g.num_faces; ++f) {
    const Vec2 e1 = uv[f][1] - uv[f][0], e2 = uv[f][2] - uv[f][0];
    uv_area[f] = 0.5 * (e1.x() * e2.y() - e1.y() * e2.x());
    uv_total += uv_area[f];
    total += g.area[f];
  }
  std::vector<std::pair<double, double>> ratio_area;
  for (int f = 0; f < g.num_faces; ++f) {
    const double r = (uv_area[f] / uv_total) / (g.area[f] / total);
    ratio_area.emplace_back(std::max(r, 1.0 / r), g.area[f]);
  }
  std::sort(ratio_area.begin(), ratio_area.end());
  double acc = 0.0;
  for (const auto& [r, a] : ratio_area)
    if ((acc += a) >= 0.99 * total) return r;
  return ratio_area.back().first;
}

TEST(UnwrapCharts, LargeChartThatFailsClearlyIsSplitBeforeMipsConverges) {
  // A tube of radius 1 and length 3 closed by a low cone (no crease), just above kEarlyJudgeFaces
  // faces: a disc whose conformal maps shrink the tube's far end by about e^-3, so every low-E_M
  // map is far over the area distortion bound. The chart fails "distortion" like the fully
  // converged map (optimize_mips here), keeping a whole flip-free map for the halves, and that map
  // is the early one: its E_M is above the converged E_M.
  const int na = 220, lid = 35, tube = 105;
  const double h = 2.0 * M_PI / na;
  std::vector<Point3> points{{0.0, 0.0, 3.8}};
  for (int j = 1; j <= lid + tube; ++j)
    for (int i = 0; i < na; ++i) {
      const double a = h * i, r = j <= lid ? double(j) / lid : 1.0;
      const double z = j <= lid ? 3.0 + 0.8 * (1.0 - r) : 3.0 - h * (j - lid);
      points.emplace_back(r * std::cos(a), r * std::sin(a), z);
    }
  auto id = [&](int i, int j) { return j == 0 ? 0 : 1 + (j - 1) * na + i % na; };
  std::vector<std::array<int, 3>> tris;
  for (int i = 0; i < na; ++i) tris.push_back({0, id(i, 1), id(i + 1, 1)});
  for (int j = 1; j < lid + tube; ++j)
    for (int i = 0; i < na; ++i) {
      tris.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
      tris.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
    }
  ASSERT_GT(tris.size(), kEarlyJudgeFaces);
  const SurfaceMesh cup = mesh_of(points, tris);
  const FaceGraph g = build_face_graph(cup, {});
  const UnwrapOptions options;
  const FlatChart chart = flatten_chart(g, all_faces(g), options);
  EXPECT_FALSE(chart.ok);
  EXPECT_EQ(chart.failure, "distortion");
  ASSERT_EQ(chart.faces, all_faces(g));  // chart.uv[f] is face f's
  ASSERT_EQ(chart.uv.size(), tris.size());
  MipsOptions mips;
  mips.seed = options.seed;
  mips.tolerance = options.mips_tolerance;
  const auto full = optimize_mips(cup, parameterize_linear(cup).uv, mips).uv;
  std::vector<std::array<Vec2, 3>> full_uv(tris.size());
  double early_energy = 0.0, full_energy = 0.0;
  for (int f = 0; f < g.num_faces; ++f) {
    const auto& uv = chart.uv[f];
    EXPECT_EQ(CGAL::orientation(K::Point_2(uv[0].x(), uv[0].y()), K::Point_2(uv[1].x(), uv[1].y()),
                                K::Point_2(uv[2].x(), uv[2].y())),
              CGAL::LEFT_TURN);
    for (int k = 0; k < 3; ++k) full_uv[f][k] = full[g.tri[3 * f + k]];
    const Vec3 p0 = g.point(g.tri[3 * f]), p1 = g.point(g.tri[3 * f + 1]),
               p2 = g.point(g.tri[3 * f + 2]);
    early_energy += mips_triangle_energy(p0, p1, p2, uv[0], uv[1], uv[2]) * g.area[f];
    full_energy +=
        mips_triangle_energy(p0, p1, p2, full_uv[f][0], full_uv[f][1], full_uv[f][2]) * g.area[f];
  }
  EXPECT_GT(area_ratio_p99(g, full_uv), options.max_area_distortion);
  EXPECT_GT(early_energy, (1.0 + 1e-4) * full_energy);  // 0.9% above; the full solve 5e-7

  // The early map as a warm start (a half of a larger failed chart starts so): judged after its
  // first Newton iteration, it fails there too, and its map is that iteration's, not the
  // converged one.
  const FlatChart warm = flatten_chart(g, all_faces(g), options, &chart.uv);
  EXPECT_FALSE(warm.ok);
  EXPECT_EQ(warm.failure, "distortion");
  ASSERT_EQ(warm.uv.size(), tris.size());
  std::vector<Vec2> start(points.size());
  for (int f = 0; f < g.num_faces; ++f)
    for (int k = 0; k < 3; ++k) start[g.tri[3 * f + k]] = chart.uv[f][k];
  mips.optimizer = MipsOptimizer::global;
  MipsSolver one(cup, start, mips);
  ASSERT_TRUE(one.step());
  ASSERT_FALSE(one.finished());
  const auto converged = optimize_mips(cup, start, mips).uv;
  double one_error = 0.0, converged_error = 0.0;
  for (int f = 0; f < g.num_faces; ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = g.tri[3 * f + k];
      one_error = std::max(one_error, (warm.uv[f][k] - one.uv()[v]).norm());
      converged_error = std::max(converged_error, (warm.uv[f][k] - converged[v]).norm());
    }
  EXPECT_LT(one_error, 1e-3 * converged_error) << one_error << " " << converged_error;
}

TEST(UnwrapCharts, StartRefusedForItsHullFillFailsAfterMipsToo) {
  // A planar annulus sector of 206 degrees (a banana: uv area / hull area 0.50 at radii 4..6):
  // its own coordinates are MIPS's minimum (an isometry), so the refusal of that start for its
  // hull fill without MIPS agrees with the full flattening, which fails "shape" as well.
  std::vector<Point3> points;
  std::vector<std::array<int, 3>> tris;
  const int na = 30, nr = 4;
  for (int j = 0; j <= nr; ++j)
    for (int i = 0; i <= na; ++i) {
      const double a = 3.6 * i / na, r = 6.0 - 2.0 * j / nr;  // counter-clockwise faces
      points.emplace_back(r * std::cos(a), r * std::sin(a), 0.0);
    }
  auto id = [&](int i, int j) { return j * (na + 1) + i; };
  for (int j = 0; j < nr; ++j)
    for (int i = 0; i < na; ++i) {
      tris.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      tris.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  const SurfaceMesh sector = mesh_of(points, tris);
  const FaceGraph g = build_face_graph(sector, {});
  const UnwrapOptions options;
  const auto start = projection_start(g, all_faces(g));
  const FlatChart refused = flatten_chart(g, all_faces(g), options, &start, StartUse::pretest);
  EXPECT_FALSE(refused.ok);
  EXPECT_EQ(refused.failure, "shape");
  ASSERT_EQ(refused.uv.size(), start.size());
  EXPECT_EQ(refused.uv[7][1], start[7][1]);  // the start itself was judged, no MIPS ran
  const FlatChart full = flatten_chart(g, all_faces(g), options, &start);
  EXPECT_FALSE(full.ok);
  EXPECT_EQ(full.failure, "shape");
}

//! Flattens the grown charts, splitting failures as unwrap() does, so that merging starts from
//! good charts.
std::vector<FlatChart> flattened_charts(const FaceGraph& g, const UnwrapOptions& options) {
  std::vector<int> chart_of_face = grow_charts(g, options);
  (void)merge_tiny_charts(g, chart_of_face, 4);
  const int count = *std::max_element(chart_of_face.begin(), chart_of_face.end()) + 1;
  std::vector<std::vector<int>> pending = charts_as_lists(chart_of_face, count);
  std::vector<FlatChart> done;
  while (!pending.empty()) {
    std::vector<std::vector<int>> next;
    for (auto& faces : pending) {
      FlatChart c = flatten_chart(g, faces, options);
      if (c.ok) {
        done.push_back(std::move(c));
      } else {
        auto halves = split_in_two(g, c.faces);
        next.push_back(std::move(halves[0]));
        next.push_back(std::move(halves[1]));
      }
    }
    pending = std::move(next);
  }
  return done;
}

//! Checks of one chart computed here from the face graph and the chart's own uv.
void expect_good_chart(const FaceGraph& g, const FlatChart& c, const UnwrapOptions& options) {
  ASSERT_TRUE(c.ok);
  ASSERT_EQ(c.uv.size(), c.faces.size());
  // Disc: V - E + F = 1 and the boundary edges form one closed loop.
  std::set<int> vertices;
  std::map<std::pair<int, int>, int> edges;
  for (int f : c.faces)
    for (int k = 0; k < 3; ++k) {
      const int a = g.tri[3 * f + k], b = g.tri[3 * f + (k + 1) % 3];
      vertices.insert(a);
      ++edges[{std::min(a, b), std::max(a, b)}];
    }
  std::map<int, int> degree;
  int boundary = 0;
  for (const auto& [e, n] : edges)
    if (n == 1) {
      ++boundary;
      ++degree[e.first];
      ++degree[e.second];
    }
  EXPECT_EQ(static_cast<long>(vertices.size()) - static_cast<long>(edges.size()) +
                static_cast<long>(c.faces.size()),
            1);
  EXPECT_GT(boundary, 0);
  for (const auto& [v, d] : degree) EXPECT_EQ(d, 2) << "pinched vertex " << v;
  // No crease or border edge between two faces of the chart.
  const std::set<int> in(c.faces.begin(), c.faces.end());
  for (int f : c.faces)
    for (int k = 0; k < 3; ++k) {
      const int o = g.across[3 * f + k];
      if (o >= 0 && in.count(o)) {
        EXPECT_FALSE(g.blocked[3 * f + k]) << f << " " << o;
      }
    }
  // Every uv triangle counter-clockwise (exact); uv area = 3D area; E_M mean in the limit.
  double uv_area = 0.0, area = 0.0;
  for (std::size_t i = 0; i < c.faces.size(); ++i) {
    const auto& t = c.uv[i];
    EXPECT_EQ(CGAL::orientation(K::Point_2(t[0].x(), t[0].y()), K::Point_2(t[1].x(), t[1].y()),
                                K::Point_2(t[2].x(), t[2].y())),
              CGAL::LEFT_TURN);
    const Vec2 e1 = t[1] - t[0], e2 = t[2] - t[0];
    uv_area += 0.5 * (e1.x() * e2.y() - e1.y() * e2.x());
    area += g.area[c.faces[i]];
  }
  EXPECT_NEAR(uv_area, area, 1e-9 * area);
  EXPECT_LE(c.mips_mean, options.max_distortion);
}

void expect_merge_keeps_charts_good(const std::string& name) {
  const SurfaceMesh mesh = read_mesh(testing::mesh_path(name)).mesh;
  const UnwrapOptions options;
  const FaceGraph g = build_face_graph(mesh, options);
  std::vector<FlatChart> charts = flattened_charts(g, options);
  const std::size_t before = charts.size();
  const int merges = merge_flat_charts(g, charts, options);
  EXPECT_GT(merges, 0) << name;
  EXPECT_EQ(charts.size(), before - static_cast<std::size_t>(merges));
  // The charts partition the faces.
  std::vector<int> owner(g.num_faces, -1);
  for (std::size_t c = 0; c < charts.size(); ++c)
    for (int f : charts[c].faces) {
      EXPECT_EQ(owner[f], -1) << "face " << f << " in two charts";
      owner[f] = static_cast<int>(c);
    }
  EXPECT_EQ(std::count(owner.begin(), owner.end(), -1), 0);
  for (const FlatChart& c : charts) expect_good_chart(g, c, options);
}

TEST(UnwrapCharts, MergedChartsStayDiscsWithoutFlipsOrCreases) {
  expect_merge_keeps_charts_good("pig.off");
  expect_merge_keeps_charts_good("fandisk.off");
}

TEST(UnwrapCharts, MergeNeverCrossesACrease) {
  // With a low crease angle most edges are blocked; merged charts still hold none inside
  // (checked in expect_good_chart), and charts only merge across unblocked edges.
  const SurfaceMesh mesh = read_mesh(testing::mesh_path("eight.off")).mesh;
  UnwrapOptions options;
  options.crease_angle = 20.0;
  const FaceGraph g = build_face_graph(mesh, options);
  ASSERT_GT(g.crease_edges, 0);
  std::vector<FlatChart> charts = flattened_charts(g, options);
  (void)merge_flat_charts(g, charts, options);
  for (const FlatChart& c : charts) expect_good_chart(g, c, options);
}

}  // namespace
}  // namespace mercator::unwrap_detail
