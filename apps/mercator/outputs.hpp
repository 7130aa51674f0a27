// Outputs shared by the parameterizing subcommands: UV meshes with texture, layout pictures,
// convergence CSV + plot, metrics JSON, the terminal summary.
#pragma once

#include "cli_common.hpp"

#include <mercator/metrics/distortion.hpp>
#include <mercator/numerics/linear_solver.hpp>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace mercator::cli {

double seconds_since(std::chrono::steady_clock::time_point start);

//! Progress of an iterative solve from its residual: log-scale from 1 down to the tolerance.
double convergence_fraction(double residual, double tolerance);

//! The fix warn_if_not_bijective suggests by default.
inline constexpr const char* kConvexCombinationFix =
    "use a convex-combination method (shape-preserving, mean-value, chord) with a convex boundary "
    "(circle, square)";

//! The warning naming the flipped faces / boundary self-intersection when not bijective, and
//! `fix`; empty when bijective.
[[nodiscard]] std::string bijectivity_warning(const DistortionMetrics& metrics,
                                              const std::string& fix = kConvexCombinationFix);

//! Prints bijectivity_warning when there is one.
void warn_if_not_bijective(const DistortionMetrics& metrics,
                           const std::string& fix = kConvexCombinationFix);

//! One uniform scale and shift mapping the bounding box of some UVs into [0,1]^2 with the aspect
//! kept: the longer side spans [0, 1], the shorter one starts at 0. file uv = (uv - offset) *
//! scale.
struct UnitSquareFit {
  Vec2 offset = Vec2::Zero();
  double scale = 1.0;
  [[nodiscard]] std::vector<Vec2> apply(const std::vector<Vec2>& uv) const;
};
//! The fit of uv's bounding box (scale 1 when the box has no extent).
[[nodiscard]] UnitSquareFit fit_unit_square(const std::vector<Vec2>& uv);

//! The checkerboard texture beside an OBJ output: OUT-checker.png.
[[nodiscard]] std::filesystem::path checker_texture_path(const std::filesystem::path& obj);
//! Registers an OBJ output's OUT.mtl and OUT-checker.png with `files`, so they too are checked
//! before any work and written atomically with the OBJ.
void add_texture_companions(OutputSet& files, const std::filesystem::path& obj);

//! Writes the mesh with per-vertex UVs; for OBJ also OUT.mtl and a checkerboard OUT-checker.png
//! (unless texture is false). Write failures become ExitError{kIOFailure}.
void write_uv_mesh(const std::filesystem::path& path, const SurfaceMesh& mesh,
                   const std::vector<Vec2>& uv, bool texture);

//! The UV layout coloured by per-face MIPS energy, flipped faces in red.
void write_layout(const std::filesystem::path& path, const SurfaceMesh& mesh,
                  const std::vector<Vec2>& uv, const DistortionMetrics& metrics,
                  const std::string& title);

//! iteration,residual,error rows and a log-scale plot FILE.png next to FILE.csv.
void write_convergence(const std::filesystem::path& csv, const SolveStats& stats,
                       const std::string& solver);

//! sweep,energy rows and a plot FILE.png next to FILE.csv.
void write_energy_trace(const std::filesystem::path& csv, const std::vector<double>& energies,
                        const std::string& optimizer);

nlohmann::json solver_stats_json(const SolveStats& stats);
nlohmann::json metrics_json(const DistortionMetrics& metrics);

//! A few lines for the terminal: method, time, flips, energies.
void print_summary(const nlohmann::json& report);

}  // namespace mercator::cli
