// The atlas of thesis 1.4 end to end (simplification, surface paths, patch maps, packing), with
// peak memory, next to CGAL 5.5 on the step it has a counterpart for, in the same run:
// Surface_mesh_simplification::edge_collapse (Lindstrom-Turk) down to the same number of edges.
// (CGAL's Surface_mesh_shortest_path with this kernel did not finish one sequence tree on
// fandisk within minutes, so exact geodesics are not compared here.)
// Every measurement is a forked child (its own peak memory); the mesh is read once, I/O excluded.
// Usage: bench_atlas [data-dir] [repetitions=3] [meshes=fandisk.off,bunny00.off]
#include "bench_util.hpp"

#include <mercator/atlas/atlas.hpp>
#include <mercator/io/mesh_io.hpp>

#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <cmath>
#include <filesystem>
#include <sstream>

namespace fs = std::filesystem;
namespace SMS = CGAL::Surface_mesh_simplification;
using namespace mercator;

namespace {

struct Row {
  std::string mesh;
  std::size_t faces = 0;
  std::vector<double> mercator;  // simplify, paths, patch maps, packing, total, base faces,
                                 // refined faces, re-routes, flips, base edges
  double peak_mb = 0.0;
  double cgal_simplify = 0.0, cgal_simplify_mb = 0.0;
};

constexpr std::size_t kValues = 10;

std::vector<double> atlas_values(const SurfaceMesh& mesh) {
  const Atlas atlas = build_atlas(mesh);
  std::vector<double> v = {atlas.seconds_simplify,
                           atlas.seconds_paths,
                           atlas.seconds_patch_maps,
                           atlas.seconds_packing,
                           atlas.seconds_total,
                           static_cast<double>(atlas.base.faces.size()),
                           static_cast<double>(atlas.paths.refined.number_of_faces()),
                           static_cast<double>(atlas.paths.reroutes),
                           static_cast<double>(atlas.flipped_triangles)};
  v.push_back(static_cast<double>(atlas.paths.base_edges.size()));
  return v;
}

//! CGAL's edge collapse down to `edges` edges; returns {seconds, faces left}.
std::pair<double, double> cgal_simplify(const SurfaceMesh& input, std::size_t edges) {
  SurfaceMesh mesh = input;
  const auto start = std::chrono::steady_clock::now();
  SMS::Count_stop_predicate<SurfaceMesh> stop(edges);
  SMS::edge_collapse(mesh, stop);
  const double seconds = bench::seconds_since(start);
  return {seconds, static_cast<double>(mesh.number_of_faces())};
}

Row measure(const fs::path& file, int repetitions) {
  const ReadMeshResult in = read_mesh(file);
  Row row;
  row.mesh = file.filename().string();
  row.faces = in.mesh.number_of_faces();
  std::vector<std::vector<double>> runs;
  std::vector<double> peaks;
  for (int i = 0; i < repetitions; ++i) {
    const bench::ChildResult r =
        bench::run_values_in_child(kValues, [&] { return atlas_values(in.mesh); });
    runs.push_back(r.values);
    peaks.push_back(r.peak_rss_mb);
  }
  for (std::size_t k = 0; k < kValues; ++k) {
    std::vector<double> column;
    for (const auto& r : runs) column.push_back(r[k]);
    row.mercator.push_back(bench::median(column));
  }
  row.peak_mb = bench::median(peaks);
  const auto edges = static_cast<std::size_t>(row.mercator[9]);
  const bench::Sample s =
      bench::median_of(repetitions, [&] { return cgal_simplify(in.mesh, edges); });
  row.cgal_simplify = s.seconds;
  row.cgal_simplify_mb = s.peak_rss_mb;
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path data = argc > 1 ? argv[1] : "../shared/data/meshes";
  const int repetitions = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  std::vector<std::string> names;
  {
    std::stringstream list(argc > 3 ? argv[3] : "fandisk.off,bunny00.off");
    for (std::string name; std::getline(list, name, ',');) names.push_back(name);
  }
  std::printf("Machine: %s. Medians of %d runs, each in its own process; seconds in-process.\n\n",
              bench::machine_description().c_str(), repetitions);
  std::printf(
      "| mesh | faces | base faces | simplify s | paths s | patch maps s | packing s | total s | "
      "peak MB | T' faces | re-routes | flips | CGAL edge_collapse s | CGAL MB |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string& name : names) {
    try {
      const Row r = measure(data / name, repetitions);
      const std::vector<double>& m = r.mercator;
      std::printf(
          "| %s | %zu | %.0f | %.3f | %.3f | %.3f | %.4f | %.3f | %.0f | %.0f | %.0f | %.0f | %.3f "
          "| %.0f |\n",
          r.mesh.c_str(), r.faces, m[5], m[0], m[1], m[2], m[3], m[4], r.peak_mb, m[6], m[7], m[8],
          r.cgal_simplify, r.cgal_simplify_mb);
    } catch (const std::exception& e) {
      std::printf("| %s | failed: %s |\n", name.c_str(), e.what());
    }
    std::fflush(stdout);
  }
  return 0;
}
