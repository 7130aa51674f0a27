// Tests of include/mercator/spline/hierarchical.hpp (thesis 4.3.4): data of the once-refined
// space reproduced to 1e-10 when every span is flagged; the base plus the exported overlays equal
// the single refined surface; on a locally bumpy function the hierarchical fit has a lower max
// error than the globally refined fit with more control points (the Table 4.4 pattern) and its
// patches stay near the bump; every documented throw.
#include <mercator/error.hpp>
#include <mercator/spline/hierarchical.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace mercator {
namespace {

struct Samples {
  std::vector<Vec3> points;
  std::vector<Vec2> params;
};

//! n seeded samples of z = f(x, y) on [0,1]^2 (corners included), parameters (x, y).
template <class F>
Samples height_samples(int n, unsigned seed, F&& f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(0, 1);
  Samples s;
  for (int i = 0; i < n; ++i) {
    const double x = i < 4 ? i % 2 : d(rng), y = i < 4 ? i / 2 : d(rng);
    s.points.emplace_back(x, y, f(x, y));
    s.params.emplace_back(x, y);
  }
  return s;
}

//! A gentle wave with a narrow bump at (0.7, 0.3): detail in one corner only.
double bumpy(double x, double y) {
  const double r2 = (x - 0.7) * (x - 0.7) + (y - 0.3) * (y - 0.3);
  return 0.2 * std::sin(2 * x) * std::cos(1.5 * y) + 0.5 * std::exp(-r2 / (2 * 0.04 * 0.04));
}

//! F_0 plus every overlay, each evaluated as its own B-spline surface.
Vec3 sum_of_levels(const HierarchicalFit& h, double u, double v) {
  Vec3 f = evaluate(h.base.surface, u, v);
  for (const HierarchyLevel& level : h.levels)
    for (const OverlayPatch& patch : level.patches) f += evaluate(patch.surface, u, v);
  return f;
}

TEST(Hierarchical, ReproducesDataOfTheRefinedSpaceWhenEverySpanIsFlagged) {
  BSplineSurface fine = make_uniform_bspline(13, 13, 0, 1, 0, 1);  // 8x8 refined once
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> d(-1, 1);
  for (Vec3& c : fine.control_points) c = Vec3(d(rng), d(rng), d(rng));
  const Samples s = height_samples(1500, 7, [](double, double) { return 0.0; });
  std::vector<Vec3> points;
  for (const Vec2& p : s.params) points.push_back(evaluate(fine, p.x(), p.y()));
  HierarchicalFitOptions o;
  o.base.size_u = o.base.size_v = 8;
  o.base.smoothing = 0.0;
  o.base.tolerance = 1e-9;
  o.levels = 3;
  const HierarchicalFit h = fit_hierarchical(points, s.params, o);
  ASSERT_EQ(h.levels.size(), 2u);  // met after one level: the loop stops
  EXPECT_GT(h.levels[0].errors.max, 1e-3);
  EXPECT_EQ(h.levels[1].control_points, 13 * 13);
  EXPECT_LT(h.errors.max, 1e-10);
  EXPECT_TRUE(h.tolerance_met);
  double control = 0;
  for (std::size_t i = 0; i < fine.control_points.size(); ++i)
    control = std::max(control, (fine.control_points[i] - h.surface.control_points[i]).norm());
  EXPECT_LT(control, 1e-8);
}

TEST(Hierarchical, BumpNeedsFewerControlPointsThanGlobalRefinementForALowerMaxError) {
  const Samples s = height_samples(6000, 3, bumpy);
  HierarchicalFitOptions o;
  o.base.size_u = o.base.size_v = 8;
  o.base.tolerance = 0.004;
  o.levels = 3;
  o.compare_global = true;
  const HierarchicalFit h = fit_hierarchical(s.points, s.params, o);
  ASSERT_GE(h.levels.size(), 3u);
  for (std::size_t l = 1; l < h.levels.size(); ++l) {
    EXPECT_LT(h.levels[l].errors.max, h.levels[l - 1].errors.max) << "level " << l;
    EXPECT_FALSE(h.levels[l].patches.empty());
    EXPECT_EQ(h.levels[l].grid_u, 2 * (h.levels[l - 1].grid_u - 3) + 3);
  }
  // the patches stay local: far fewer control points than the finest lattice
  const HierarchyLevel& last = h.levels.back();
  EXPECT_LT(h.control_points, last.grid_u * last.grid_v / 2);
  EXPECT_LT(last.control_points, last.grid_u * last.grid_v / 5);
  // a uniform lattice with at least as many control points has a larger max error
  int g = 4;
  while (g * g < h.control_points) ++g;
  FitOptions global = o.base;
  global.size_u = global.size_v = g;
  global.tolerance.reset();
  global.smoothing.reset();   // the knee rule of its own lattice
  global.norm = FitNorm::l2;  // least squares, as the overlays
  const FitResult uniform = fit_surface(s.points, s.params, global);
  EXPECT_LT(h.errors.max, uniform.errors.max) << g << "x" << g;
  ASSERT_TRUE(h.global.has_value());
  EXPECT_EQ(h.global->grid_u, last.grid_u);
  // F_0 + the overlays as separate surfaces = the one refined B-spline
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> d(0, 1);
  for (int k = 0; k < 500; ++k) {
    const double u = d(rng), v = d(rng);
    EXPECT_LT((sum_of_levels(h, u, v) - evaluate(h.surface, u, v)).norm(), 1e-10);
  }
}

TEST(Hierarchical, BadOptionsThrow) {
  const Samples s = height_samples(100, 1, bumpy);
  HierarchicalFitOptions o;
  o.base.size_u = o.base.size_v = 5;
  o.levels = 0;
  EXPECT_THROW((void)fit_hierarchical(s.points, s.params, o), InputError);
  o.levels = 9;
  EXPECT_THROW((void)fit_hierarchical(s.points, s.params, o), InputError);
  o.levels = 2;
  o.base.norm = FitNorm::linf;
  EXPECT_THROW((void)fit_hierarchical(s.points, s.params, o), InputError);
  o.base.norm = FitNorm::l2;
  o.base.tolerance = 0.0;
  EXPECT_THROW((void)fit_hierarchical(s.points, s.params, o), InputError);
  o.base.tolerance.reset();
  o.base.smoothing = 0.0;
  o.base.size_u = o.base.size_v = 12;  // spans without data under a zero weight: singular
  const Samples few = height_samples(20, 2, bumpy);
  EXPECT_THROW((void)fit_hierarchical(few.points, few.params, o), SolverError);
}

}  // namespace
}  // namespace mercator
