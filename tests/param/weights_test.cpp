// Tests of include/mercator/param/weights.hpp against the formulas and identities of thesis
// 1.2.2-1.2.4: eq. 1.7 values, the harmonic weight of Fig. 1.11, symmetry, convexity, and the
// local reproduction identities used in the proofs of Thms. 1.4 and 1.7.
#include <mercator/core/flat_mesh.hpp>
#include <mercator/error.hpp>
#include <mercator/param/weights.hpp>

#include <gtest/gtest.h>

#include "param_test_meshes.hpp"

#include <cmath>

namespace mercator {
namespace {

using testing::make_mesh;

int find_k(const FlatMesh& f, int v, int w) {
  for (int k = f.adjacency_offsets[v]; k < f.adjacency_offsets[v + 1]; ++k)
    if (f.adjacency[k] == w) return k;
  return -1;
}

TEST(Weights, DistanceWeightsAreEq17) {
  const FlatMesh f = flatten(testing::load("nefertiti.off"));
  const WeightRows uni = compute_weights(f, Weights::uniform);
  const WeightRows cen = compute_weights(f, Weights::centripetal);
  const WeightRows cho = compute_weights(f, Weights::chord);
  EXPECT_TRUE(uni.symmetric && cen.symmetric && cho.symmetric);
  for (int v = 0; v < f.num_vertices; ++v)
    for (int k = f.adjacency_offsets[v]; k < f.adjacency_offsets[v + 1]; ++k) {
      const double len = (f.position(f.adjacency[k]) - f.position(v)).norm();
      EXPECT_EQ(uni.values[k], 1.0);
      EXPECT_NEAR(cen.values[k], 1.0 / std::sqrt(len), 1e-12 / std::sqrt(len));
      EXPECT_NEAR(cho.values[k], 1.0 / len, 1e-12 / len);
    }
}

TEST(Weights, HarmonicWeightOfFigure111) {
  // Thesis, after Thm. 1.4: D_vw1 = D_vw4 = (1 - sqrt 5) / (2 sqrt 10) < 0.
  const FlatMesh f = flatten(testing::figure_1_11());
  const WeightRows w = compute_weights(f, Weights::harmonic);
  const double expected = (1.0 - std::sqrt(5.0)) / (2.0 * std::sqrt(10.0));
  EXPECT_NEAR(w.values[find_k(f, 0, 1)], expected, 1e-14);
  EXPECT_NEAR(w.values[find_k(f, 0, 4)], expected, 1e-14);
  // Prop. 1.2: the sum around the interior vertex is positive anyway.
  double sum = 0;
  for (int k = f.adjacency_offsets[0]; k < f.adjacency_offsets[1]; ++k) sum += w.values[k];
  EXPECT_GT(sum, 0.0);
  // A boundary edge has one triangle: D = cot(alpha) / 2 (eq. 1.10). Edge w1 w2 sees v at the
  // angle between (w1 - v) and (w2 - v).
  const Vec3 a = f.position(1) - f.position(0), b = f.position(2) - f.position(0);
  EXPECT_NEAR(w.values[find_k(f, 1, 2)], 0.5 * a.dot(b) / a.cross(b).norm(), 1e-14);
}

TEST(Weights, HarmonicIsExactlySymmetricAndReproducesPlanarRings) {
  const auto planar = testing::jittered_square(12, 7);
  const FlatMesh f = flatten(make_mesh(planar.points, planar.triangles));
  const WeightRows w = compute_weights(f, Weights::harmonic);
  for (int v = 0; v < f.num_vertices; ++v) {
    Vec3 sum = Vec3::Zero();
    for (int k = f.adjacency_offsets[v]; k < f.adjacency_offsets[v + 1]; ++k) {
      const int u = f.adjacency[k];
      EXPECT_EQ(w.values[k], w.values[find_k(f, u, v)]);  // bit-identical: CHOLMOD, CG
      sum += w.values[k] * (f.position(u) - f.position(v));
    }
    // proof of Thm. 1.4: sum_w D_vw (w - v) = 0 at interior vertices of a planar mesh
    if (!f.on_boundary[v]) {
      EXPECT_LT(sum.norm(), 1e-12);
    }
  }
}

class ConvexWeights : public ::testing::TestWithParam<Weights> {};

TEST_P(ConvexWeights, RowsArePositiveSumToOneAndReproducePlanarRings) {
  // eq. 1.18: sum_i lambda_i q_i = p; on a planar mesh the rings are their own flattening.
  const auto planar = testing::l_shape(6, 3);
  const FlatMesh f = flatten(make_mesh(planar.points, planar.triangles));
  const WeightRows w = compute_weights(f, GetParam());
  EXPECT_FALSE(w.symmetric);
  EXPECT_TRUE(w.warnings.empty());
  for (int v = 0; v < f.num_vertices; ++v) {
    if (f.on_boundary[v]) continue;
    double sum = 0;
    Vec3 centre = Vec3::Zero();
    for (int k = f.adjacency_offsets[v]; k < f.adjacency_offsets[v + 1]; ++k) {
      EXPECT_GT(w.values[k], 0.0);
      sum += w.values[k];
      centre += w.values[k] * f.position(f.adjacency[k]);
    }
    EXPECT_NEAR(sum, 1.0, 1e-14);
    EXPECT_LT((centre - f.position(v)).norm(), 1e-14);
  }
}

TEST_P(ConvexWeights, CurvedMeshRowsAreConvex) {
  const FlatMesh f = flatten(testing::load("lion-head.off"));
  const WeightRows w = compute_weights(f, GetParam());
  for (int v = 0; v < f.num_vertices; ++v) {
    if (f.on_boundary[v]) continue;
    double sum = 0;
    for (int k = f.adjacency_offsets[v]; k < f.adjacency_offsets[v + 1]; ++k) {
      ASSERT_GE(w.values[k], 0.0) << "vertex " << v;
      sum += w.values[k];
    }
    ASSERT_NEAR(sum, 1.0, 1e-12) << "vertex " << v;
  }
}

INSTANTIATE_TEST_SUITE_P(Param, ConvexWeights,
                         ::testing::Values(Weights::shape_preserving, Weights::mean_value));

TEST(Weights, ShapePreservingAtDegreeThreeIsBarycentric) {
  // A planar vertex with three neighbours: every q_i uses the same triangle, so the weights
  // are the barycentric coordinates of v in [w1, w2, w3].
  const SurfaceMesh m = make_mesh({{0.2, 0.3, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}},
                                  {{0, 1, 2}, {0, 2, 3}, {0, 3, 1}});
  const FlatMesh f = flatten(m);
  const WeightRows w = compute_weights(f, Weights::shape_preserving);
  EXPECT_NEAR(w.values[find_k(f, 0, 1)], 0.5, 1e-14);
  EXPECT_NEAR(w.values[find_k(f, 0, 2)], 0.2, 1e-14);
  EXPECT_NEAR(w.values[find_k(f, 0, 3)], 0.3, 1e-14);
}

TEST(Weights, DegenerateFacesGiveFiniteWeightsAndNamedWarnings) {
  // A grid with vertex 7 moved onto its neighbour 8 (a zero-length edge) and one corner of
  // face 36 (cell (3, 3)) moved onto the segment of the two others (a zero-area face).
  const auto soup = testing::jittered_grid(5, 5, 0.0, 1, [](int, int) { return false; });
  std::vector<Vec3> p = soup.points;
  p[7] = p[8];
  const auto t = soup.triangles[36];
  p[t[2]] = 0.5 * (p[t[0]] + p[t[1]]);
  const FlatMesh f = flatten(make_mesh(p, soup.triangles));
  // uniform weights scan every face; harmonic and mean value scan the faces only when one of
  // their rings met a degenerate triangle: all kinds list the same faces.
  const std::vector<int> scanned = compute_weights(f, Weights::uniform).degenerate_faces;
  for (Weights kind : {Weights::uniform, Weights::centripetal, Weights::chord, Weights::harmonic,
                       Weights::shape_preserving, Weights::mean_value}) {
    const WeightRows w = compute_weights(f, kind);
    for (double x : w.values) ASSERT_TRUE(std::isfinite(x)) << to_string(kind);
    ASSERT_FALSE(w.degenerate_faces.empty());
    EXPECT_EQ(w.degenerate_faces, scanned) << to_string(kind);
    ASSERT_FALSE(w.warnings.empty());
    // every listed face really is degenerate, and the warning names the first one
    for (int face : w.degenerate_faces) {
      const Vec3 a = f.position(f.triangles[3 * face]), b = f.position(f.triangles[3 * face + 1]),
                 c = f.position(f.triangles[3 * face + 2]);
      EXPECT_LT((b - a).cross(c - a).norm(), 1e-12);
    }
    EXPECT_NE(w.warnings.front().find(std::to_string(w.degenerate_faces.front())),
              std::string::npos);
  }
}

TEST(Weights, NonFiniteCoordinateThrows) {
  FlatMesh f = flatten(testing::figure_1_13());
  f.positions[4] = std::nan("");
  EXPECT_THROW((void)compute_weights(f, Weights::chord), InputError);
}

TEST(Weights, NamesRoundTrip) {
  for (Weights w : {Weights::uniform, Weights::centripetal, Weights::chord, Weights::harmonic,
                    Weights::shape_preserving, Weights::mean_value})
    EXPECT_EQ(weights_from_string(to_string(w)), w);
  EXPECT_EQ(weights_from_string("shape_preserving"), Weights::shape_preserving);
  EXPECT_THROW((void)weights_from_string("cotan"), InputError);
}

}  // namespace
}  // namespace mercator
