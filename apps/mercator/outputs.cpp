#include "outputs.hpp"

#include <mercator/core/atomic_file.hpp>
#include <mercator/error.hpp>
#include <mercator/io/mesh_io.hpp>
#include <mercator/render/plot.hpp>
#include <mercator/render/texture.hpp>
#include <mercator/render/uv_layout.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>

namespace mercator::cli {
namespace {

double finite_or_null(double x) {
  return std::isfinite(x) ? x : -1.0;
}

}  // namespace

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double convergence_fraction(double residual, double tolerance) {
  if (!(residual > 0.0) || !(tolerance > 0.0) || tolerance >= 1.0) return 0.0;
  return std::clamp(std::log(residual) / std::log(tolerance), 0.0, 1.0);
}

void warn_if_not_bijective(const DistortionMetrics& m, const std::string& fix) {
  if (const std::string w = bijectivity_warning(m, fix); !w.empty()) warn(w);
}

std::string bijectivity_warning(const DistortionMetrics& m, const std::string& fix) {
  if (m.bijective) return {};
  std::string what;
  if (m.flipped_triangles > 0) {
    what = std::to_string(m.flipped_triangles) + " flipped triangle(s) (faces";
    for (std::size_t i = 0; i < std::min<std::size_t>(m.flipped_faces.size(), 5); ++i)
      what += " " + std::to_string(m.flipped_faces[i]);
    what += m.flipped_faces.size() > 5 ? " ...)" : ")";
  }
  if (!m.boundary_simple)
    what += std::string(what.empty() ? "" : " and ") + "a self-intersecting boundary";
  return "the map is not bijective: " + what + "; " + fix;
}

std::vector<Vec2> UnitSquareFit::apply(const std::vector<Vec2>& uv) const {
  std::vector<Vec2> out;
  out.reserve(uv.size());
  for (const Vec2& p : uv) out.push_back((p - offset) * scale);
  return out;
}

UnitSquareFit fit_unit_square(const std::vector<Vec2>& uv) {
  UnitSquareFit fit;
  if (uv.empty()) return fit;
  Vec2 lo = uv[0], hi = uv[0];
  for (const Vec2& p : uv) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double extent = (hi - lo).maxCoeff();
  fit.offset = lo;
  fit.scale = extent > 0.0 ? 1.0 / extent : 1.0;
  return fit;
}

std::filesystem::path checker_texture_path(const std::filesystem::path& obj) {
  return obj.parent_path() / (obj.stem().string() + "-checker.png");
}

void add_texture_companions(OutputSet& files, const std::filesystem::path& obj) {
  files.add_companion(std::filesystem::path(obj).replace_extension(".mtl"),
                      "-o (its material file)");
  files.add_companion(checker_texture_path(obj), "-o (its checkerboard texture)");
}

void write_uv_mesh(const std::filesystem::path& path, const SurfaceMesh& mesh,
                   const std::vector<Vec2>& uv, bool texture) {
  WriteMeshOptions options;
  options.uv = &uv;
  const std::string ext = lower_extension(path);
  writing([&] {
    if (texture && ext == ".obj") {
      const std::filesystem::path image = checker_texture_path(path);
      write_checkerboard_texture(image);
      options.texture_image = image.filename().string();
    }
    write_mesh(path, mesh, options);
  });
}

void write_layout(const std::filesystem::path& path, const SurfaceMesh& mesh,
                  const std::vector<Vec2>& uv, const DistortionMetrics& metrics,
                  const std::string& title) {
  LayoutOptions options;
  options.path = path;
  options.per_face_values = metrics.per_face_mips;
  options.value_label = "MIPS energy per face (2 = isometric up to scale)";
  options.title = title;
  options.highlight_faces = metrics.flipped_faces;
  writing([&] { (void)draw_uv_layout(mesh, uv, options); });
}

namespace {

//! Writes the series as CSV columns (x, then each series' y; all share the first series' xs) and
//! plots them into FILE.png next to FILE.csv.
void write_series(const std::filesystem::path& csv, const std::string& header, PlotOptions plot) {
  writing([&] {
    write_file_atomically(csv, [&](std::ostream& out) {
      out << header << '\n';
      char value[32];
      const std::vector<double>& xs = plot.series.front().xs;
      for (std::size_t i = 0; i < xs.size(); ++i) {
        std::snprintf(value, sizeof value, "%.17g", xs[i]);
        out << value;
        for (const PlotSeries& series : plot.series) {
          std::snprintf(value, sizeof value, ",%.17g", series.ys[i]);
          out << value;
        }
        out << '\n';
      }
    });
    plot.path = std::filesystem::path(csv).replace_extension(".png");
    (void)plot_lines(plot);
  });
}

}  // namespace

void write_convergence(const std::filesystem::path& csv, const SolveStats& stats,
                       const std::string& solver) {
  PlotOptions plot;
  plot.title = "Convergence of " + solver + " (thesis Fig. 1.19-1.23)";
  plot.x_label = "iteration k";
  plot.y_label = "relative residual, normalized error e(k)/e(0)";
  plot.log_y = true;
  PlotSeries residual{"residual", {}, {}}, error{"error e(k)/e(0)", {}, {}};
  for (const ConvergenceSample& s : stats.trace) {
    residual.xs.push_back(s.iteration);
    residual.ys.push_back(s.residual);
    error.xs.push_back(s.iteration);
    error.ys.push_back(s.error);
  }
  plot.series = {residual, error};
  write_series(csv, "iteration,residual,error", std::move(plot));
}

void write_energy_trace(const std::filesystem::path& csv, const std::vector<double>& energies,
                        const std::string& optimizer) {
  PlotOptions plot;
  plot.title = "MIPS energy, " + optimizer + " optimizer (thesis 1.3)";
  plot.x_label = "sweep (finest level)";
  plot.y_label = "E_M";
  PlotSeries e{"E_M", {}, energies};
  for (std::size_t i = 0; i < energies.size(); ++i) e.xs.push_back(double(i));
  plot.series = {e};
  write_series(csv, "sweep,energy", std::move(plot));
}

nlohmann::json solver_stats_json(const SolveStats& s) {
  return {{"method", s.method},
          {"iterations", s.iterations},
          {"residual", s.residual},
          {"converged", s.converged}};
}

nlohmann::json metrics_json(const DistortionMetrics& m) {
  return {{"flipped_triangles", m.flipped_triangles},
          {"bijective", m.bijective},
          {"boundary_simple", m.boundary_simple},
          {"mips_energy", finite_or_null(m.mips_energy)},
          {"mips_energy_per_face", finite_or_null(m.mips_energy_per_face)},
          {"dirichlet_energy", finite_or_null(m.dirichlet_energy)},
          {"stretch_l2", finite_or_null(m.stretch_l2)},
          {"stretch_linf", finite_or_null(m.stretch_linf)},
          {"angle_distortion", finite_or_null(m.angle_distortion)},
          {"area_distortion", finite_or_null(m.area_distortion)}};
}

void print_summary(const nlohmann::json& r) {
  const auto& m = r["metrics"];
  std::printf("%s: %s weights, %s boundary, %s solver\n", r["output"].get<std::string>().c_str(),
              r["method"].get<std::string>().c_str(), r["boundary"].get<std::string>().c_str(),
              r["solver"].get<std::string>().c_str());
  std::printf("  %zu vertices, %zu faces in %.3f s (assembly %.3f, factorize %.3f, solve %.3f)\n",
              r["input"]["vertices"].get<std::size_t>(), r["input"]["faces"].get<std::size_t>(),
              r["seconds"]["total"].get<double>(), r["seconds"]["assembly"].get<double>(),
              r["seconds"]["factorize"].get<double>(), r["seconds"]["solve"].get<double>());
  std::printf("  bijective %s, flipped %zu, MIPS energy per face %.6g, stretch L2 %.6g\n",
              m["bijective"].get<bool>() ? "yes" : "no", m["flipped_triangles"].get<std::size_t>(),
              m["mips_energy_per_face"].get<double>(), m["stretch_l2"].get<double>());
}

}  // namespace mercator::cli
