//! \file fit.hpp
//! Fitting a uniform bicubic B-spline surface to scattered data {P_i, p_i} (thesis 4.3): least
//! squares with a smoothness functional (4.3.2, 4.3.3), the smoothing weight chosen automatically,
//! smooth interpolation by Lagrange multipliers, parameter correction (4.3.1), Chebyshev fits by
//! linear programming (4.3.5) and iteratively reweighted least squares (4.3.6).
#pragma once

#include <mercator/spline/bspline.hpp>

#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace mercator {

//! A quadratic smoothness functional J(F) (thesis 4.3.3), all terms integrated over the domain:
//!   a11 F_u^2 + a12 F_u.F_v + a22 F_v^2 + b11 F_uu^2 + b12 F_uv^2 + b22 F_vv^2
//!   + c30 F_uuu^2 + c21 F_uuv^2 + c12 F_uvv^2 + c03 F_vvv^2.
//! The default is the simplified thin-plate energy (4.8): b11 = 1, b12 = 2, b22 = 1.
struct SmoothingFunctional {
  double a11 = 0, a12 = 0, a22 = 0;           //!< first order
  double b11 = 1, b12 = 2, b22 = 1;           //!< second order
  double c30 = 0, c21 = 0, c12 = 0, c03 = 0;  //!< third order (thesis 4.3.3: alpha..delta)

  //! (4.8) F_uu^2 + 2 F_uv^2 + F_vv^2.
  [[nodiscard]] static SmoothingFunctional thin_plate() { return {}; }
  //! The general second-order functional of 4.3.3.
  [[nodiscard]] static SmoothingFunctional order2(double a11, double a12, double a22, double b11,
                                                  double b12, double b22);
  //! (4.8) plus alpha F_uuu^2 + beta F_uuv^2 + gamma F_uvv^2 + delta F_vvv^2 (thesis 4.3.3,
  //! Fig. 4.11.d-f uses 20, 5, 5, 500).
  [[nodiscard]] static SmoothingFunctional order3(double alpha, double beta, double gamma,
                                                  double delta);
};

//! How the approximation error is measured.
enum class FitNorm {
  //! The default: the least-squares fit at the smoothing weight mu (automatic or given), then
  //! Lawson's reweighting (4.3.6) of the same smoothed system for `irls_iterations` steps; the
  //! iterate of least max error, so never above the l2 fit's (iteration 0). FitResult says which
  //! (`norm_used`, `irls_kept`).
  automatic,
  l2,    //!< least squares (4.3)-(4.6)
  linf,  //!< Chebyshev: min max_i |F(p_i) - P_i| per coordinate, a sparse LP (4.3.5) solved on
         //!< a growing active set of points; with a smoothing weight the QP of 4.3.5
  irls,  //!< Lawson's iteratively reweighted least squares (4.3.6)
};

//! Progress of a fit: a stage name and a fraction in [0, 1].
using FitProgress = std::function<void(const std::string& stage, double fraction)>;

struct FitOptions {
  int size_u = 10;  //!< M: control points in u (>= 4); the domain is the parameters' bounding box
  int size_v = 10;  //!< N: control points in v (>= 4)
  SmoothingFunctional functional{};  //!< thin plate (4.8)
  //! The smoothing weight mu of (4.5); empty: automatic, mu* = ||B^T B||_F / ||A||_F (Floater),
  //! then divided by 10 until `tolerance` holds (thesis 4.3.2); without a tolerance, down to the
  //! least-squares plateau (or the first singular mu) and half decades around the best: the mu
  //! of least max error.
  //! linf: automatic means 0 (the Chebyshev LP); a given mu > 0 minimizes mu J(F) + E_inf(F),
  //! the smooth Chebyshev QP of 4.3.5.
  std::optional<double> smoothing{};
  //! Maximum error |F(p_i) - P_i| wanted, in data units; empty: none. 0 asks for smooth
  //! interpolation by Lagrange multipliers (4.2) with the functional.
  std::optional<double> tolerance{};
  FitNorm norm = FitNorm::automatic;
  //! K of --norm irls:K and of the automatic norm (thesis Table 4.6 uses 4; the automatic
  //! norm's max error after 16 steps against 8: Franke 10^4 points 30x30 7.00e-5 vs 7.25e-5,
  //! 10^5 points 32x33 5.76e-5 vs 5.82e-5, at 0.41 CPU s for 10^5 points 30x30).
  int irls_iterations = 16;
  //! A weight below this fraction of the largest weight is set to zero (thesis 4.3.6, tau); the
  //! weights are rescaled to mean 1 each iteration (the balance against mu J of the first fit).
  double irls_zero_threshold = 1e-10;
  //! The automatic norm's Lawson steps keep every weight at least this fraction of the largest
  //! (no zero weights): it damps Lawson's transients, where zeroed weights leave control points
  //! undetermined (Franke 400 points 11x9: max error 0.0166 after 8 steps against 0.0213 with
  //! the zero threshold, whose iterates jump to 0.105 before settling).
  double auto_weight_floor = 1e-2;
  //! linf without smoothing: up to this many control points the LP is solved exactly by Clp's
  //! simplex on a growing active set; above, by a primal-dual interior-point method (duality
  //! gap 1e-12 t, then the optimal vertex where its active rows determine one; within ~1e-6 of
  //! the optimum where the optimum is degenerate), far faster on large grids.
  int chebyshev_simplex_max_unknowns = 144;
  int corrections = 0;   //!< parameter correction rounds (4.3.1), each followed by a new fit
  int newton_steps = 5;  //!< Newton steps per point and correction round
  FitProgress progress{};
};

//! One smoothing weight tried by the automatic choice and the errors it gave.
struct SmoothingTrial {
  double mu = 0;
  double max_error = 0;
  double rms_error = 0;
};

//! One IRLS iteration (thesis Fig. 4.19): its max error and how many weights are zero.
struct IrlsIteration {
  double max_error = 0;
  double rms_error = 0;
  int zero_weights = 0;
};

//! Errors |F(p_i) - P_i| of a fit, absolute and relative to the data's bounding-box diagonal.
struct FitErrors {
  double max = 0, rms = 0;
  double max_relative = 0, rms_relative = 0;
};

//! How the Chebyshev LP / QP was solved (thesis 4.3.5), maxima over x, y, z. Simplex: active-set
//! rounds and the points whose constraints it needed; interior point: its iterations and the
//! points active at the optimum.
struct ChebyshevStats {
  int rounds = 0;
  int points_used = 0;
  bool interior_point = false;  //!< the LP was solved by the interior-point method
};

struct FitResult {
  BSplineSurface surface;
  std::vector<Vec2> parameters;  //!< the parameter values used last (corrected when asked)
  FitErrors errors;
  double mu_star = 0;                           //!< Floater's ||B^T B||_F / ||A||_F
  double mu = 0;                                //!< the smoothing weight of the returned surface
  std::vector<SmoothingTrial> smoothing_tried;  //!< every mu of the automatic choice, in order
  std::vector<IrlsIteration> irls;              //!< iteration 0 is the least-squares fit
  //! The norm the returned surface minimizes: l2 or linf as asked; irls, or l2 where no
  //! reweighting lowered the max error, for the automatic norm.
  FitNorm norm_used = FitNorm::l2;
  int irls_kept = 0;  //!< irls / automatic: the index in `irls` of the returned iterate
  std::vector<FitErrors> corrections;  //!< errors after each correction round's fit
  ChebyshevStats chebyshev;            //!< linf only
  bool interpolated = false;           //!< solved (4.2) (tolerance 0)
  bool tolerance_met = true;
  double seconds = 0;
  std::vector<std::string> warnings;
};

//! Fits F to the points P_i at parameters p_i (same length).
//! \throw InputError if the lengths differ, there are fewer than 16 points, a value is NaN/Inf,
//!        the parameters' bounding box is degenerate, a grid size is below 4, an option is out
//!        of range (negative smoothing, tolerance, corrections, irls iterations).
//! \throw SolverError if the normal equations are singular (pure least squares with too few
//!        points for the grid: use smoothing or a coarser grid), interpolation is impossible, or
//!        the LP solver fails.
[[nodiscard]] FitResult fit_surface(std::span<const Vec3> points, std::span<const Vec2> parameters,
                                    const FitOptions& options = {});

//! J(F) for a surface of the fit's space (the quadratic form c^T A c summed over x, y, z).
[[nodiscard]] double smoothness_energy(const BSplineSurface& surface,
                                       const SmoothingFunctional& functional);

//! The error of F at the points: |F(p_i) - P_i|.
[[nodiscard]] FitErrors fit_errors(const BSplineSurface& surface, std::span<const Vec3> points,
                                   std::span<const Vec2> parameters);

//! Per-axis equalization of parameter values: each u becomes the empirical distribution function
//! of the u values at u (equal values share one), likewise v; a monotone map of each axis onto
//! ]0, 1[ under which the points spread evenly over the columns and rows of knot spans. A mesh
//! whose boundary is short against its size crowds a fixed-boundary parameterization's middle,
//! where a uniform lattice has too few control points (lion-head, 30x30: max error 11% of the
//! diagonal with the shape-preserving parameters, 2.6% with them equalized).
//! \throw InputError if a value is NaN or infinite.
[[nodiscard]] std::vector<Vec2> equalize_parameters(std::span<const Vec2> parameters);

//! The closest point parameters by Newton steps on |F(p) - P|^2 from the given ones (thesis
//! 4.3.1), clamped to the domain; a step that does not reduce the distance is not taken.
[[nodiscard]] std::vector<Vec2> correct_parameters(const BSplineSurface& surface,
                                                   std::span<const Vec3> points,
                                                   std::span<const Vec2> parameters,
                                                   int newton_steps = 5);

}  // namespace mercator
