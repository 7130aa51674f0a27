// Tests of include/mercator/metrics/histogram.hpp: brute-force counts, edges, the thesis
// Fig. 3.14 quantities against independent computations.
#include <mercator/error.hpp>
#include <mercator/metrics/histogram.hpp>

#include "metrics/metrics_test_util.hpp"
#include "test_data.hpp"

#include <limits>

namespace mercator {
namespace {

using testing::near_rel;

// Count by the stated rule, from the edges alone.
std::vector<std::size_t> brute_force(const std::vector<double>& values, const Histogram& h) {
  const std::size_t bins = h.counts.size();
  std::vector<std::size_t> counts(bins, 0);
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    for (std::size_t i = 0; i < bins; ++i) {
      const bool last = i + 1 == bins;
      if (v >= h.edges[i] && (v < h.edges[i + 1] || (last && v == h.edges[i + 1]))) {
        ++counts[i];
        break;
      }
    }
  }
  return counts;
}

TEST(Histogram, LinearCountsMatchBruteForce) {
  std::mt19937 rng(1);
  std::normal_distribution<double> d(3.0, 2.0);
  std::vector<double> values(5000);
  for (double& v : values) v = d(rng);
  // Values exactly on edges.
  values.push_back(0.0);
  values.push_back(1.0);
  values.push_back(-4.0);
  for (int bins : {1, 7, 20, 64}) {
    const Histogram h = histogram(values, {bins, -4.0, 10.0, false});
    ASSERT_EQ(h.edges.size(), std::size_t(bins + 1));
    EXPECT_EQ(h.edges.front(), -4.0);
    EXPECT_EQ(h.edges.back(), 10.0);
    for (int i = 0; i < bins; ++i) {
      EXPECT_LT(h.edges[i], h.edges[i + 1]);
      EXPECT_TRUE(near_rel(h.edges[i + 1] - h.edges[i], 14.0 / bins, 1e-12));
    }
    EXPECT_EQ(h.counts, brute_force(values, h));
    std::size_t below = 0, above = 0;
    for (double v : values) {
      below += v < -4.0;
      above += v > 10.0;
    }
    EXPECT_EQ(h.below, below);
    EXPECT_EQ(h.above, above);
    EXPECT_EQ(h.total(), values.size());
    for (double v : values) {
      const int b = h.bin_of(v);
      if (b >= 0) {
        EXPECT_TRUE(v >= h.edges[b] && v <= h.edges[b + 1]);
      }
    }
  }
}

TEST(Histogram, DefaultRangeHoldsEveryFiniteValue) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> d(-50.0, 80.0);
  std::vector<double> values(1000);
  for (double& v : values) v = d(rng);
  values.push_back(std::numeric_limits<double>::quiet_NaN());
  values.push_back(std::numeric_limits<double>::infinity());
  const Histogram h = histogram(values, {13, std::nullopt, std::nullopt, false});
  EXPECT_EQ(h.edges.front(), *std::min_element(values.begin(), values.end() - 2));
  EXPECT_EQ(h.edges.back(), *std::max_element(values.begin(), values.end() - 2));
  EXPECT_EQ(h.below + h.above, 0u);
  EXPECT_EQ(h.non_finite, 2u);
  std::size_t in_bins = 0;
  for (std::size_t c : h.counts) in_bins += c;
  EXPECT_EQ(in_bins, 1000u);
  EXPECT_EQ(h.counts, brute_force(values, h));
}

TEST(Histogram, LogScaleEdgesAreGeometric) {
  std::mt19937 rng(3);
  std::lognormal_distribution<double> d(0.0, 1.5);
  std::vector<double> values(4000);
  for (double& v : values) v = d(rng);
  values.push_back(0.0);
  values.push_back(-1.0);
  const Histogram h = histogram(values, {16, 0.01, 100.0, true});
  EXPECT_TRUE(h.log_scale);
  for (int i = 0; i < 16; ++i) {
    EXPECT_TRUE(near_rel(h.edges[i + 1] / h.edges[i], std::pow(1e4, 1.0 / 16), 1e-12));
  }
  EXPECT_EQ(h.counts, brute_force(values, h));
  std::size_t below = 0, above = 0;
  for (double v : values) {
    below += v < 0.01;
    above += v > 100.0;
  }
  EXPECT_EQ(h.below, below);  // 0 and -1 included
  EXPECT_EQ(h.above, above);
  EXPECT_EQ(h.total(), values.size());
  // Default range on a log scale ignores the non-positive values.
  const Histogram g = histogram(values, {10, std::nullopt, std::nullopt, true});
  EXPECT_GT(g.edges.front(), 0.0);
  EXPECT_EQ(g.below, 2u);
  EXPECT_EQ(g.counts, brute_force(values, g));
}

TEST(Histogram, EmptyRangesAreWidened) {
  const Histogram h = histogram({2.0, 2.0, 2.0}, {4, std::nullopt, std::nullopt, false});
  EXPECT_EQ(h.edges.front(), 1.5);
  EXPECT_EQ(h.edges.back(), 2.5);
  EXPECT_EQ(h.counts, brute_force({2.0, 2.0, 2.0}, h));
  EXPECT_EQ(h.total(), 3u);
  const Histogram g = histogram({}, {3, std::nullopt, std::nullopt, false});
  EXPECT_EQ(g.total(), 0u);
  EXPECT_EQ(g.edges.size(), 4u);
  const Histogram l = histogram({5.0}, {2, std::nullopt, std::nullopt, true});
  EXPECT_EQ(l.edges.front(), 2.5);
  EXPECT_EQ(l.edges.back(), 10.0);
  EXPECT_EQ(l.counts[0] + l.counts[1], 1u);
}

TEST(Histogram, RejectsBadOptions) {
  EXPECT_THROW((void)histogram({1.0}, {0, std::nullopt, std::nullopt, false}), InputError);
  EXPECT_THROW((void)histogram({1.0}, {4, 2.0, 1.0, false}), InputError);
  EXPECT_THROW((void)histogram({1.0}, {4, 1.0, 1.0, false}), InputError);
  EXPECT_THROW((void)histogram({1.0}, {4, 0.0, 1.0, true}), InputError);
  EXPECT_THROW((void)histogram({1.0}, {4, std::numeric_limits<double>::quiet_NaN(), 1.0, false}),
               InputError);
}

// E_2 of the map from an equilateral triangle onto T, through JacobiSVD of its 3x2 Jacobian.
double equilateral_deformation(const Vec3& p0, const Vec3& p1, const Vec3& p2) {
  Eigen::Matrix2d e;
  e << 1.0, 0.5, 0.0, std::sqrt(3.0) / 2;  // edges of the unit equilateral triangle
  Eigen::Matrix<double, 3, 2> p;
  p.col(0) = p1 - p0;
  p.col(1) = p2 - p0;
  const Eigen::JacobiSVD<Eigen::Matrix<double, 3, 2>> svd(p * e.inverse());
  const double s1 = svd.singularValues()(0), s2 = svd.singularValues()(1);
  return (s1 * s1 + s2 * s2) / (s1 * s2);
}

TEST(QualityHistograms, ShapeDeformationMatchesJacobiSvd) {
  const SurfaceMesh mesh = testing::read_off(testing::mesh_path("lion-head.off"));
  const std::vector<double> e = triangle_shape_deformation(mesh);
  ASSERT_EQ(e.size(), mesh.number_of_faces());
  for (Face f : mesh.faces()) {
    const auto c = testing::corners(mesh, f);
    const double ref = equilateral_deformation(testing::position(mesh, Vertex(c[0])),
                                               testing::position(mesh, Vertex(c[1])),
                                               testing::position(mesh, Vertex(c[2])));
    ASSERT_TRUE(near_rel(e[f.idx()], ref, 1e-10)) << f;
    ASSERT_GE(e[f.idx()], 2.0 - 1e-12);
  }
}

TEST(QualityHistograms, EquilateralAndRightTriangles) {
  // An equilateral triangle has shape deformation exactly 2; the grid's right isosceles
  // triangles (1 + 1 + 2) / (2 sqrt(3) / 2) = 4 / sqrt(3), all of one size.
  SurfaceMesh tri;
  tri.add_face(tri.add_vertex(Point3(0, 0, 0)), tri.add_vertex(Point3(1, 0, 0)),
               tri.add_vertex(Point3(0.5, std::sqrt(3.0) / 2, 0)));
  EXPECT_NEAR(triangle_shape_deformation(tri)[0], 2.0, 1e-12);
  const SurfaceMesh grid = testing::grid_mesh(5, 4);
  for (double v : triangle_shape_deformation(grid)) EXPECT_NEAR(v, 4.0 / std::sqrt(3.0), 1e-12);
  for (double v : relative_triangle_sizes(grid)) EXPECT_NEAR(v, 1.0, 1e-12);
  const QualityHistograms q = mesh_quality_histograms(grid, 10);
  EXPECT_EQ(q.relative_size.total(), grid.number_of_faces());
  EXPECT_EQ(*std::max_element(q.relative_size.counts.begin(), q.relative_size.counts.end()),
            grid.number_of_faces());
}

TEST(QualityHistograms, RelativeSizesOfRealMesh) {
  const SurfaceMesh mesh = testing::read_off(testing::mesh_path("nefertiti.off"));
  const std::vector<double> r = relative_triangle_sizes(mesh);
  double sum = 0;
  for (double v : r) sum += v;
  EXPECT_TRUE(near_rel(sum, double(mesh.number_of_faces()), 1e-12));  // mean 1
  // Ratios of relative sizes are ratios of areas.
  auto area = [&](Face f) {
    const auto c = testing::corners(mesh, f);
    const Vec3 a = testing::position(mesh, Vertex(c[0])), b = testing::position(mesh, Vertex(c[1])),
               d = testing::position(mesh, Vertex(c[2]));
    return 0.5 * (b - a).cross(d - a).norm();
  };
  EXPECT_TRUE(near_rel(r[10] / r[200], area(Face(10)) / area(Face(200)), 1e-12));
  const QualityHistograms q = mesh_quality_histograms(mesh, 12);
  EXPECT_EQ(q.relative_size.total(), mesh.number_of_faces());
  EXPECT_EQ(q.relative_size.below + q.relative_size.above, 0u);
  // Range symmetric about 1 on the log scale.
  EXPECT_TRUE(near_rel(q.relative_size.edges.front() * q.relative_size.edges.back(), 1.0, 1e-12));
  EXPECT_EQ(q.shape_deformation.edges.front(), 2.0);
  EXPECT_EQ(q.shape_deformation.counts,
            brute_force(triangle_shape_deformation(mesh), q.shape_deformation));
}

TEST(QualityHistograms, OfADistortionMeasurement) {
  const SurfaceMesh mesh = testing::grid_mesh(6, 6);
  std::vector<Vec2> uv = testing::xy_of(mesh);
  uv[3 * 7 + 3] = Vec2(5.5, 1.2);  // some faces flip
  const DistortionMetrics m = measure_distortion(mesh, uv);
  ASSERT_GT(m.flipped_triangles, 0u);
  const QualityHistograms q = distortion_histograms(m, 8);
  EXPECT_EQ(q.relative_size.total(), m.faces);
  EXPECT_EQ(q.relative_size.below, m.flipped_triangles);           // area ratio <= 0
  EXPECT_EQ(q.shape_deformation.non_finite, m.flipped_triangles);  // E_2 = inf
  EXPECT_EQ(q.shape_deformation.counts, brute_force(m.per_face_mips, q.shape_deformation));
  EXPECT_EQ(q.relative_size.counts, brute_force(m.per_face_area_ratio, q.relative_size));
  const DistortionMetrics lean =
      measure_distortion(mesh, uv, {.per_face = false, .check_boundary = true});
  EXPECT_THROW((void)distortion_histograms(lean), InputError);
}

}  // namespace
}  // namespace mercator
