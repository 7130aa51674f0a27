// Hierarchical B-spline fitting (thesis 4.3.4): overlay patches on dyadically refined lattices
// where the error exceeds the tolerance, each level a small least-squares problem in F + T.
#include <mercator/error.hpp>
#include <mercator/spline/hierarchical.hpp>

#include "core/stopwatch.hpp"
#include "spline/detail/fit_system.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

namespace mercator {

namespace {

using spline_detail::Collocation;
using spline_detail::point_errors;
using spline_detail::Sparse;
using spline_detail::StencilMatrix;
using spline_detail::summarize;

void check_options(const HierarchicalFitOptions& o) {
  if (o.levels < 1 || o.levels > 8)
    throw InputError("hierarchical fit: " + std::to_string(o.levels) +
                     " levels; give 1..8 (each halves the knot spacing)");
  if (o.base.norm != FitNorm::l2 && o.base.norm != FitNorm::automatic)
    throw InputError(
        "hierarchical fit: the overlays are least-squares fits (thesis 4.3.4); "
        "use the l2 norm");
  if (o.base.tolerance && *o.base.tolerance == 0)
    throw InputError(
        "hierarchical fit: tolerance 0 asks for interpolation; give a tolerance > 0 "
        "or none");
}

struct Rect {
  int u0, v0, u1, v1;  // control indices [u0, u1) x [v0, v1)
};

bool overlap(const Rect& a, const Rect& b) {
  return a.u0 < b.u1 && b.u0 < a.u1 && a.v0 < b.v1 && b.v0 < a.v1;
}

//! The control points whose support meets a flagged knot span (span (a, b) carries the 4 x 4
//! control points [a, a+4) x [b, b+4)), as disjoint rectangles: one per overlay patch.
std::vector<Rect> patch_rectangles(const BSplineSurface& s, const Collocation& b,
                                   const std::vector<double>& errors, double threshold,
                                   int& flagged) {
  std::vector<Rect> rects;
  std::vector<char> marked(static_cast<std::size_t>(s.size_u) * s.size_v, 0);
  flagged = 0;
  for (int p = 0; p < b.points(); ++p) {
    if (!(errors[p] > threshold)) continue;
    ++flagged;
    const int a = b.first[p] / s.size_v, c = b.first[p] % s.size_v;
    if (marked[static_cast<std::size_t>(a) * s.size_v + c]) continue;  // span seen
    marked[static_cast<std::size_t>(a) * s.size_v + c] = 1;
    rects.push_back({a, c, a + 4, c + 4});
  }
  // merge overlapping rectangles into their bounding box until they are disjoint
  for (bool merged = true; merged;) {
    merged = false;
    for (std::size_t i = 0; i < rects.size() && !merged; ++i)
      for (std::size_t j = i + 1; j < rects.size(); ++j) {
        if (!overlap(rects[i], rects[j])) continue;
        rects[i] = {std::min(rects[i].u0, rects[j].u0), std::min(rects[i].v0, rects[j].v0),
                    std::max(rects[i].u1, rects[j].u1), std::max(rects[i].v1, rects[j].v1)};
        rects.erase(rects.begin() + static_cast<std::ptrdiff_t>(j));
        merged = true;
        break;
      }
  }
  return rects;
}

//! min over G in span{N_i : i free} of mu J(F + G) + sum |F(p) + G(p) - P|^2 (thesis 4.3.4): the
//! normal equations (B^T B + mu A)_SS g = B_S^T (P - F(p)) - mu (A c)_S, solved and added; the
//! matrix is the free rows and columns of the level's stencils.
void fit_overlay(BSplineSurface& f, const Collocation& b, std::span<const Vec3> points,
                 const StencilMatrix& btb, const StencilMatrix& a, double mu,
                 const std::vector<Rect>& rects) {
  const int k = f.size_u * f.size_v;
  std::vector<int> local(static_cast<std::size_t>(k), -1);
  std::vector<int> global;
  for (const Rect& r : rects)
    for (int i = r.u0; i < r.u1; ++i)
      for (int j = r.v0; j < r.v1; ++j) {
        local[static_cast<std::size_t>(i) * f.size_v + j] = static_cast<int>(global.size());
        global.push_back(i * f.size_v + j);
      }
  const int free = static_cast<int>(global.size());
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(free, 3);
  for (int p = 0; p < b.points(); ++p) {  // B_S^T (P - F(p))
    bool any = false;
    for (int r = 0; r < 16 && !any; ++r) any = local[b.column(p, r)] >= 0;
    if (!any) continue;
    const double* val = b.value.data() + p * 16;
    Vec3 residual = points[p];
    for (int r = 0; r < 16; ++r) residual -= val[r] * f.control_points[b.column(p, r)];
    for (int r = 0; r < 16; ++r)
      if (const int row = local[b.column(p, r)]; row >= 0)
        rhs.row(row) += val[r] * residual.transpose();
  }
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<std::size_t>(free) * 49);
  for (int row = 0; row < free; ++row) {
    const int i = global[row] / f.size_v, j = global[row] % f.size_v;
    const std::size_t base = static_cast<std::size_t>(global[row]) * 49;
    for (int di = -3; di <= 3; ++di)
      for (int dj = -3; dj <= 3; ++dj) {
        if (i + di < 0 || i + di >= f.size_u || j + dj < 0 || j + dj >= f.size_v) continue;
        const std::size_t slot = base + (di + 3) * 7 + dj + 3;
        const int col = (i + di) * f.size_v + j + dj;
        rhs.row(row) -= mu * a.value[slot] * f.control_points[col].transpose();
        const double v = btb.value[slot] + mu * a.value[slot];
        if (local[col] >= 0 && v != 0) entries.emplace_back(row, local[col], v);
      }
  }
  Sparse m(free, free);
  m.setFromTriplets(entries.begin(), entries.end());
  const Eigen::MatrixXd g = spline_detail::solve_spd(m, rhs);
  for (int row = 0; row < free; ++row) f.control_points[global[row]] += g.row(row).transpose();
}

//! G_k alone, padded by 3 zero control points on each side (its domain is its support).
OverlayPatch make_patch(const Rect& r, const BSplineSurface& before, const BSplineSurface& after) {
  OverlayPatch patch{r.u0, r.v0, r.u1 - r.u0, r.v1 - r.v0, {}};
  const double hu = after.knots_u[1] - after.knots_u[0];
  const double hv = after.knots_v[1] - after.knots_v[0];
  // knot t_j = u_min + (j - 3) h; the padded patch's domain [t_u0, t_{u1+3}] is the support
  patch.surface = make_uniform_bspline(patch.size_u + 6, patch.size_v + 6,
                                       after.u_min() + (r.u0 - 3) * hu, after.u_min() + r.u1 * hu,
                                       after.v_min() + (r.v0 - 3) * hv, after.v_min() + r.v1 * hv);
  for (int i = r.u0; i < r.u1; ++i)
    for (int j = r.v0; j < r.v1; ++j) {
      const int g = i * after.size_v + j;
      patch.surface.control_points[static_cast<std::size_t>(i - r.u0 + 3) * patch.surface.size_v +
                                   (j - r.v0 + 3)] =
          after.control_points[g] - before.control_points[g];
    }
  return patch;
}

//! mu*_l / mu*_0 (Floater's ||B^T B||_F / ||A||_F on this level over the base's): the level's
//! weight keeps the balance of data and smoothness that the base's mu had on its lattice (the same
//! mu would hold the finer overlays as stiff as the coarse lattice and undo the refinement).
double relative_weight(const StencilMatrix& btb, const StencilMatrix& a, double base_mu_star) {
  const double norm_a = spline_detail::frobenius_norm(a);
  if (!(norm_a > 0) || !(base_mu_star > 0)) return 1.0;
  return spline_detail::frobenius_norm(btb) / norm_a / base_mu_star;
}

double bbox_diagonal(std::span<const Vec3> points) {
  Vec3 lo = points[0], hi = points[0];
  for (const Vec3& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double d = (hi - lo).norm();
  return d > 0 ? d : 1.0;
}

void compare_with_global(std::span<const Vec3> points, std::span<const Vec2> params,
                         const HierarchicalFitOptions& o, HierarchicalFit& result) {
  FitOptions g = o.base;
  g.norm = FitNorm::l2;
  g.size_u = result.surface.size_u;
  g.size_v = result.surface.size_v;
  g.smoothing = result.levels.back().mu;
  g.tolerance.reset();
  g.corrections = 0;
  g.progress = {};
  const auto start = std::chrono::steady_clock::now();
  try {
    const FitResult fit = fit_surface(points, params, g);
    result.global = GlobalComparison{g.size_u, g.size_v, fit.errors, seconds_since(start)};
  } catch (const SolverError& e) {
    result.warnings.push_back(std::string("the globally refined comparison fit failed: ") +
                              e.what());
  }
}

}  // namespace

HierarchicalFit fit_hierarchical(std::span<const Vec3> points, std::span<const Vec2> parameters,
                                 const HierarchicalFitOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  check_options(options);
  HierarchicalFit result;
  FitOptions base = options.base;
  base.tolerance.reset();   // the tolerance flags overlays; level 0 takes the automatic mu
  base.norm = FitNorm::l2;  // least squares on every level (the automatic norm means l2 here)
  result.base = fit_surface(points, parameters, base);
  std::erase_if(result.base.warnings,
                [](const std::string& w) { return w.rfind("the tolerance", 0) == 0; });
  result.warnings = result.base.warnings;
  const std::span<const Vec2> params = result.base.parameters;
  const double diagonal = bbox_diagonal(points);
  const double mu = result.base.mu, mu_star = result.base.mu_star;

  BSplineSurface f = result.base.surface;
  std::vector<double> errors = point_errors(f, points, params);
  HierarchyLevel level0;
  level0.grid_u = f.size_u;
  level0.grid_v = f.size_v;
  level0.control_points = f.size_u * f.size_v;
  level0.errors = summarize(errors, diagonal);
  level0.seconds = result.base.seconds;
  level0.mu = mu;
  result.levels.push_back(level0);
  result.control_points = level0.control_points;

  const std::optional<double> tolerance = options.base.tolerance;
  for (int l = 1; l <= options.levels; ++l) {
    if (tolerance && result.levels.back().errors.max <= *tolerance) break;
    const auto level_start = std::chrono::steady_clock::now();
    const BSplineSurface before = refine_uniform(f);
    f = before;
    HierarchyLevel level;
    level.grid_u = f.size_u;
    level.grid_v = f.size_v;
    level.threshold = tolerance ? *tolerance : 0.5 * result.levels.back().errors.max;
    const Collocation b = spline_detail::collocation(f, params);
    const std::vector<Rect> rects =
        patch_rectangles(f, b, errors, level.threshold, level.flagged_points);
    if (rects.empty()) break;
    const StencilMatrix a = spline_detail::smoothness_matrix(f, options.base.functional);
    const StencilMatrix btb = spline_detail::normal_matrix(f, b, {});
    level.mu = mu * relative_weight(btb, a, mu_star);
    fit_overlay(f, b, points, btb, a, level.mu, rects);
    for (const Rect& r : rects) {
      level.patches.push_back(make_patch(r, before, f));
      level.control_points += (r.u1 - r.u0) * (r.v1 - r.v0);
    }
    errors = point_errors(f, points, params);
    level.errors = summarize(errors, diagonal);
    level.seconds = seconds_since(level_start);
    result.control_points += level.control_points;
    result.levels.push_back(std::move(level));
    if (options.base.progress)
      options.base.progress("hierarchical", static_cast<double>(l) / options.levels);
  }
  result.surface = std::move(f);
  result.errors = result.levels.back().errors;
  result.seconds = seconds_since(start);
  if (tolerance) {
    result.tolerance_met = result.errors.max <= *tolerance;
    if (!result.tolerance_met)
      result.warnings.push_back("the tolerance " + std::to_string(*tolerance) +
                                " is not met after " + std::to_string(result.levels.size() - 1) +
                                " levels (max error " + std::to_string(result.errors.max) +
                                "); use more --hierarchical levels or a larger --grid");
  }
  if (options.compare_global) compare_with_global(points, params, options, result);
  return result;
}

}  // namespace mercator
