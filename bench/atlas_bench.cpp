// The atlas of thesis 1.4 end to end (simplification, surface paths, patch maps, packing), with
// peak memory, next to CGAL 5.5 on the two steps it has a counterpart for, in the same run:
// Surface_mesh_simplification::edge_collapse (Lindstrom-Turk) down to the same number of edges,
// and Surface_mesh_shortest_path (exact geodesics, Chen & Han) between the ends of every base
// edge, whose lengths tell how close our straightened paths come to the geodesics.
// Every measurement is a forked child (its own peak memory); the mesh is read once, I/O excluded.
// Usage: bench_atlas [data-dir] [repetitions=3] [meshes=fandisk.off,bunny00.off]
#include "bench_util.hpp"

#include <mercator/io/mesh_io.hpp>
#include <mercator/param/atlas.hpp>

#include <CGAL/Surface_mesh_shortest_path.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <cmath>
#include <filesystem>
#include <sstream>

namespace fs = std::filesystem;
namespace SMS = CGAL::Surface_mesh_simplification;
using namespace mercator;

namespace {

using ShortestPathTraits = CGAL::Surface_mesh_shortest_path_traits<Kernel, SurfaceMesh>;
using ShortestPath = CGAL::Surface_mesh_shortest_path<ShortestPathTraits>;

//! Per base edge, the length of its path on T'.
std::vector<double> path_lengths(const SurfacePaths& paths) {
  std::vector<double> lengths;
  for (const std::vector<int>& p : paths.paths) {
    double sum = 0.0;
    for (std::size_t k = 1; k < p.size(); ++k)
      sum += std::sqrt(CGAL::squared_distance(paths.refined.point(Vertex(p[k - 1])),
                                              paths.refined.point(Vertex(p[k]))));
    lengths.push_back(sum);
  }
  return lengths;
}

//! Exact geodesic distances between the ends of every base edge (one sequence tree per base
//! vertex with a larger neighbour) and their time.
std::pair<std::vector<double>, double> cgal_geodesics(
    const SurfaceMesh& mesh, const BaseMesh& base, const std::vector<std::array<int, 2>>& edges) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<double> lengths(edges.size(), 0.0);
  ShortestPath shortest(mesh);
  for (std::size_t a = 0; a < base.vertices.size(); ++a) {
    bool any = false;
    for (const auto& e : edges) any |= e[0] == static_cast<int>(a);
    if (!any) continue;
    shortest.remove_all_source_points();
    shortest.add_source_point(Vertex(base.vertices[a]));
    shortest.build_sequence_tree();
    for (std::size_t i = 0; i < edges.size(); ++i)
      if (edges[i][0] == static_cast<int>(a))
        lengths[i] = shortest
                         .shortest_distance_to_source_points(
                             Vertex(base.vertices[static_cast<std::size_t>(edges[i][1])]))
                         .first;
  }
  return {lengths, bench::seconds_since(start)};
}

struct Row {
  std::string mesh;
  std::size_t faces = 0;
  std::vector<double> mercator;  // simplify, paths, patch maps, packing, total, base faces,
                                 // refined faces, re-routes, flips, path length / geodesic (median,
                                 // max), geodesic seconds, base edges
  double peak_mb = 0.0;
  double cgal_simplify = 0.0, cgal_simplify_mb = 0.0;
};

constexpr std::size_t kValues = 13;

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
  // Quality of the paths, after the timing: our length over the exact geodesic distance.
  const std::vector<double> ours = path_lengths(atlas.paths);
  const auto [exact, seconds] = cgal_geodesics(mesh, atlas.base, atlas.paths.base_edges);
  std::vector<double> ratio;
  for (std::size_t i = 0; i < ours.size(); ++i)
    if (exact[i] > 0.0) ratio.push_back(ours[i] / exact[i]);
  v.push_back(bench::median(ratio));
  v.push_back(ratio.empty() ? 0.0 : *std::max_element(ratio.begin(), ratio.end()));
  v.push_back(seconds);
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
  const auto edges = static_cast<std::size_t>(row.mercator[12]);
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
      "peak MB | T' faces | re-routes | flips | path / geodesic (median, max) | CGAL "
      "edge_collapse s | CGAL geodesics s |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|"
      "---|---|\n");
  for (const std::string& name : names) {
    try {
      const Row r = measure(data / name, repetitions);
      const std::vector<double>& m = r.mercator;
      std::printf(
          "| %s | %zu | %.0f | %.3f | %.3f | %.3f | %.4f | %.3f | %.0f | %.0f | %.0f | %.0f | "
          "%.4f, %.4f | %.3f | %.2f |\n",
          r.mesh.c_str(), r.faces, m[5], m[0], m[1], m[2], m[3], m[4], r.peak_mb, m[6], m[7], m[8],
          m[9], m[10], r.cgal_simplify, m[11]);
    } catch (const std::exception& e) {
      std::printf("| %s | failed: %s |\n", name.c_str(), e.what());
    }
    std::fflush(stdout);
  }
  return 0;
}
