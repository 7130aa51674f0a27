// Seam-aware atlas metrics against independent computations: polygon clipping areas for the
// overlaps, Eigen::JacobiSVD per face for E_2, exact pixel counts for the coverage.
#include <mercator/error.hpp>
#include <mercator/metrics/uv_atlas.hpp>

#include "metrics_test_util.hpp"
#include "test_data.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

namespace mercator {
namespace {

using testing::grid_mesh;
using testing::position;
using Tri = std::array<Vec2, 3>;
using CornerUv = std::vector<Tri>;

// ------------------------------------------------------------ independent reference helpers

// Corner k of face f as in corner_uv: source(halfedge(f)) first, then along the face.
std::array<int, 3> corners(const SurfaceMesh& mesh, Face f) {
  std::array<int, 3> c{};
  Halfedge h = mesh.halfedge(f);
  for (int k = 0; k < 3; ++k, h = mesh.next(h)) c[k] = int(mesh.source(h).idx());
  return c;
}

double signed_area(const std::vector<Vec2>& poly) {
  double a = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2 &p = poly[i], &q = poly[(i + 1) % poly.size()];
    a += p.x() * q.y() - p.y() * q.x();
  }
  return 0.5 * a;
}

std::vector<Vec2> ccw_polygon(const Tri& t) {
  std::vector<Vec2> p(t.begin(), t.end());
  if (signed_area(p) < 0) std::reverse(p.begin(), p.end());
  return p;
}

// Area of the intersection of two triangles by Sutherland-Hodgman clipping (floating point).
double intersection_area(const Tri& a, const Tri& b) {
  std::vector<Vec2> poly = ccw_polygon(a);
  const std::vector<Vec2> clip = ccw_polygon(b);
  for (std::size_t e = 0; e < 3 && !poly.empty(); ++e) {
    const Vec2 p = clip[e], q = clip[(e + 1) % 3];
    auto side = [&](const Vec2& x) {
      return (q.x() - p.x()) * (x.y() - p.y()) - (q.y() - p.y()) * (x.x() - p.x());
    };
    std::vector<Vec2> out;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Vec2 s = poly[i], t = poly[(i + 1) % poly.size()];
      const double ss = side(s), st = side(t);
      if (ss >= 0) out.push_back(s);
      if ((ss >= 0) != (st >= 0)) out.push_back(s + (t - s) * (ss / (ss - st)));
    }
    poly = out;
  }
  return poly.size() < 3 ? 0.0 : std::abs(signed_area(poly));
}

double reference_mips(const SurfaceMesh& mesh, Face f, const Tri& uv) {
  const auto c = corners(mesh, f);
  Tri u = uv;
  if (signed_area({u[0], u[1], u[2]}) < 0)
    for (Vec2& p : u) p.x() = -p.x();
  const auto r = testing::reference_face(position(mesh, Vertex(c[0])), position(mesh, Vertex(c[1])),
                                         position(mesh, Vertex(c[2])), u[0], u[1], u[2]);
  return (r.s1 * r.s1 + r.s2 * r.s2) / (r.s1 * r.s2);
}

CornerUv xy_corners(const SurfaceMesh& mesh, double scale = 1.0, Vec2 shift = Vec2::Zero()) {
  CornerUv uv;
  for (Face f : mesh.faces()) {
    const auto c = corners(mesh, f);
    Tri t;
    for (int k = 0; k < 3; ++k) t[k] = position(mesh, Vertex(c[k])).head<2>() * scale + shift;
    uv.push_back(t);
  }
  return uv;
}

// A soup of separate triangles (one component each) lying in z = 0.
SurfaceMesh triangle_soup(const std::vector<Tri>& triangles) {
  SurfaceMesh mesh;
  for (const Tri& t : triangles) {
    Vertex v[3];
    for (int k = 0; k < 3; ++k) v[k] = mesh.add_vertex(Point3(t[k].x(), t[k].y(), 0.0));
    if (signed_area({t[0], t[1], t[2]}) > 0) {
      mesh.add_face(v[0], v[1], v[2]);
    } else {
      mesh.add_face(v[0], v[2], v[1]);
    }
  }
  return mesh;
}

// ------------------------------------------------------------------------------------- tests

TEST(MeasureUvAtlas, TwoChartsOverlappingByAKnownTriangle) {
  // The unit square (faces (0,1,3), (0,3,2)) cut along its diagonal into two charts whose uv
  // triangles overlap in the triangle (.25,0) (.5,0) (.5,.25) of area 1/32.
  const SurfaceMesh mesh = grid_mesh(1, 1);
  CornerUv uv = xy_corners(mesh, 0.5);
  const auto c1 = corners(mesh, Face(1));  // vertices 0, 3, 2 in some rotation
  for (int k = 0; k < 3; ++k)              // sheared: 0 -> (.25, 0), 3 -> (.75, 0), 2 -> (.75, .5)
    uv[1][k] = c1[k] == 0 ? Vec2(0.25, 0.0) : c1[k] == 3 ? Vec2(0.75, 0.0) : Vec2(0.75, 0.5);
  const double overlap = intersection_area(uv[0], uv[1]);
  ASSERT_NEAR(overlap, 1.0 / 32.0, 1e-15);
  UvAtlasOptions options;
  options.resolution = 512;
  const UvAtlasMetrics m = measure_uv_atlas(mesh, uv, options);
  EXPECT_EQ(m.charts, 2);
  EXPECT_EQ(m.chart_of_face, (std::vector<int>{0, 1}));
  EXPECT_EQ(m.overlapping_charts, 1);
  EXPECT_EQ(m.folded_faces, 0);
  EXPECT_EQ(m.flipped_triangles, 0);
  EXPECT_EQ(m.mirrored_charts, 0);
  EXPECT_EQ(m.seam_edges, 1);
  EXPECT_NEAR(m.seam_length_ratio, std::sqrt(2.0) / (4.0 + std::sqrt(2.0)), 1e-15);
  // Union area = 1/8 + 1/8 - 1/32; pixel centres miss at most one pixel row along the outline.
  const double perimeter = 2 * (1.0 + std::sqrt(0.5)) + 0.5;
  EXPECT_NEAR(m.coverage, 0.25 - overlap, perimeter / options.resolution);
  // E_2 per face from the SVD: face 0 is a similarity (2), face 1 a shear.
  const double e0 = reference_mips(mesh, Face(0), uv[0]), e1 = reference_mips(mesh, Face(1), uv[1]);
  EXPECT_NEAR(e0, 2.0, 1e-12);
  EXPECT_NEAR(m.mips_energy_mean, (e0 + e1) / 2, 1e-12);  // equal 3D areas
  EXPECT_NEAR(m.mips_energy_max, std::max(e0, e1), 1e-12);
  EXPECT_NEAR(m.mips_energy_p99, std::max(e0, e1), 1e-12);
  EXPECT_NEAR(m.texel_density_spread, 0.0, 1e-12);  // both uv triangles have area 1/8
}

TEST(MeasureUvAtlas, SeparatedChartsDoNotOverlapAndTouchingIsNoOverlap) {
  const SurfaceMesh mesh = grid_mesh(1, 1);
  CornerUv uv = xy_corners(mesh, 0.5);
  uv[1] = {Vec2(0.5, 0.0), Vec2(1.0, 0.5), Vec2(0.5, 0.5)};  // shares the edge x = 0.5 only
  const UvAtlasMetrics m = measure_uv_atlas(mesh, uv);
  EXPECT_EQ(m.charts, 2);
  EXPECT_EQ(m.overlapping_charts, 0);
  EXPECT_EQ(m.folded_faces, 0);
}

TEST(MeasureUvAtlas, MirroredChartIsCountedAndMeasuredLikeItsMirrorImage) {
  const SurfaceMesh mesh = grid_mesh(3, 2);
  CornerUv uv = xy_corners(mesh, 0.1);
  for (Tri& t : uv)
    for (Vec2& p : t) p.x() = 1.0 - p.x();  // a reflection: clockwise, isometric up to scale
  const UvAtlasMetrics m = measure_uv_atlas(mesh, uv);
  EXPECT_EQ(m.charts, 1);
  EXPECT_EQ(m.mirrored_charts, 1);
  EXPECT_EQ(m.flipped_triangles, 0);  // every face agrees with its (clockwise) chart
  EXPECT_EQ(m.folded_faces, 0);
  EXPECT_EQ(m.seam_edges, 0);
  EXPECT_NEAR(m.mips_energy_mean, 2.0, 1e-12);
  EXPECT_NEAR(m.mips_energy_max, 2.0, 1e-12);
  EXPECT_NEAR(m.area_distortion_p99, 1.0, 1e-12);
  // 0.3 x 0.2 of the square, its outline 1 pixel wide at most.
  EXPECT_NEAR(m.coverage, 0.06, 1.0 / 1024);
}

TEST(MeasureUvAtlas, FoldMatchesBruteForceClipping) {
  // A 4x4 grid whose vertex (2, 2) is dragged across its neighbours: some faces flip and overlap.
  const SurfaceMesh mesh = grid_mesh(4, 4);
  std::vector<Vec2> uv_v = testing::xy_of(mesh);
  uv_v[2 * 5 + 2] = Vec2(3.4, 2.3);
  const CornerUv uv = corner_uv_of(mesh, uv_v);
  const UvAtlasMetrics m = measure_uv_atlas(mesh, uv);
  const int n = int(uv.size());
  int flipped = 0;
  std::set<int> folded;
  for (int f = 0; f < n; ++f) flipped += signed_area({uv[f][0], uv[f][1], uv[f][2]}) <= 0 ? 1 : 0;
  for (int f = 0; f < n; ++f)
    for (int g = f + 1; g < n; ++g)
      if (intersection_area(uv[f], uv[g]) > 1e-12) folded.insert(f), folded.insert(g);
  ASSERT_GT(flipped, 0);
  EXPECT_EQ(m.charts, 1);
  EXPECT_EQ(m.mirrored_charts, 0);
  EXPECT_EQ(m.flipped_triangles, flipped);
  EXPECT_EQ(m.folded_faces, int(folded.size()));
  EXPECT_GT(m.folded_faces, flipped);  // their unflipped neighbours are covered twice too
  EXPECT_EQ(m.overlapping_charts, 0);
  int outside = 0;
  for (const Tri& t : uv)
    outside += std::any_of(t.begin(), t.end(), [](const Vec2& p) {
      return p.x() < 0 || p.x() > 1 || p.y() < 0 || p.y() > 1;
    });
  EXPECT_EQ(outside, n - 2);  // the grid spans [0, 4]^2; two faces lie in [0, 1]^2
  EXPECT_EQ(m.faces_outside_unit_square, outside);
}

TEST(MeasureUvAtlas, RandomTrianglesOverlapsMatchBruteForce) {
  // 400 separate triangles (one chart each) at random in [0,1]^2: the grid's chart pairs equal
  // the brute-force pairs with positive clipped area (touching has probability zero).
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(0.0, 1.0), size(0.005, 0.08);
  std::vector<Tri> tris;
  for (int i = 0; i < 400; ++i) {
    const Vec2 c(pos(rng), pos(rng));
    const double s = i % 50 == 0 ? 0.4 : size(rng);  // a few large ones span many grid cells
    tris.push_back({c, c + Vec2(s * pos(rng), -s * pos(rng)), c + Vec2(s * pos(rng), s)});
  }
  const SurfaceMesh mesh = triangle_soup(tris);
  CornerUv uv;
  for (std::size_t i = 0; i < tris.size(); ++i) uv.push_back(tris[i]);
  // Corner order of the mesh faces: faces whose triangle was clockwise were added as (0, 2, 1).
  for (std::size_t i = 0; i < tris.size(); ++i)
    if (signed_area({tris[i][0], tris[i][1], tris[i][2]}) < 0) std::swap(uv[i][1], uv[i][2]);
  const UvAtlasMetrics m = measure_uv_atlas(mesh, uv);
  int pairs = 0;
  for (std::size_t i = 0; i < tris.size(); ++i)
    for (std::size_t j = i + 1; j < tris.size(); ++j)
      pairs += intersection_area(tris[i], tris[j]) > 0.0 ? 1 : 0;
  EXPECT_EQ(m.charts, 400);
  EXPECT_GT(pairs, 10);
  EXPECT_EQ(m.overlapping_charts, pairs);
  EXPECT_EQ(m.folded_faces, 0);
  EXPECT_EQ(m.flipped_triangles, 0);
  EXPECT_EQ(m.mirrored_charts, 0);
  EXPECT_EQ(m.seam_edges, 0);
}

TEST(MeasureUvAtlas, CoverageCountsPixelCentresOfTheUnion) {
  // The triangle x + y <= 1 holds the pixel centres with i + j <= R - 1: R (R + 1) / 2 of R^2.
  const int r = 64;
  const SurfaceMesh mesh = triangle_soup({{Vec2(0, 0), Vec2(1, 0), Vec2(0, 1)}});
  UvAtlasOptions options;
  options.resolution = r;
  const CornerUv one = {{Vec2(0, 0), Vec2(1, 0), Vec2(0, 1)}};
  EXPECT_DOUBLE_EQ(measure_uv_atlas(mesh, one, options).coverage, (r + 1.0) / (2.0 * r));
  // The unit square as one grid chart covers every pixel centre; the same square twice too.
  const SurfaceMesh grid = grid_mesh(5, 3);
  CornerUv square = xy_corners(grid);
  for (Tri& t : square)
    for (Vec2& p : t) p = Vec2(p.x() / 5, p.y() / 3);
  EXPECT_DOUBLE_EQ(measure_uv_atlas(grid, square, options).coverage, 1.0);
}

// Pixel centres of an r x r raster inside (or on the edge of) any of the counter-clockwise
// triangles, by exact orientation tests one centre at a time.
int pixel_centres_inside(const std::vector<Tri>& tris, int r) {
  int inside = 0;
  for (int j = 0; j < r; ++j)
    for (int i = 0; i < r; ++i) {
      const Kernel::Point_2 p((i + 0.5) / r, (j + 0.5) / r);
      inside += std::any_of(tris.begin(), tris.end(), [&](const Tri& t) {
        for (int k = 0; k < 3; ++k) {
          const Vec2 &a = t[k], &b = t[(k + 1) % 3];
          if (CGAL::orientation(Kernel::Point_2(a.x(), a.y()), Kernel::Point_2(b.x(), b.y()), p) ==
              CGAL::RIGHT_TURN)
            return false;
        }
        return true;
      });
    }
  return inside;
}
// Against a pixel-by-pixel count with CGAL's exact orientation, on small random triangles
// whose corners are often pixel centres (edges through centres, horizontal and vertical edges)
// and on slivers along such edges, some reaching out of the square.
TEST(MeasureUvAtlas, CoverageEqualsAnExactCountPerPixel) {
  const int r = 37;
  std::mt19937 random(11);
  std::uniform_real_distribution<double> offset(-0.25, 0.25), anywhere(-0.1, 1.1);
  std::uniform_int_distribution<int> step(-6, 6);
  std::vector<Tri> tris;
  while (tris.size() < 80) {
    const Vec2 base(anywhere(random), anywhere(random));
    const Vec2 snapped((std::floor(base.x() * r) + 0.5) / r, (std::floor(base.y() * r) + 0.5) / r);
    Tri t;
    for (Vec2& p : t)
      p = random() % 2 == 0 ? Vec2(snapped + Vec2(step(random), step(random)) / r)
                            : Vec2(base + Vec2(offset(random), offset(random)));
    if (random() % 4 == 0) t[2] = Vec2(0.5 * (t[0] + t[1]) + Vec2(1e-9, -1e-9));  // a sliver
    const double area = signed_area({t[0], t[1], t[2]});
    if (area == 0.0) continue;
    if (area < 0.0) std::swap(t[1], t[2]);  // as triangle_soup orients its faces
    tris.push_back(t);
  }
  const int inside = pixel_centres_inside(tris, r);
  UvAtlasOptions options;
  options.resolution = r;
  EXPECT_GT(inside, r * r / 4);
  EXPECT_LT(inside, r * r);
  EXPECT_EQ(measure_uv_atlas(triangle_soup(tris), tris, options).coverage, inside / double(r * r));
}

// Corners far out of the square (v * n beyond an int) still cover the pixels inside: against
// an exact count per pixel centre.
TEST(MeasureUvAtlas, CoverageOfTrianglesReachingFarOutOfTheSquare) {
  const int r = 256;  // 1e7 * 256 > INT_MAX
  const std::vector<Tri> tris = {{Vec2(0.1, 0.1), Vec2(1e7, 0.4), Vec2(0.2, 0.7)},
                                 {Vec2(0.5, 0.2), Vec2(0.8, 0.3), Vec2(0.6, 1e7)}};
  const int inside = pixel_centres_inside(tris, r);
  UvAtlasOptions options;
  options.resolution = r;
  EXPECT_GT(inside, r * r / 4);
  EXPECT_EQ(measure_uv_atlas(triangle_soup(tris), tris, options).coverage, inside / double(r * r));
}

TEST(MeasureUvAtlas, TexelDensitySpreadAndAreaDistortion) {
  // Two charts of equal 3D area: one at scale 0.2, one at 0.4 -> densities 0.04 and 0.16.
  const SurfaceMesh mesh = grid_mesh(1, 1);
  CornerUv uv = xy_corners(mesh, 0.2);
  uv[1] = xy_corners(mesh, 0.4, Vec2(0.5, 0.0))[1];
  const UvAtlasMetrics m = measure_uv_atlas(mesh, uv);
  EXPECT_EQ(m.charts, 2);
  EXPECT_NEAR(m.texel_density_spread, 3.0, 1e-12);
  // Area shares 1/5 and 4/5 against 1/2 each: max(r, 1/r) = 2.5 and 1.6; p99 is the larger.
  EXPECT_NEAR(m.area_distortion_p99, 2.5, 1e-12);
  EXPECT_NEAR(m.mips_energy_max, 2.0, 1e-12);
}

TEST(MeasureUvAtlas, PerFaceEnergiesOfARealMeshMatchJacobiSvd) {
  // nefertiti (a disc) under Tutte's embedding: one chart, no flip, no fold; the weighted mean
  // of E_2 equals the SVD computation face by face.
  const SurfaceMesh mesh = testing::read_off(testing::mesh_path("nefertiti.off"));
  const std::vector<Vec2> uv_v = testing::tutte_embedding(mesh);
  const CornerUv uv = corner_uv_of(mesh, uv_v);
  const UvAtlasMetrics m = measure_uv_atlas(mesh, uv);
  double weighted = 0, area = 0, max_e = 0;
  for (Face f : mesh.faces()) {
    const auto r = testing::reference_face(mesh, uv_v, f);
    const double e = (r.s1 * r.s1 + r.s2 * r.s2) / (r.s1 * r.s2);
    weighted += r.area_3d * e, area += r.area_3d, max_e = std::max(max_e, e);
  }
  EXPECT_EQ(m.charts, 1);
  EXPECT_EQ(m.flipped_triangles, 0);
  EXPECT_EQ(m.folded_faces, 0);
  EXPECT_EQ(m.mirrored_charts, 0);
  EXPECT_EQ(m.seam_edges, 0);
  EXPECT_NEAR(m.mips_energy_mean, weighted / area, 1e-9 * weighted / area);
  EXPECT_NEAR(m.mips_energy_max, max_e, 1e-9 * max_e);
  EXPECT_LE(m.mips_energy_p99, m.mips_energy_max);
  EXPECT_GE(m.mips_energy_p99, m.mips_energy_mean * 0.5);
}

TEST(MeasureUvAtlas, RejectsBadInput) {
  const SurfaceMesh mesh = grid_mesh(1, 1);
  CornerUv uv = xy_corners(mesh);
  EXPECT_THROW((void)measure_uv_atlas(mesh, CornerUv(1)), InputError);
  UvAtlasOptions bad;
  bad.resolution = 0;
  EXPECT_THROW((void)measure_uv_atlas(mesh, uv, bad), InputError);
  uv[1][2].y() = std::nan("");
  EXPECT_THROW((void)measure_uv_atlas(mesh, uv), InputError);
  EXPECT_THROW((void)corner_uv_of(mesh, std::vector<Vec2>(3)), InputError);
}

}  // namespace
}  // namespace mercator
