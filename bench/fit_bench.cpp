// Indirect approximation (thesis 4.4) and CAD export, next to OpenCASCADE in the same run:
// Franke's function (4.10) sampled on (m+1) x (m+1) grids of [0,1]^2, interpolated at the knots
// by interpolate_grid and by GeomAPI_PointsToBSplineSurface::Interpolate (height-field form, the
// same grid), errors |F - f| on a 401 x 401 grid of points between the samples; then write_step /
// write_iges of the 129 x 129 interpolant (untrimmed and trimmed to a disc), read back with
// OpenCASCADE and compared. Times are medians of in-process repetitions inside one forked child
// per row (its peak memory). The STEP/IGES files stay in OUT for bench/fit_check.tcl (DRAW).
// Scattered data: Franke at 400 / 1000 / 1e4 / 1e5 seeded random points (--param xy),
// fit_surface's default (--norm auto), l2 (mu = 0 and automatic), Chebyshev and IRLS fits next
// to scipy's FITPACK (bench/fit_peers.py: LSQBivariateSpline on the same knots,
// SmoothBivariateSpline) on the same points, and the default again on SmoothBivariateSpline's
// own grid size (equal control points).
// Meshes: lion-head and nefertiti with the CLI's default parameters (shape-preserving, equalized),
// default / l2 auto / linf / irls next to FITPACK per coordinate on the same (u, v), and the
// default at SmoothBivariateSpline's mean coefficient count.
// Then OpenCASCADE's interpolation of the meshes' quad remesh at equal control points against our
// automatic fit, both by the distance of the vertices to the surface.
// Usage: bench_fit [out-dir=bench-out] [repetitions=21] [peers=bench/fit_peers.py]
//                  [meshes=../shared/data/meshes]
//                  [occt-only: that last table alone | meshes-only: the two mesh tables]
#include "bench_util.hpp"

#include "spline/detail/cad_export_occt.hpp"
#include "spline/detail/cad_export_readback.hpp"

#include <mercator/io/mesh_io.hpp>
#include <mercator/param/linear.hpp>
#include <mercator/remesh/quad.hpp>
#include <mercator/spline/bspline.hpp>
#include <mercator/spline/cad_export.hpp>
#include <mercator/spline/fit.hpp>
#include <mercator/spline/indirect.hpp>
#include <mercator/spline/surface_output.hpp>

#include <GeomAPI_PointsToBSplineSurface.hxx>
#include <GeomAPI_ProjectPointOnSurf.hxx>
#include <Geom_BSplineSurface.hxx>
#include <TColStd_Array2OfReal.hxx>
#include <TColgp_Array2OfPnt.hxx>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace mercator;

namespace {

//! Franke's function, thesis eq. 4.10.
double franke(double x, double y) {
  const double a = 9 * x, b = 9 * y;
  return 0.75 * std::exp(-((a - 2) * (a - 2) + (b - 2) * (b - 2)) / 4) +
         0.75 * std::exp(-(a + 1) * (a + 1) / 49 - (b + 1) / 10) +
         0.5 * std::exp(-((a - 7) * (a - 7) + (b - 3) * (b - 3)) / 4) -
         0.2 * std::exp(-(a - 4) * (a - 4) - (b - 7) * (b - 7));
}

std::vector<Vec3> franke_grid(int m) {
  std::vector<Vec3> grid;
  grid.reserve(static_cast<std::size_t>(m + 1) * (m + 1));
  for (int r = 0; r <= m; ++r)
    for (int s = 0; s <= m; ++s) {
      const double x = static_cast<double>(r) / m, y = static_cast<double>(s) / m;
      grid.emplace_back(x, y, franke(x, y));
    }
  return grid;
}

struct Errors {
  double max = 0.0, rms = 0.0;
};

//! |surface(x, y) - (x, y, f(x, y))| over a 401 x 401 grid of [0,1]^2; `at` maps (x, y) to the
//! surface point of that (x, y).
template <class At>
Errors errors_against_franke(At&& at) {
  const int k = 400;
  Errors e;
  double sum = 0.0;
  for (int a = 0; a <= k; ++a)
    for (int b = 0; b <= k; ++b) {
      const double x = static_cast<double>(a) / k, y = static_cast<double>(b) / k;
      const double d = (at(x, y) - Vec3(x, y, franke(x, y))).norm();
      e.max = std::max(e.max, d);
      sum += d * d;
    }
  e.rms = std::sqrt(sum / ((k + 1.0) * (k + 1.0)));
  return e;
}

template <class Work>
double median_seconds(int repetitions, Work&& work) {
  std::vector<double> t;
  for (int i = 0; i < repetitions; ++i) {
    const auto start = std::chrono::steady_clock::now();
    work();
    t.push_back(bench::seconds_since(start));
  }
  return bench::median(t);
}

Handle(Geom_BSplineSurface) occt_interpolate(int m, const std::vector<Vec3>& grid) {
  TColStd_Array2OfReal z(1, m + 1, 1, m + 1);
  for (int r = 0; r <= m; ++r)
    for (int s = 0; s <= m; ++s) z.SetValue(r + 1, s + 1, grid[r * (m + 1) + s].z());
  GeomAPI_PointsToBSplineSurface api;
  api.Interpolate(z, 0.0, 1.0 / m, 0.0, 1.0 / m);
  return api.Surface();
}

void indirect_rows(int repetitions) {
  std::printf(
      "| grid points | method | control points | median time (ms) | peak RSS (MB) | "
      "max error | RMS error |\n|---|---|---|---|---|---|---|\n");
  for (const int m : {32, 64, 128}) {
    const auto grid = franke_grid(m);
    const auto ours = bench::run_values_in_child(4, [&] {
      const double t = median_seconds(repetitions, [&] { (void)interpolate_grid(m, m, grid); });
      const auto s = interpolate_grid(m, m, grid);
      const Errors e = errors_against_franke([&](double x, double y) {
        return evaluate(s, x * m, y * m);  // F(u, v) = (u/m, v/m, .) by linear precision
      });
      return std::vector<double>{t, e.max, e.rms, double(s.size_u * s.size_v)};
    });
    std::printf("| %d x %d | mercator interpolate_grid | %.0f | %.3f | %.1f | %.3g | %.3g |\n",
                m + 1, m + 1, ours.values[3], 1e3 * ours.values[0], ours.peak_rss_mb,
                ours.values[1], ours.values[2]);
    const auto occt = bench::run_values_in_child(4, [&] {
      const double t = median_seconds(repetitions, [&] { (void)occt_interpolate(m, grid); });
      const auto s = occt_interpolate(m, grid);
      const Errors e = errors_against_franke([&](double x, double y) {
        const gp_Pnt p = s->Value(x, y);
        return Vec3(p.X(), p.Y(), p.Z());
      });
      return std::vector<double>{t, e.max, e.rms, double(s->NbUPoles() * s->NbVPoles())};
    });
    std::printf(
        "| %d x %d | OpenCASCADE PointsToBSplineSurface::Interpolate | %.0f | %.3f | "
        "%.1f | %.3g | %.3g |\n",
        m + 1, m + 1, occt.values[3], 1e3 * occt.values[0], occt.peak_rss_mb, occt.values[1],
        occt.values[2]);
  }
}

std::vector<Vec2> disc_loop(const BSplineSurface& s, int sides) {
  const Vec2 centre(0.5 * (s.u_min() + s.u_max()), 0.5 * (s.v_min() + s.v_max()));
  const double radius = 0.45 * (s.u_max() - s.u_min());
  std::vector<Vec2> loop;
  for (int k = 0; k < sides; ++k) {
    const double angle = 2.0 * std::numbers::pi * k / sides;
    loop.push_back(centre + radius * Vec2(std::cos(angle), std::sin(angle)));
  }
  return loop;
}

void export_rows(const fs::path& out, int repetitions) {
  const int m = 128;
  const auto surface = interpolate_grid(m, m, franke_grid(m));
  const auto loop = disc_loop(surface, 256);
  std::printf(
      "\n| 131 x 131 surface | median time (ms) | file size (kB) | OCCT read-back: faces, "
      "valid, max deviation |\n|---|---|---|---|\n");
  struct Case {
    const char* name;
    const char* file;
    bool step;
    bool trimmed;
  };
  for (const Case c : {Case{"write_step", "franke.step", true, false},
                       Case{"write_iges", "franke.igs", false, false},
                       Case{"write_step, trimmed (256-gon)", "franke_trimmed.step", true, true},
                       Case{"write_iges, trimmed (256-gon)", "franke_trimmed.igs", false, true}}) {
    const fs::path file = out / c.file;
    const CadExportOptions options{c.trimmed ? loop : std::vector<Vec2>{}};
    const auto r = bench::run_values_in_child(1, [&] {
      return std::vector<double>{median_seconds(std::max(1, repetitions / 4), [&] {
        c.step ? write_step(file, surface, options) : write_iges(file, surface, options);
      })};
    });
    std::vector<Vec2> uv;
    for (int a = 0; a <= 50; ++a)
      for (int b = 0; b <= 50; ++b) uv.emplace_back(m * a / 50.0, m * b / 50.0);
    const auto back = spline_detail::read_cad_back(file, uv);
    double deviation = 0.0;
    for (std::size_t k = 0; k < uv.size(); ++k)
      deviation =
          std::max(deviation, (back.points[k] - evaluate(surface, uv[k].x(), uv[k].y())).norm());
    std::printf("| %s | %.1f | %.0f | %d, %s, %.2g |\n", c.name, 1e3 * r.values[0],
                static_cast<double>(fs::file_size(file)) / 1024.0, back.faces,
                back.valid ? "valid" : "INVALID", deviation);
  }
}

//! n seeded uniform random points of [0,1]^2 with their Franke values.
std::vector<Vec3> franke_scattered(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Vec3> points;
  for (int k = 0; k < n; ++k) {
    const double x = unit(rng), y = unit(rng);
    points.emplace_back(x, y, franke(x, y));
  }
  return points;
}

//! max and RMS of |F(p_i).z - z_i| (x and y are reproduced: they are linear in (u, v)).
Errors height_errors(const BSplineSurface& s, const std::vector<Vec3>& points) {
  Errors e;
  double sum = 0.0;
  for (const Vec3& p : points) {
    const double d = std::abs(evaluate(s, p.x(), p.y()).z() - p.z());
    e.max = std::max(e.max, d);
    sum += d * d;
  }
  e.rms = std::sqrt(sum / static_cast<double>(points.size()));
  return e;
}

//! One fit_surface method of a table.
struct Method {
  const char* name;
  FitNorm norm;
  std::optional<double> mu;
  int simplex_max_unknowns = FitOptions{}.chebyshev_simplex_max_unknowns;
  int irls_iterations = FitOptions{}.irls_iterations;
};

//! The fit in a forked child: {median wall s, max error, RMS error, CPU s}, peak memory. With
//! `heights` the errors are |F(p_i).z - z_i| (function fitting), else |F(p_i) - P_i|.
bench::ChildResult fit_in_child(const std::vector<Vec3>& points, const std::vector<Vec2>& uv,
                                int size_u, int size_v, const Method& method, int runs,
                                bool heights) {
  FitOptions options;
  options.size_u = size_u;
  options.size_v = size_v;
  options.norm = method.norm;
  options.smoothing = method.mu;
  options.chebyshev_simplex_max_unknowns = method.simplex_max_unknowns;
  options.irls_iterations = method.irls_iterations;
  return bench::run_values_in_child(4, [&] {
    FitResult fit;
    const std::clock_t cpu = std::clock();
    const double t = median_seconds(runs, [&] { fit = fit_surface(points, uv, options); });
    const double cpu_s = static_cast<double>(std::clock() - cpu) / CLOCKS_PER_SEC / runs;
    const Errors e =
        heights ? height_errors(fit.surface, points) : Errors{fit.errors.max, fit.errors.rms};
    return std::vector<double>{t, e.max, e.rms, cpu_s};
  });
}

//! The command line of bench/fit_peers.py on `file`: our grid size, our L2 fit's RMS (all 17
//! digits: the peers' smoothing targets it), the repetitions and an optional label.
std::string peers_command(const std::string& peers, const fs::path& file, int size, double rms,
                          int runs, const std::string& label = "") {
  char value[32];
  std::snprintf(value, sizeof value, "%.17g", rms);
  std::string command = "/usr/bin/python3 " + peers + " " + file.string() + " " +
                        std::to_string(size) + " " + value + " " + std::to_string(runs);
  return label.empty() ? command : command + " " + label;
}

//! Runs bench/fit_peers.py, prints its table rows and returns the grid it names for our fit at
//! SmoothBivariateSpline's coefficient count (its `# equal-count M N` line), if any.
std::optional<std::pair<int, int>> run_peers(const std::string& command) {
  std::FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return std::nullopt;
  std::optional<std::pair<int, int>> grid;
  char line[4096];
  while (std::fgets(line, sizeof line, pipe)) {
    int m = 0, n = 0;
    if (std::sscanf(line, "# equal-count %d %d", &m, &n) == 2)
      grid = {m, n};
    else
      std::fputs(line, stdout);
  }
  if (pclose(pipe) != 0) return std::nullopt;
  std::fflush(stdout);
  return grid;
}

constexpr const char* kDefault = "mercator default (--norm auto, --smoothing auto)";

//! mercator's fits of Franke samples with --param xy, then the FITPACK peers on the same file,
//! then our default fit on the M x N grid of SmoothBivariateSpline's own knots (equal counts).
void scattered_rows(const fs::path& out, const std::string& peers, int repetitions) {
  std::printf(
      "\n| points | grid | method | control points | median time (ms) | peak RSS (MB) | "
      "max error | RMS error |\n|---|---|---|---|---|---|---|---|\n");
  struct Case {
    int points, size;
  };
  for (const Case c :
       {Case{400, 6}, Case{400, 10}, Case{1000, 10}, Case{10000, 30}, Case{100000, 30}}) {
    const auto points = franke_scattered(c.points, 4);
    std::vector<Vec2> uv;
    for (const Vec3& p : points) uv.emplace_back(p.x(), p.y());
    const int runs =
        c.points >= 10000 ? std::max(1, repetitions / 7) : std::max(1, repetitions / 4);
    const auto print = [&](int m, int n, const char* name, const bench::ChildResult& r) {
      std::printf("| %d | %d x %d | %s | %d | %.1f (%.1f CPU) | %.1f | %.10g | %.4g |\n", c.points,
                  m, n, name, m * n, 1e3 * r.values[0], 1e3 * r.values[3], r.peak_rss_mb,
                  r.values[1], r.values[2]);
    };
    double l2_auto_rms = 0.0;
    for (const Method method :
         {Method{kDefault, FitNorm::automatic, {}}, Method{"mercator l2, mu = 0", FitNorm::l2, 0.0},
          Method{"mercator l2, --smoothing auto", FitNorm::l2, {}},
          Method{"mercator linf (Chebyshev LP)", FitNorm::linf, {}},
          Method{"mercator linf, Clp simplex (exact optimum)", FitNorm::linf, {}, 1 << 30},
          Method{"mercator irls:4",
                 FitNorm::irls,
                 {},
                 FitOptions{}.chebyshev_simplex_max_unknowns,
                 4}}) {
      // the exact simplex is the default up to 144 control points; above, a reference at 1e4
      const bool reference =
          method.simplex_max_unknowns > FitOptions{}.chebyshev_simplex_max_unknowns;
      if (reference && (c.size * c.size <= 144 || c.points > 10000)) continue;
      const auto r = fit_in_child(points, uv, c.size, c.size, method, reference ? 1 : runs, true);
      if (method.norm == FitNorm::l2 && !method.mu) l2_auto_rms = r.values[2];
      print(c.size, c.size, method.name, r);
    }
    std::fflush(stdout);
    const fs::path file = out / ("franke_" + std::to_string(c.points) + ".txt");
    {
      std::ofstream text(file);
      text.precision(17);
      for (const Vec3& p : points) text << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
    }
    const std::string command = peers_command(peers, file, c.size, l2_auto_rms, runs);
    const auto grid = run_peers(command);
    if (!grid) {
      std::printf("| %d | %d x %d | scipy peers failed (%s) | | | | | |\n", c.points, c.size,
                  c.size, command.c_str());
      continue;
    }
    const auto [m, n] = *grid;
    print(m, n, "mercator default at SmoothBivariateSpline's grid",
          fit_in_child(points, uv, m, n, Method{kDefault, FitNorm::automatic, {}}, runs, true));
  }
}

//! lion-head and nefertiti through the CLI's default parameters (shape-preserving, equalized):
//! fit_surface next to scipy's FITPACK per coordinate on the same (u, v) (bench/fit_peers.py
//! with x y z u v), errors |F(u_i, v_i) - P_i| at the vertices; then our default fit on the
//! nearest grid at most SmoothBivariateSpline's mean coefficient count per coordinate.
void mesh_rows(const fs::path& out, const fs::path& meshes, const std::string& peers,
               int repetitions) {
  std::printf(
      "\n| mesh | grid | method | control points | median time (ms) | peak RSS (MB) | "
      "max error | RMS error |\n|---|---|---|---|---|---|---|---|\n");
  struct Case {
    const char* mesh;
    int size;
  };
  for (const Case c : {Case{"lion-head.off", 8}, Case{"lion-head.off", 30},
                       Case{"nefertiti.off", 8}, Case{"nefertiti.off", 12}}) {
    const ReadMeshResult read = read_mesh(meshes / c.mesh);
    const std::vector<Vec2> uv = equalize_parameters(parameterize_linear(read.mesh, {}).uv);
    std::vector<Vec3> points;
    for (Vertex v : read.mesh.vertices()) {
      const Point3& q = read.mesh.point(v);
      points.emplace_back(q.x(), q.y(), q.z());
    }
    const int runs = std::max(1, repetitions / 4);
    const auto print = [&](int m, int n, const char* name, const bench::ChildResult& r) {
      std::printf("| %s | %d x %d | %s | %d | %.1f (%.1f CPU) | %.1f | %.4g | %.4g |\n", c.mesh, m,
                  n, name, m * n, 1e3 * r.values[0], 1e3 * r.values[3], r.peak_rss_mb, r.values[1],
                  r.values[2]);
    };
    double l2_auto_rms = 0.0;
    for (const Method method : {Method{kDefault, FitNorm::automatic, {}},
                                Method{"mercator l2, --smoothing auto", FitNorm::l2, {}},
                                Method{"mercator linf (Chebyshev LP)", FitNorm::linf, {}},
                                Method{"mercator irls:4",
                                       FitNorm::irls,
                                       {},
                                       FitOptions{}.chebyshev_simplex_max_unknowns,
                                       4}}) {
      const auto r = fit_in_child(points, uv, c.size, c.size, method, runs, false);
      if (method.norm == FitNorm::l2) l2_auto_rms = r.values[2];
      print(c.size, c.size, method.name, r);
    }
    std::fflush(stdout);
    const fs::path file = out / (std::string(c.mesh) + ".xyzuv");
    {
      std::ofstream text(file);
      text.precision(17);
      for (std::size_t i = 0; i < points.size(); ++i)
        text << points[i].x() << ' ' << points[i].y() << ' ' << points[i].z() << ' ' << uv[i].x()
             << ' ' << uv[i].y() << '\n';
    }
    const std::string command = peers_command(peers, file, c.size, l2_auto_rms, runs, c.mesh);
    const auto grid = run_peers(command);
    if (!grid) {
      std::printf("| %s | %d x %d | scipy peers failed (%s) | | | | | |\n", c.mesh, c.size, c.size,
                  command.c_str());
      continue;
    }
    const auto [m, n] = *grid;
    print(m, n, "mercator default at SmoothBivariateSpline's mean count",
          fit_in_child(points, uv, m, n, Method{kDefault, FitNorm::automatic, {}}, runs, false));
  }
}

//! max and RMS distance of the points to the surface (OCCT's projection onto it).
Errors surface_distances(const Handle(Geom_Surface) & s, const std::vector<Vec3>& points) {
  Errors e;
  double sum = 0.0;
  GeomAPI_ProjectPointOnSurf projector;
  for (const Vec3& p : points) {
    projector.Init(gp_Pnt(p.x(), p.y(), p.z()), s);
    const double d = projector.NbPoints() > 0 ? projector.LowerDistance() : INFINITY;
    e.max = std::max(e.max, d);
    sum += d * d;
  }
  e.rms = std::sqrt(sum / static_cast<double>(points.size()));
  return e;
}

//! OpenCASCADE GeomAPI_PointsToBSplineSurface::Interpolate on the M x N vertices of the quad
//! remesh (thesis 3.3, (M-3) x (N-3) quads: M x N poles, our control-point count) against our
//! automatic fit, both measured as the distance of every mesh vertex to the surface.
void occt_mesh_rows(const fs::path& meshes) {
  std::printf(
      "\n| mesh | grid | method | control points | time (ms) | max distance | RMS distance "
      "|\n|---|---|---|---|---|---|---|\n");
  for (const auto& [mesh, size] : {std::pair{"lion-head.off", 8}, std::pair{"lion-head.off", 30},
                                   std::pair{"nefertiti.off", 8}, std::pair{"nefertiti.off", 12}}) {
    const ReadMeshResult read = read_mesh(meshes / mesh);
    std::vector<Vec3> points;
    for (Vertex v : read.mesh.vertices()) {
      const Point3& q = read.mesh.point(v);
      points.emplace_back(q.x(), q.y(), q.z());
    }
    auto start = std::chrono::steady_clock::now();
    FitOptions options;
    options.size_u = options.size_v = size;
    const FitResult fit =
        fit_surface(points, equalize_parameters(parameterize_linear(read.mesh, {}).uv), options);
    const double ours_s = bench::seconds_since(start);
    const Errors ours = surface_distances(spline_detail::to_occt_surface(fit.surface), points);
    std::printf("| %s | %d x %d | %s | %d | %.1f | %.4g | %.4g |\n", mesh, size, size, kDefault,
                size * size, 1e3 * ours_s, ours.max, ours.rms);
    start = std::chrono::steady_clock::now();
    QuadRemeshOptions qo;
    qo.base_u = qo.base_v = size - 3;  // C2 interpolation of p points has p + 2 poles
    qo.levels = 0;
    const QuadRemesh quad = remesh_quad(read.mesh, qo);
    TColgp_Array2OfPnt grid(1, quad.m + 1, 1, quad.n + 1);
    for (int r = 0; r <= quad.m; ++r)
      for (int c = 0; c <= quad.n; ++c) {
        const Vec3& p = quad.points[r * (quad.n + 1) + c];
        grid.SetValue(r + 1, c + 1, gp_Pnt(p.x(), p.y(), p.z()));
      }
    GeomAPI_PointsToBSplineSurface api;
    api.Interpolate(grid);
    const double occt_s = bench::seconds_since(start);
    const Handle(Geom_BSplineSurface) occt = api.Surface();
    const Errors e = surface_distances(occt, points);
    std::printf(
        "| %s | %d x %d | OpenCASCADE PointsToBSplineSurface::Interpolate on the quad remesh | "
        "%d | %.1f | %.4g | %.4g |\n",
        mesh, size, size, occt->NbUPoles() * occt->NbVPoles(), 1e3 * occt_s, e.max, e.rms);
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path out = argc > 1 ? argv[1] : "bench-out";
  const int repetitions = argc > 2 ? std::atoi(argv[2]) : 21;
  const std::string peers = argc > 3 ? argv[3] : "bench/fit_peers.py";
  fs::create_directories(out);
  const fs::path meshes = argc > 4 ? argv[4] : "../shared/data/meshes";
  if (argc > 5 && std::string(argv[5]) == "occt-only") {  // the last table alone
    occt_mesh_rows(meshes);
    return 0;
  }
  if (argc > 5 && std::string(argv[5]) == "meshes-only") {  // the mesh tables alone
    mesh_rows(out, meshes, peers, repetitions);
    occt_mesh_rows(meshes);
    return 0;
  }
  std::printf("Machine: %s\n\n", bench::machine_description().c_str());
  indirect_rows(repetitions);
  export_rows(out, repetitions);
  scattered_rows(out, peers, repetitions);
  mesh_rows(out, meshes, peers, repetitions);
  occt_mesh_rows(meshes);
  return 0;
}
