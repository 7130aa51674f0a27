// Tests of unwrap() (include/mercator/unwrap/unwrap.hpp): on the shared closed and
// multi-boundary meshes every chart is a disc of input faces, no uv triangle is flipped or
// mirrored, no two uv triangles overlap, charts keep the padding from each other and from the
// square's edges, the texel density is the same for every chart, E_M is low (computed here from
// the singular values of each face's Jacobian, independently of the library's E_2), coverage is
// the uv area, and seeded runs are identical.
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>
#include <mercator/io/mesh_io.hpp>
#include <mercator/metrics/uv_atlas.hpp>
#include <mercator/unwrap/unwrap.hpp>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <test_data.hpp>
#include "uv_distance.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace mercator {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

SurfaceMesh load(const std::string& name) {
  return read_mesh(testing::mesh_path(name)).mesh;
}

std::array<int, 3> corners(const SurfaceMesh& m, int f) {
  const Halfedge h = m.halfedge(Face(f));
  return {int(m.source(h).idx()), int(m.target(h).idx()), int(m.target(m.next(h)).idx())};
}

Vec3 position(const SurfaceMesh& m, int v) {
  const Point3& p = m.point(Vertex(v));
  return {p.x(), p.y(), p.z()};
}

K::Point_2 p2(const Vec2& p) {
  return {p.x(), p.y()};
}

double uv_area(const std::array<Vec2, 3>& t) {
  const Vec2 a = t[1] - t[0], b = t[2] - t[0];
  return 0.5 * (a.x() * b.y() - a.y() * b.x());
}

//! E_2 = s1/s2 + s2/s1 from the singular values of the 2x2 Jacobian of the face's map, built in
//! an orthonormal frame of the 3D triangle.
double face_energy(const SurfaceMesh& m, int f, const std::array<Vec2, 3>& uv) {
  const auto c = corners(m, f);
  const Vec3 e1 = position(m, c[1]) - position(m, c[0]), e2 = position(m, c[2]) - position(m, c[0]);
  const Vec3 x = e1.normalized();
  const Vec3 y = (e2 - e2.dot(x) * x).normalized();
  Eigen::Matrix2d P, U;
  P << e1.dot(x), e2.dot(x), e1.dot(y), e2.dot(y);
  U.col(0) = uv[1] - uv[0];
  U.col(1) = uv[2] - uv[0];
  const Eigen::Vector2d s = Eigen::JacobiSVD<Eigen::Matrix2d>(U * P.inverse()).singularValues();
  return s[0] / s[1] + s[1] / s[0];
}

struct Measured {
  double mean = 0, p99 = 0;
  int flipped = 0;
};

Measured measure(const SurfaceMesh& m, const Unwrap& u) {
  Measured r;
  std::vector<std::pair<double, double>> energy_area;
  double total = 0, weighted = 0;
  for (int f = 0; f < int(m.number_of_faces()); ++f) {
    const auto& t = u.corner_uv[f];
    if (CGAL::orientation(p2(t[0]), p2(t[1]), p2(t[2])) != CGAL::LEFT_TURN) ++r.flipped;
    const auto c = corners(m, f);
    const double a =
        0.5 *
        (position(m, c[1]) - position(m, c[0])).cross(position(m, c[2]) - position(m, c[0])).norm();
    if (a <= 0) continue;
    const double e = face_energy(m, f, t);
    energy_area.emplace_back(e, a);
    total += a;
    weighted += e * a;
  }
  r.mean = weighted / total;
  std::sort(energy_area.begin(), energy_area.end());
  double acc = 0;
  for (const auto& [e, a] : energy_area) {
    acc += a;
    if (acc >= 0.99 * total) {
      r.p99 = e;
      break;
    }
  }
  return r;
}

using unwrap_test::triangle_distance;

//! Pairs of uv triangles that overlap (exact), of the same chart without a shared mesh vertex,
//! and pairs of different charts closer than `gap`; candidates from a uniform grid.
struct Overlaps {
  int same_chart = 0;
  int other_chart = 0;
  int too_close = 0;
};
Overlaps find_overlaps(const SurfaceMesh& m, const Unwrap& u, double gap) {
  const int n = int(m.number_of_faces());
  const int cells = std::max(1, int(std::sqrt(double(n))));
  std::vector<std::vector<int>> grid(std::size_t(cells) * cells);
  auto cell = [&](double x) { return std::clamp(int((x)*cells), 0, cells - 1); };
  for (int f = 0; f < n; ++f) {
    const auto& t = u.corner_uv[f];
    double x0 = 1, x1 = 0, y0 = 1, y1 = 0;
    for (const Vec2& p : t) {
      x0 = std::min(x0, p.x() - gap), x1 = std::max(x1, p.x() + gap);
      y0 = std::min(y0, p.y() - gap), y1 = std::max(y1, p.y() + gap);
    }
    for (int i = cell(x0); i <= cell(x1); ++i)
      for (int j = cell(y0); j <= cell(y1); ++j) grid[std::size_t(i) * cells + j].push_back(f);
  }
  Overlaps o;
  std::set<std::pair<int, int>> seen;
  for (const auto& list : grid)
    for (std::size_t a = 0; a < list.size(); ++a)
      for (std::size_t b = a + 1; b < list.size(); ++b) {
        const int f = std::min(list[a], list[b]), g = std::max(list[a], list[b]);
        if (!seen.emplace(f, g).second) continue;
        const auto& s = u.corner_uv[f];
        const auto& t = u.corner_uv[g];
        if (u.chart_of_face[f] == u.chart_of_face[g]) {
          const auto cf = corners(m, f), cg = corners(m, g);
          bool share = false;
          for (int x : cf)
            for (int y : cg) share = share || x == y;
          if (share) continue;
          if (CGAL::do_intersect(K::Triangle_2(p2(s[0]), p2(s[1]), p2(s[2])),
                                 K::Triangle_2(p2(t[0]), p2(t[1]), p2(t[2]))))
            ++o.same_chart;
        } else {
          if (CGAL::do_intersect(K::Triangle_2(p2(s[0]), p2(s[1]), p2(s[2])),
                                 K::Triangle_2(p2(t[0]), p2(t[1]), p2(t[2]))))
            ++o.other_chart;
          else if (triangle_distance(s, t) < gap * (1 - 1e-9))
            ++o.too_close;
        }
      }
  return o;
}

void expect_good_atlas(const std::string& name, const UnwrapOptions& options = {},
                       double min_coverage = 0.6) {
  SCOPED_TRACE(name);
  const SurfaceMesh mesh = load(name);
  const Unwrap u = unwrap(mesh, options);
  ASSERT_EQ(u.corner_uv.size(), mesh.number_of_faces());
  ASSERT_EQ(u.chart_of_face.size(), mesh.number_of_faces());
  // Every chart is a disc: the cut mesh has one component per chart, each with one boundary
  // loop and genus 0.
  std::vector<Vec2> cut_uv;
  const SurfaceMesh cut = cut_along_charts(mesh, u, &cut_uv);
  const TopologySummary t = summarize_topology(cut);
  EXPECT_EQ(t.components, u.charts);
  EXPECT_EQ(int(t.boundary_loop_lengths.size()), u.charts);
  EXPECT_EQ(t.genus, 0);
  EXPECT_EQ(t.euler_characteristic, u.charts);  // one per disc
  // No flip (exact), low distortion.
  const Measured e = measure(mesh, u);
  EXPECT_EQ(e.flipped, 0);
  EXPECT_LE(e.mean, 2.02);
  EXPECT_LE(e.p99, 2.3);
  // Inside the square with the padding, no overlaps, charts apart by the padding.
  const double gap = options.padding_texels / options.resolution;
  double uv_total = 0;
  std::map<int, std::pair<double, double>> density;  // chart -> (uv area, 3D area)
  for (int f = 0; f < int(mesh.number_of_faces()); ++f) {
    for (const Vec2& p : u.corner_uv[f]) {
      EXPECT_GE(p.x(), gap * (1 - 1e-9));
      EXPECT_GE(p.y(), gap * (1 - 1e-9));
      EXPECT_LE(p.x(), 1 - gap * (1 - 1e-9));
      EXPECT_LE(p.y(), 1 - gap * (1 - 1e-9));
    }
    const auto c = corners(mesh, f);
    const double a = 0.5 * (position(mesh, c[1]) - position(mesh, c[0]))
                               .cross(position(mesh, c[2]) - position(mesh, c[0]))
                               .norm();
    density[u.chart_of_face[f]].first += uv_area(u.corner_uv[f]);
    density[u.chart_of_face[f]].second += a;
    uv_total += uv_area(u.corner_uv[f]);
  }
  const Overlaps o = find_overlaps(mesh, u, gap);
  EXPECT_EQ(o.same_chart, 0);
  EXPECT_EQ(o.other_chart, 0);
  EXPECT_EQ(o.too_close, 0);
  for (const auto& [chart, areas] : density)
    EXPECT_NEAR(areas.first / areas.second, u.texel_density, 1e-9 * u.texel_density) << chart;
  EXPECT_NEAR(u.coverage, uv_total, 1e-9);
  EXPECT_GE(u.coverage, min_coverage);
  // The seam-aware atlas metrics (charts by equal corner uv) see the same charts and seams.
  const UvAtlasMetrics m = measure_uv_atlas(mesh, u.corner_uv);
  EXPECT_EQ(m.charts, u.charts);
  EXPECT_EQ(m.seam_edges, u.seam_edges);
  EXPECT_EQ(m.flipped_triangles + m.folded_faces + m.overlapping_charts + m.mirrored_charts, 0);
  EXPECT_LT(m.texel_density_spread,
            1e-9);  // measured 0.61-0.72 on these meshes (docs/ALGORITHMS.md)
}

TEST(Unwrap, CowClosedGenus0) {
  expect_good_atlas("cow.off");
}
TEST(Unwrap, EightGenus2) {
  expect_good_atlas("eight.off");
}
TEST(Unwrap, ElephantGenus3) {
  expect_good_atlas("elephant.off");
}
TEST(Unwrap, PigSevenBoundaryLoops) {
  expect_good_atlas("pig.off");
}
TEST(Unwrap, HolesSevenBoundaryLoops) {
  expect_good_atlas("holes.off");
}
TEST(Unwrap, Knot1Genus1) {
  expect_good_atlas("knot1.off");
}
TEST(Unwrap, Bunny00ClosedGenus0) {
  expect_good_atlas("bunny00.off");  // 75k faces, the benchmark's largest closed mesh
}
TEST(Unwrap, CamelClosedGenus0) {
  expect_good_atlas("camel.off");
}
TEST(Unwrap, FandiskClosedGenus0) {
  expect_good_atlas("fandisk.off");
}
TEST(Unwrap, ElkGenus1) {
  expect_good_atlas("elk.off");
}
TEST(Unwrap, HandClosedGenus0) {
  expect_good_atlas("hand.off");
}
TEST(Unwrap, HeadThreeBoundaryLoops) {
  expect_good_atlas("head.off");
}
// Two near-hemispheres: two equal discs fill at most 2 pi (1 - 1/sqrt 2)^2 = 53.9% of a square.
TEST(Unwrap, Sphere966ClosedGenus0) {
  expect_good_atlas("sphere966.off", {}, 0.539);
}

TEST(Unwrap, SeededRunsAreIdentical) {
  const SurfaceMesh mesh = load("eight.off");
  const Unwrap a = unwrap(mesh), b = unwrap(mesh);
  EXPECT_EQ(a.chart_of_face, b.chart_of_face);
  ASSERT_EQ(a.corner_uv.size(), b.corner_uv.size());
  for (std::size_t f = 0; f < a.corner_uv.size(); ++f)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(a.corner_uv[f][k], b.corner_uv[f][k]) << f;
}

TEST(Unwrap, SameAtlasOnOneThreadAsOnAll) {
  // Charts finish in an order that depends on the schedule (disc splits, halves joining the
  // running loop, merge trials taken by whichever thread is free); the atlas must not.
  const SurfaceMesh mesh = load("eight.off");
  const Unwrap all = unwrap(mesh);
  // genus 2: splits and merges happen (the counts also hold the splits before any flattening
  // and the tiny charts' merges, so they do not prove each parallel path ran)
  ASSERT_GT(all.splits_not_disc, 0);
  ASSERT_GT(all.splits_flatten, 0);
  ASSERT_GT(all.merges, 0);
  for (const int threads : {1, 3}) {
    Unwrap other;
    // 3 threads even on a 2-core machine (a task_arena alone gets no more workers than cores)
    const tbb::global_control allowed(tbb::global_control::max_allowed_parallelism, threads);
    tbb::task_arena(threads).execute([&] { other = unwrap(mesh); });
    EXPECT_EQ(all.chart_of_face, other.chart_of_face) << threads;
    ASSERT_EQ(all.corner_uv.size(), other.corner_uv.size());
    for (std::size_t f = 0; f < all.corner_uv.size(); ++f)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(all.corner_uv[f][k], other.corner_uv[f][k]) << f;
  }
}

TEST(Unwrap, GivenChartCountAndPadding) {
  UnwrapOptions options;
  options.charts = 12;
  options.padding_texels = 6;
  options.resolution = 512;
  expect_good_atlas("eight.off", options, 0.45);  // 6 texels of 512 between 12+ charts
}

TEST(Unwrap, UserSeamsAreCut) {
  const SurfaceMesh mesh = load("eight.off");
  // Seams along a path of edges: every edge of the first 40 faces' first edge.
  UnwrapOptions options;
  std::set<std::pair<int, int>> seams;
  for (int f = 0; f < 40; ++f) {
    const auto c = corners(mesh, f);
    options.seams.push_back({c[0], c[1]});
    seams.emplace(std::min(c[0], c[1]), std::max(c[0], c[1]));
  }
  const Unwrap u = unwrap(mesh, options);
  // Both faces of a seam edge lie in different charts, or meet there with different uv.
  for (const Edge e : mesh.edges()) {
    const Halfedge h = mesh.halfedge(e);
    const int a = int(mesh.source(h).idx()), b = int(mesh.target(h).idx());
    if (!seams.count({std::min(a, b), std::max(a, b)})) continue;
    const int f = int(mesh.face(h).idx()), g = int(mesh.face(mesh.opposite(h)).idx());
    EXPECT_NE(u.chart_of_face[f], u.chart_of_face[g]) << a << " " << b;
  }
}

TEST(Unwrap, BadOptionsAndInputThrow) {
  const SurfaceMesh mesh = load("eight.off");
  auto with = [](auto edit) {
    UnwrapOptions o;
    edit(o);
    return o;
  };
  EXPECT_THROW((void)unwrap(mesh, with([](UnwrapOptions& o) { o.resolution = 4; })), InputError);
  EXPECT_THROW((void)unwrap(mesh, with([](UnwrapOptions& o) { o.padding_texels = -1; })),
               InputError);
  EXPECT_THROW((void)unwrap(mesh, with([](UnwrapOptions& o) { o.max_distortion = 1.5; })),
               InputError);
  EXPECT_THROW((void)unwrap(mesh, with([](UnwrapOptions& o) { o.charts = -3; })), InputError);
  EXPECT_THROW((void)unwrap(mesh, with([](UnwrapOptions& o) { o.seams = {{0, 0}}; })), InputError);
  SurfaceMesh empty;
  EXPECT_THROW((void)unwrap(empty), InputError);
  Unwrap wrong;
  EXPECT_THROW((void)cut_along_charts(mesh, wrong), InputError);
}

}  // namespace
}  // namespace mercator
