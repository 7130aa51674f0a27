// Linear parameterizations, mercator vs CGAL 5.5 Surface_mesh_parameterization, same meshes, same
// run: uniform (Barycentric_mapping), harmonic (Discrete_conformal_map), mean value
// (Mean_value_coordinates), all with the arc-length circle boundary. In-process times (file I/O
// excluded), medians, peak memory per run (forked child), and E_M of both results. Each child
// reads its mesh itself (before its clock starts): a parent holding the meshes would hand every
// child its pages copy-on-write, which slowed the 33k-vertex runs by a third (0.16-0.22 s against
// 0.27-0.29 s for harmonic with the 534k-vertex mesh resident in the parent) and counted the
// parent's memory in each child's peak.
// Usage: bench_param [data-dir] [out-dir] [max-level]
#include "bench_util.hpp"

#include <mercator/core/polygon_soup.hpp>
#include <mercator/core/topology.hpp>
#include <mercator/io/mesh_io.hpp>
#include <mercator/metrics/distortion.hpp>
#include <mercator/param/linear.hpp>
#include <mercator/remesh/subdivision.hpp>

#include <CGAL/Surface_mesh_parameterization/Barycentric_mapping_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Circular_border_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Discrete_conformal_map_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Mean_value_coordinates_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <iostream>

namespace fs = std::filesystem;
namespace SMP = CGAL::Surface_mesh_parameterization;
using namespace mercator;

namespace {

using Border = SMP::Circular_border_arc_length_parameterizer_3<SurfaceMesh>;

template <class Parameterizer>
std::pair<double, double> run_cgal(const fs::path& file) {
  SurfaceMesh mesh = read_mesh(file).mesh;
  auto uvmap = mesh.add_property_map<Vertex, Kernel::Point_2>("v:uv").first;
  const auto start = std::chrono::steady_clock::now();
  Halfedge border;  // a disc has one border: any border halfedge
  for (Halfedge h : mesh.halfedges())
    if (mesh.is_border(h)) {
      border = h;
      break;
    }
  const SMP::Error_code err = SMP::parameterize(mesh, Parameterizer(), border, uvmap);
  const double seconds = bench::seconds_since(start);
  if (err != SMP::OK) throw std::runtime_error("CGAL parameterize failed");
  std::vector<Vec2> uv(mesh.number_of_vertices());
  for (Vertex v : mesh.vertices()) uv[v.idx()] = {uvmap[v].x(), uvmap[v].y()};
  return {seconds, measure_distortion(mesh, uv).mips_energy};
}

std::pair<double, double> run_ours(const fs::path& file, Weights w) {
  const SurfaceMesh mesh = read_mesh(file).mesh;
  LinearParamOptions o;
  o.weights = w;
  o.boundary = BoundaryMap::circle;
  const auto start = std::chrono::steady_clock::now();
  const Parameterization p = parameterize_linear(mesh, o);
  const double seconds = bench::seconds_since(start);
  return {seconds, measure_distortion(mesh, p.uv).mips_energy};
}

//! The lion-head mesh Loop-subdivided `level` times: its file, written to `out` on first use
//! (by a child, so that this process never holds a mesh).
fs::path subdivided(const fs::path& data, const fs::path& out, int level) {
  if (level == 0) return data / "lion-head.off";
  const fs::path cached = out / ("lion-head-loop" + std::to_string(level) + ".off");
  if (!fs::exists(cached))
    (void)bench::run_values_in_child(0, [&] {
      SurfaceMesh m = read_mesh(data / "lion-head.off").mesh;
      (void)loop_subdivide(m, {.levels = level});
      write_mesh(cached, m);
      return std::vector<double>{};
    });
  return cached;
}

//! The disc of the `faces` faces of `file` with the least centroid x (on lion-head-loop2 one
//! component with one boundary loop: issue 3's size of 100k faces), written to `out` on first
//! use (by a child).
fs::path cut_disc(const fs::path& file, const fs::path& out, std::size_t faces) {
  const fs::path cached =
      out / (file.stem().string() + "-cut" + std::to_string(faces / 1000) + "k.off");
  if (!fs::exists(cached))
    (void)bench::run_values_in_child(0, [&] {
      const SurfaceMesh m = read_mesh(file).mesh;
      std::vector<std::pair<double, Face>> by_x;
      for (Face f : m.faces()) {
        double x = 0.0;
        for (Vertex v : vertices_around_face(m.halfedge(f), m)) x += m.point(v).x();
        by_x.emplace_back(x, f);
      }
      std::sort(by_x.begin(), by_x.end());
      PolygonSoup soup;
      for (Vertex v : m.vertices()) soup.points.push_back(m.point(v));
      for (std::size_t k = 0; k < std::min(faces, by_x.size()); ++k) {
        std::array<int, 3> t{};
        int c = 0;
        for (Vertex v : vertices_around_face(m.halfedge(by_x[k].second), m))
          t[static_cast<std::size_t>(c++)] = static_cast<int>(v.idx());
        soup.triangles.push_back(t);
      }
      const SurfaceMesh cut = build_mesh(std::move(soup), {.remove_isolated_vertices = true}).mesh;
      if (!is_disc(cut)) throw std::runtime_error(cached.string() + " is not a disc");
      write_mesh(cached, cut);
      return std::vector<double>{};
    });
  return cached;
}

std::size_t vertex_count(const fs::path& file) {
  return static_cast<std::size_t>(bench::run_values_in_child(1, [&] {
                                    return std::vector<double>{
                                        double(read_mesh(file).mesh.number_of_vertices())};
                                  }).values[0]);
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path data = argc > 1 ? fs::path(argv[1]) : fs::path("../shared/data/meshes");
  const fs::path out = argc > 2 ? fs::path(argv[2]) : fs::path("bench-out");
  const int max_level = argc > 3 ? std::atoi(argv[3]) : 3;
  fs::create_directories(out);
  struct Case {
    std::string name;
    fs::path file;
  };
  std::vector<Case> cases;
  cases.push_back({"nefertiti", data / "nefertiti.off"});
  for (int level = 0; level <= max_level; ++level) {
    const fs::path file = subdivided(data, out, level);
    if (level == 2)  // issue 3's 100k faces, between loop1 (67k) and loop2 (267k)
      cases.push_back({"lion-head loop2 cut", cut_disc(file, out, 101000)});
    cases.push_back({level == 0 ? "lion-head" : "lion-head loop" + std::to_string(level), file});
  }

  std::printf(
      "| mesh | vertices | method | mercator s | CGAL s | speed-up | mercator MB | CGAL MB "
      "| E_M mercator | E_M CGAL | rel. diff |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases) {
    const std::size_t vertices = vertex_count(c.file);
    const bool huge = vertices > 200000;
    const int ours_runs = huge ? 3 : 5, cgal_runs = huge ? 1 : 3;
    const std::pair<Weights, std::string> methods[] = {{Weights::uniform, "uniform"},
                                                       {Weights::harmonic, "harmonic"},
                                                       {Weights::mean_value, "mean-value"}};
    for (const auto& [w, name] : methods) {
      const bench::Sample ours = bench::median_of(ours_runs, [&] { return run_ours(c.file, w); });
      bench::Sample cgal;
      if (w == Weights::uniform)
        cgal = bench::median_of(cgal_runs, [&] {
          return run_cgal<SMP::Barycentric_mapping_parameterizer_3<SurfaceMesh, Border>>(c.file);
        });
      else if (w == Weights::harmonic)
        cgal = bench::median_of(cgal_runs, [&] {
          return run_cgal<SMP::Discrete_conformal_map_parameterizer_3<SurfaceMesh, Border>>(c.file);
        });
      else
        cgal = bench::median_of(cgal_runs, [&] {
          return run_cgal<SMP::Mean_value_coordinates_parameterizer_3<SurfaceMesh, Border>>(c.file);
        });
      std::printf("| %s | %zu | %s | %.4f | %.4f | %.1fx | %.0f | %.0f | %.8g | %.8g | %.1e |\n",
                  c.name.c_str(), vertices, name.c_str(), ours.seconds, cgal.seconds,
                  cgal.seconds / ours.seconds, ours.peak_rss_mb, cgal.peak_rss_mb, ours.value,
                  cgal.value, std::abs(ours.value - cgal.value) / cgal.value);
      std::fflush(stdout);
    }
  }
  std::printf("\nmedians of 5 (mercator) and 3 (CGAL) runs; 3 and 1 above 200k vertices; %s\n",
              bench::machine_description().c_str());
  return 0;
}
