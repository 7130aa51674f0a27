// Tests of include/mercator/param/linear.hpp: the theorems and exact examples of thesis 1.2 —
// reproduction (Thms. 1.4, 1.7), Figs. 1.11 and 1.13, bijectivity (Thm. 1.6) on the shared disc
// meshes, the iterative solvers of 1.2.6 against the direct solution, and every documented throw.
#include <mercator/core/flat_mesh.hpp>
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>
#include <mercator/metrics/distortion.hpp>
#include <mercator/param/linear.hpp>

#include <gtest/gtest.h>

#include "numerics/numerics_test_util.hpp"
#include "param_test_meshes.hpp"

#include <cmath>

namespace mercator {
namespace {

using testing::make_mesh;

double max_distance(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}

// ---------------------------------------------------------------- reproduction, Thms. 1.4 / 1.7

class Reproduction : public ::testing::TestWithParam<int> {
 protected:
  static testing::PlanarMesh domain(int which) {
    return which == 0 ? testing::jittered_square(14, 42) : testing::l_shape(7, 9);
  }
};

TEST_P(Reproduction, HarmonicShapePreservingAndMeanValueReproducePlanarMeshes) {
  const testing::PlanarMesh planar = domain(GetParam());
  // in 3D, on an arbitrary plane: `project` recovers it up to a rigid motion
  const SurfaceMesh m = make_mesh(testing::rotated_into_3d(planar.points), planar.triangles);
  for (Weights w : {Weights::harmonic, Weights::shape_preserving, Weights::mean_value}) {
    const Parameterization p =
        parameterize_linear(m, {.weights = w, .boundary = BoundaryMap::project});
    EXPECT_LT(testing::rigid_distance(p.uv, planar.points), 1e-9) << to_string(w);
    EXPECT_TRUE(p.warnings.empty());
  }
}

TEST_P(Reproduction, SpringWeightsDoNotReproduce) {
  // Fig. 1.4: uniform and chord-length spring models move the interior of a planar mesh.
  const testing::PlanarMesh planar = domain(GetParam());
  const SurfaceMesh m = make_mesh(testing::rotated_into_3d(planar.points), planar.triangles);
  for (Weights w : {Weights::uniform, Weights::chord}) {
    const Parameterization p =
        parameterize_linear(m, {.weights = w, .boundary = BoundaryMap::project});
    EXPECT_GT(testing::rigid_distance(p.uv, planar.points), 1e-3) << to_string(w);
  }
}

INSTANTIATE_TEST_SUITE_P(Param, Reproduction, ::testing::Values(0, 1));

// ---------------------------------------------------------------- Fig. 1.11

TEST(Figure111, HarmonicMapLeavesTheSquareAndFlipsOneTriangle) {
  const SurfaceMesh m = testing::figure_1_11();
  // The boundary w1..w4 is planar, so `project` gives psi(w_i) = w_i up to a rigid motion.
  const Parameterization p =
      parameterize_linear(m, {.weights = Weights::harmonic, .boundary = BoundaryMap::project});
  Vec2 centre = Vec2::Zero();
  for (int i = 1; i <= 4; ++i) centre += p.uv[i] / 4;
  const double expected = (5 * std::sqrt(5.0) - 1) / (3 * std::sqrt(5.0) + 1);
  EXPECT_NEAR(expected, 1.320715, 1e-6);
  EXPECT_NEAR((p.uv[0] - centre).norm(), expected, 1e-12);
  // psi(v) lies on the perpendicular bisector of w2 w3 (towards v's projection (2, 0))
  EXPECT_NEAR((p.uv[0] - p.uv[2]).norm(), (p.uv[0] - p.uv[3]).norm(), 1e-12);
  const DistortionMetrics d = measure_distortion(m, p.uv);
  EXPECT_EQ(d.flipped_triangles, 1u);
  ASSERT_EQ(d.flipped_faces.size(), 1u);
  EXPECT_EQ(d.flipped_faces[0], 1);  // [v, w2, w3]
  EXPECT_FALSE(d.bijective);
}

TEST(Figure111, ShapePreservingMapFlipsNothing) {
  const SurfaceMesh m = testing::figure_1_11();
  for (BoundaryMap b : {BoundaryMap::project, BoundaryMap::square, BoundaryMap::circle}) {
    const Parameterization p =
        parameterize_linear(m, {.weights = Weights::shape_preserving, .boundary = b});
    const DistortionMetrics d = measure_distortion(m, p.uv);
    EXPECT_EQ(d.flipped_triangles, 0u) << to_string(b);
    EXPECT_TRUE(d.bijective) << to_string(b);
  }
}

// ---------------------------------------------------------------- Fig. 1.13

TEST(Figure113, ConvexWeightsWithANonConvexBoundaryAreNotBijective) {
  const SurfaceMesh m = testing::figure_1_13();
  const FlatMesh f = flatten(m);
  WeightRows w;  // lambda_vw_i = 1/4 for the interior vertex
  w.values.assign(f.adjacency.size(), 0.0);
  for (int k = f.adjacency_offsets[0]; k < f.adjacency_offsets[1]; ++k) w.values[k] = 0.25;
  const std::vector<int> fixed{1, 2, 3, 4};
  const std::vector<Vec2> psi{{0, 0}, {1, 0}, {1.0 / 3, 1.0 / 7}, {0, 1}};
  for (SolverKind kind : {SolverKind::direct, SolverKind::bicgstab, SolverKind::gauss_seidel}) {
    SolverOptions s;
    s.kind = kind;
    const Parameterization p = solve_linear_map(f, w, fixed, psi, s);
    EXPECT_NEAR(p.uv[0].x(), 1.0 / 3, 1e-12) << to_string(kind);
    EXPECT_NEAR(p.uv[0].y(), 2.0 / 7, 1e-12) << to_string(kind);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(p.uv[fixed[i]], psi[i]);
    const DistortionMetrics d = measure_distortion(m, p.uv);
    EXPECT_GE(d.flipped_triangles, 1u);
    EXPECT_FALSE(d.bijective);
  }
  // the same weights with the original (convex) square boundary reproduce v = (1/2, 1/2)
  const std::vector<Vec2> square{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const Parameterization q = solve_linear_map(f, w, fixed, square);
  EXPECT_LT((q.uv[0] - Vec2(0.5, 0.5)).norm(), 1e-14);
}

// ---------------------------------------------------------------- Thm. 1.6

TEST(Bijectivity, ConvexCombinationMapsWithConvexBoundariesNeverFlip) {
  for (const std::string& name : testing::disc_meshes()) {
    if (testing::sanitized() && name == "lion-head.off") continue;  // slow under ASan
    const SurfaceMesh m = testing::load(name);
    for (Weights w : {Weights::uniform, Weights::centripetal, Weights::chord,
                      Weights::shape_preserving, Weights::mean_value})
      for (BoundaryMap b : {BoundaryMap::circle, BoundaryMap::square}) {
        const Parameterization p = parameterize_linear(m, {.weights = w, .boundary = b});
        const DistortionMetrics d = measure_distortion(m, p.uv);
        EXPECT_EQ(d.flipped_triangles, 0u) << name << " " << to_string(w) << " " << to_string(b);
        EXPECT_TRUE(d.bijective) << name << " " << to_string(w) << " " << to_string(b);
        EXPECT_GT(p.seconds_assembly, 0.0);
        EXPECT_GE(p.seconds_total, p.seconds_assembly);
      }
  }
}

// ---------------------------------------------------------------- 1.2.6 solvers

// A 2 x 2 grid with an ear under its bottom edge 0-1 (apex 9): with the grid's corners as the
// square's corners, the ear's image has zero area (Cor. 1.3) until the chord 0-1 is split.
TEST(Bijectivity, SplittingStraightSideChordsMakesSquareMapsBijective) {
  std::vector<Vec3> p;
  for (int j = 0; j <= 2; ++j)
    for (int i = 0; i <= 2; ++i) p.emplace_back(i, j, 0);
  p.emplace_back(0.5, -0.3, 0);
  const SurfaceMesh eared = make_mesh(p, {{0, 1, 4},
                                          {0, 4, 3},
                                          {1, 2, 5},
                                          {1, 5, 4},
                                          {3, 4, 7},
                                          {3, 7, 6},
                                          {4, 5, 8},
                                          {4, 8, 7},
                                          {0, 9, 1}});
  for (Weights w : {Weights::uniform, Weights::centripetal, Weights::chord,
                    Weights::shape_preserving, Weights::mean_value}) {
    LinearParamOptions options;
    options.weights = w;
    options.boundary = BoundaryMap::square;
    options.corners = {0, 2, 8, 6};
    const Parameterization before = parameterize_linear(eared, options);
    EXPECT_FALSE(measure_distortion(eared, before.uv).bijective) << to_string(w);
    ASSERT_FALSE(before.warnings.empty());
    EXPECT_NE(before.warnings.back().find("Cor. 1.3"), std::string::npos) << before.warnings.back();
    EXPECT_EQ(before.corners, (std::vector<int>{0, 2, 8, 6}));

    SurfaceMesh split = eared;
    const ChordSplit s = split_straight_side_chords(split, options);
    EXPECT_EQ(s.split_edges, 1);
    EXPECT_EQ(s.corners, (std::vector<int>{0, 2, 8, 6}));
    ASSERT_EQ(split.number_of_vertices(), 11u);
    ASSERT_EQ(split.number_of_faces(), 11u);  // two faces cut in two
    EXPECT_TRUE(is_disc(split));
    const Point3 m = split.point(Vertex(10));
    EXPECT_DOUBLE_EQ(m.x(), 0.5);  // the chord's midpoint
    EXPECT_DOUBLE_EQ(m.y(), 0.0);
    options.corners = s.corners;
    const Parameterization after = parameterize_linear(split, options);
    const DistortionMetrics d = measure_distortion(split, after.uv);
    EXPECT_TRUE(d.bijective) << to_string(w);
    EXPECT_EQ(d.flipped_triangles, 0u) << to_string(w);
    for (const std::string& warning : after.warnings)
      EXPECT_EQ(warning.find("Cor. 1.3"), std::string::npos) << warning;
    // A second split finds nothing left.
    EXPECT_EQ(split_straight_side_chords(split, options).split_edges, 0);
  }
  // The circle needs no split.
  SurfaceMesh untouched = eared;
  EXPECT_EQ(split_straight_side_chords(untouched, {}).split_edges, 0);
  EXPECT_EQ(untouched.number_of_vertices(), 10u);
}

TEST(Solvers, IterativeSolversReachTheDirectSolutionInTheThesisOrder) {
  const SurfaceMesh m = testing::load(testing::sanitized() ? "nefertiti.off" : "lion-head.off");
  LinearParamOptions o{.weights = Weights::chord, .boundary = BoundaryMap::circle};
  const Parameterization direct = parameterize_linear(m, o);
  EXPECT_EQ(direct.stats.iterations, 1);

  auto run = [&](const SurfaceMesh& mesh, const Parameterization& reference, SolverKind kind,
                 int max_iterations = 100000) {
    LinearParamOptions it = o;
    it.solver.kind = kind;
    it.solver.omega = 1.9;
    it.solver.tolerance = 1e-12;
    it.solver.max_iterations = max_iterations;
    const Parameterization p = parameterize_linear(mesh, it);
    if (p.stats.converged) {  // uv within 1 (the circle's radius): relative = absolute
      EXPECT_LT(max_distance(p.uv, reference.uv), 1e-8) << to_string(kind);
    }
    return p;
  };
  const Parameterization sor = run(m, direct, SolverKind::sor);
  const Parameterization cg = run(m, direct, SolverKind::cg);
  const Parameterization pcg = run(m, direct, SolverKind::pcg);
  EXPECT_TRUE(sor.stats.converged && cg.stats.converged && pcg.stats.converged);
  // Figs. 1.20, 1.23: Gauss-Seidel has not converged after the iterations SOR needed
  const Parameterization gs = run(m, direct, SolverKind::gauss_seidel, sor.stats.iterations);
  EXPECT_FALSE(gs.stats.converged);
  EXPECT_GT(sor.stats.iterations, cg.stats.iterations);
  EXPECT_GT(cg.stats.iterations, pcg.stats.iterations);  // Figs. 1.21, 1.23
  std::printf(
      "chord, circle: sor(1.9) %d, cg %d, pcg %d iterations; gauss-seidel unconverged "
      "after %d\n",
      sor.stats.iterations, cg.stats.iterations, pcg.stats.iterations, gs.stats.iterations);
  // Gauss-Seidel does reach the direct solution, on a small mesh
  const SurfaceMesh small = testing::load("nefertiti.off");
  const Parameterization small_direct = parameterize_linear(small, o);
  EXPECT_TRUE(run(small, small_direct, SolverKind::gauss_seidel).stats.converged);

  // non-symmetric: shape-preserving with BiCGSTAB
  LinearParamOptions sp{.weights = Weights::shape_preserving, .boundary = BoundaryMap::circle};
  const Parameterization sp_direct = parameterize_linear(m, sp);
  sp.solver.kind = SolverKind::bicgstab;
  sp.solver.tolerance = 1e-13;
  const Parameterization sp_it = parameterize_linear(m, sp);
  EXPECT_LT(max_distance(sp_it.uv, sp_direct.uv), 1e-8);
}

//! The non-symmetric systems (1.15) are factored without pivoting (SupernodalLu): on every disc
//! mesh of the data their maps equal those of UMFPACK's partial-pivoting LU.
TEST(Solvers, LuWithoutPivotingMatchesUmfpackOnEveryDiscMesh) {
  for (const std::string& name : testing::disc_meshes()) {
    if (testing::sanitized() && name == "lion-head.off") continue;  // slow under ASan
    const SurfaceMesh m = testing::load(name);
    for (Weights w : {Weights::shape_preserving, Weights::mean_value}) {
      const LinearParamOptions o{.weights = w, .boundary = BoundaryMap::circle};
      const Parameterization lu = parameterize_linear(m, o);
      EXPECT_EQ(lu.stats.method, "supernodal-lu") << name;
      LinearParamOptions pivoting = o;
      pivoting.solver.direct.pivot_free_lu = false;
      const Parameterization umfpack = parameterize_linear(m, pivoting);
      EXPECT_EQ(umfpack.stats.method, "umfpack") << name;
      EXPECT_LT(max_distance(lu.uv, umfpack.uv), 1e-11) << name << " " << to_string(w);
    }
  }
}

//! Multigrid (beyond the thesis) reaches the direct solution on every weight family of a real
//! mesh, harmonic (cotangent weights, some negative) and the non-symmetric convex combinations
//! included, in far fewer iterations than PCG.
TEST(Solvers, AmgReachesTheDirectSolutionForEveryWeight) {
  const SurfaceMesh m = testing::load(testing::sanitized() ? "nefertiti.off" : "lion-head.off");
  for (const Weights w :
       {Weights::uniform, Weights::harmonic, Weights::mean_value, Weights::shape_preserving}) {
    LinearParamOptions o{.weights = w, .boundary = BoundaryMap::circle};
    const Parameterization direct = parameterize_linear(m, o);
    o.solver.kind = SolverKind::amg;
    o.solver.tolerance = 1e-12;
    const Parameterization amg = parameterize_linear(m, o);
    EXPECT_TRUE(amg.stats.converged) << to_string(w);
    EXPECT_LT(max_distance(amg.uv, direct.uv), 1e-8) << to_string(w);
    EXPECT_LT(amg.stats.iterations, 60) << to_string(w);
    if (is_symmetric(w)) {
      o.solver.kind = SolverKind::pcg;
      EXPECT_GT(parameterize_linear(m, o).stats.iterations, 4 * amg.stats.iterations)
          << to_string(w);
    }
  }
}

TEST(Solvers, TraceErrorStartsAtOneAndDecreases) {
  const SurfaceMesh m = testing::load("nefertiti.off");
  LinearParamOptions o{.weights = Weights::harmonic, .boundary = BoundaryMap::circle};
  o.solver.kind = SolverKind::pcg;
  o.solver.tolerance = 1e-12;
  o.trace_error = true;
  const Parameterization p = parameterize_linear(m, o);
  ASSERT_FALSE(p.stats.trace.empty());
  EXPECT_LT(p.stats.trace.back().error, 1e-6);
  EXPECT_LE(p.stats.trace.back().error, p.stats.trace.front().error);
  for (const ConvergenceSample& s : p.stats.trace) EXPECT_TRUE(std::isfinite(s.error));
}

TEST(Solvers, StartIsTheProjectionIntoTheBoundaryPlane) {
  // For a planar mesh with the `project` boundary and reproducing weights, the starting guess
  // (projection into the boundary's least-squares plane) is already the solution: zero iterations
  // or one.
  const testing::PlanarMesh planar = testing::jittered_square(10, 4);
  const SurfaceMesh m = make_mesh(testing::rotated_into_3d(planar.points), planar.triangles);
  LinearParamOptions o{.weights = Weights::harmonic, .boundary = BoundaryMap::project};
  o.solver.kind = SolverKind::cg;
  o.solver.tolerance = 1e-9;
  const Parameterization p = parameterize_linear(m, o);
  EXPECT_LE(p.stats.iterations, 1);
  EXPECT_LT(testing::rigid_distance(p.uv, planar.points), 1e-9);
}

// ---------------------------------------------------------------- errors and degenerate input

TEST(Errors, NotADiscThrowsTopologyError) {
  for (const char* name : {"sphere966.off", "holes.off"}) {
    const SurfaceMesh m = testing::load(name);
    try {
      (void)parameterize_linear(m);
      ADD_FAILURE() << name << " did not throw";
    } catch (const TopologyError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("not a disc"), std::string::npos) << what;
      EXPECT_NE(
          what.find(std::string(name) == "holes.off" ? "7 boundary loops" : "0 boundary loops"),
          std::string::npos)
          << what;
      EXPECT_NE(what.find("mercator atlas"), std::string::npos) << what;
    }
  }
}

TEST(Errors, InvalidOptionsThrowInputError) {
  const SurfaceMesh m = testing::load("nefertiti.off");
  LinearParamOptions cg{.weights = Weights::shape_preserving};
  cg.solver.kind = SolverKind::cg;
  EXPECT_THROW((void)parameterize_linear(m, cg), InputError);
  cg.solver.kind = SolverKind::pcg;
  cg.weights = Weights::mean_value;
  EXPECT_THROW((void)parameterize_linear(m, cg), InputError);
  EXPECT_THROW((void)parameterize_linear(m, {.boundary = BoundaryMap::square, .corners = {0, 1}}),
               InputError);
  EXPECT_THROW(
      (void)parameterize_linear(m, {.boundary = BoundaryMap::circle, .corners = {0, 1, 2, 3}}),
      InputError);
}

TEST(Errors, SolveLinearMapChecksItsArguments) {
  const FlatMesh f = flatten(testing::figure_1_13());
  const WeightRows w = compute_weights(f, Weights::mean_value);
  const std::vector<int> fixed{1, 2, 3, 4};
  const std::vector<Vec2> psi{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const std::vector<Vec2> three{{0, 0}, {1, 0}, {1, 1}};
  EXPECT_THROW((void)solve_linear_map(f, w, fixed, three), InputError);
  EXPECT_THROW((void)solve_linear_map(f, w, {}, {}), InputError);
  EXPECT_THROW((void)solve_linear_map(f, w, std::vector<int>{1, 2, 3, 9}, psi), InputError);
  EXPECT_THROW((void)solve_linear_map(f, w, std::vector<int>{1, 2, 3, 3}, psi), InputError);
  WeightRows shorter = w;
  shorter.values.pop_back();
  EXPECT_THROW((void)solve_linear_map(f, shorter, fixed, psi), InputError);
  WeightRows zero = w;
  std::fill(zero.values.begin(), zero.values.end(), 0.0);
  EXPECT_THROW((void)solve_linear_map(f, zero, fixed, psi), InputError);
  SolverOptions cg;
  cg.kind = SolverKind::cg;
  EXPECT_THROW((void)solve_linear_map(f, w, fixed, psi, cg), InputError);
  const std::vector<Vec2> nan{{0, 0}, {1, 0}, {std::nan(""), 1}, {0, 1}};
  EXPECT_THROW((void)solve_linear_map(f, w, fixed, nan), InputError);
  // a free boundary vertex with a real row is fine (Fig. 1.18: fixing a subset)
  const WeightRows chord = compute_weights(f, Weights::chord);
  const Parameterization p = solve_linear_map(f, chord, std::vector<int>{1, 2, 3},
                                              std::vector<Vec2>{{0, 0}, {1, 0}, {1, 1}});
  for (const Vec2& x : p.uv) EXPECT_TRUE(x.allFinite());
}

TEST(Errors, ZeroRowSumThrowsInputErrorAndIndefiniteSystemThrowsSolverError) {
  // v's weights (+1, -1, +1, -1) sum to zero: a clear InputError, not a NaN.
  const FlatMesh f = flatten(testing::figure_1_13());
  WeightRows w;
  w.values.assign(f.adjacency.size(), 0.0);
  double sign = 1;
  for (int k = f.adjacency_offsets[0]; k < f.adjacency_offsets[1]; ++k, sign = -sign)
    w.values[k] = sign;
  const std::vector<int> fixed{1, 2, 3, 4};
  const std::vector<Vec2> psi{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_THROW((void)solve_linear_map(f, w, fixed, psi), InputError);
  // "symmetric" negative spring constants: A = (-1) is not positive definite -> CHOLMOD fails
  for (int k = f.adjacency_offsets[0]; k < f.adjacency_offsets[1]; ++k) w.values[k] = -0.25;
  w.symmetric = true;
  EXPECT_THROW((void)solve_linear_map(f, w, fixed, psi), SolverError);
}

TEST(Degenerate, ZeroLengthEdgeAndZeroAreaFaceGiveFiniteUvAndAWarning) {
  const auto soup = testing::jittered_grid(6, 6, 0.0, 1, [](int, int) { return false; });
  std::vector<Vec3> p = soup.points;
  p[8] = p[9];  // zero-length edge between interior vertices (1,1) and (2,1)
  const auto t = soup.triangles[2 * (3 * 6 + 3)];  // a face of cell (3, 3)
  p[t[2]] = 0.5 * (p[t[0]] + p[t[1]]);             // zero area
  const SurfaceMesh m = make_mesh(p, soup.triangles);
  for (Weights w : {Weights::uniform, Weights::centripetal, Weights::chord, Weights::harmonic,
                    Weights::shape_preserving, Weights::mean_value}) {
    Parameterization r;
    try {
      r = parameterize_linear(m, {.weights = w, .boundary = BoundaryMap::circle});
    } catch (const SolverError& e) {
      ADD_FAILURE() << to_string(w) << ": " << e.what();
      continue;
    }
    for (const Vec2& x : r.uv) ASSERT_TRUE(x.allFinite()) << to_string(w);
    ASSERT_FALSE(r.warnings.empty()) << to_string(w);
    EXPECT_NE(r.warnings.front().find("degenerate faces"), std::string::npos) << r.warnings.front();
  }
}

}  // namespace
}  // namespace mercator
