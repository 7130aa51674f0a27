// mercator triangulate POINTS -o OUT: a triangulation of a point cloud whose vertices are exactly
// the (merged) points, by meshless parameterization (thesis 2.2).
#include "cli_common.hpp"
#include "commands.hpp"
#include "outputs.hpp"

#include <mercator/error.hpp>
#include <mercator/io/point_cloud_io.hpp>
#include <mercator/metrics/distortion.hpp>
#include <mercator/points/triangulate.hpp>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>

namespace mercator::cli {
namespace {

struct TriangulateArgs {
  std::string points;
  std::string output;
  std::string neighbours = "auto";
  std::string topology = "auto";
  std::string weights = "shape-preserving";
  std::string boundary = "circle";
  std::string optimize = "F2";
  std::string base = "auto";
  std::string layout;
  std::string report;
  long long seed = 1;
  bool json = false;
};

bool is_mesh_file(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".off" || ext == ".obj" || ext == ".stl";
}

//! XYZ / PWN / PLY clouds, or the vertices of a mesh file (faces ignored).
std::vector<Vec3> load_points(const std::string& path) {
  const std::string ext = lower_extension(path);
  const std::set<std::string> known{".xyz", ".pwn", ".ply", ".off", ".obj", ".stl"};
  if (!known.count(ext))
    throw ExitError{kBadInput, path + ": unknown point format '" + ext +
                                   "'; give .xyz, .pwn, .ply or a mesh file (.off, .obj, .stl)"};
  std::vector<Vec3> points;
  try {
    if (is_mesh_file(path)) {
      const MeshFileContent content = read_mesh_file(path);
      points.reserve(content.soup.points.size());
      for (const Point3& p : content.soup.points) points.emplace_back(p.x(), p.y(), p.z());
    } else {
      const PointCloud cloud = read_point_cloud(path);
      points.reserve(cloud.points.size());
      for (const Point3& p : cloud.points) points.emplace_back(p.x(), p.y(), p.z());
    }
  } catch (const Error& e) {
    throw ExitError{kBadInput, e.what()};
  }
  if (points.size() < 4)
    throw ExitError{kBadInput, path + ": " + std::to_string(points.size()) +
                                   " points; a triangulation needs at least 4"};
  return points;
}

NeighbourhoodOptions parse_neighbours(const std::string& text) {
  NeighbourhoodOptions o;
  if (text == "auto") return o;
  const auto colon = text.find(':');
  const std::string kind = text.substr(0, colon),
                    value = colon == std::string::npos ? std::string() : text.substr(colon + 1);
  try {
    std::size_t used = 0;
    if (kind == "knn" && !value.empty()) {
      o.kind = NeighbourhoodKind::knn;
      o.k = std::stoi(value, &used);
      if (used == value.size() && o.k >= 3) return o;
    } else if (kind == "ball" && !value.empty()) {
      o.kind = NeighbourhoodKind::ball;
      o.radius = std::stod(value, &used);
      if (used == value.size() && o.radius > 0.0 && std::isfinite(o.radius)) return o;
    }
  } catch (const std::exception&) {
  }
  throw ExitError{kBadInput, "--neighbours '" + text +
                                 "': give knn:K (K >= 3, e.g. knn:10), ball:R (R > 0) or auto"};
}

//! --base i,j,k,l (a tetrahedron over point ids) or BASE.off (a mesh whose vertices are input
//! points: each base vertex is the input point at its position) or auto.
void parse_base(const TriangulateArgs& a, const std::vector<Vec3>& points, TriangulateOptions& o) {
  if (a.base == "auto") return;
  if (std::filesystem::path(a.base).has_extension() && !std::isdigit(a.base.back())) {
    ReadMeshResult read = load_mesh(a.base);
    std::vector<int> id_of;
    for (const Vertex v : read.mesh.vertices()) {
      const Point3& p = read.mesh.point(v);
      const Vec3 q(p.x(), p.y(), p.z());
      int best = -1;
      double best_d = 1e300;
      for (std::size_t i = 0; i < points.size(); ++i)
        if (const double d = (points[i] - q).squaredNorm(); d < best_d) best_d = d, best = int(i);
      if (best_d > 1e-18 * (1.0 + q.squaredNorm()))
        throw ExitError{kBadInput, "--base " + a.base + ": vertex " + std::to_string(int(v)) +
                                       " is not one of the input points; give a base mesh whose "
                                       "vertices are input points"};
      id_of.push_back(best);
    }
    for (const Face f : read.mesh.faces()) {
      std::array<int, 3> t{};
      int c = 0;
      for (const Vertex v : CGAL::vertices_around_face(read.mesh.halfedge(f), read.mesh))
        if (c < 3) t[c++] = id_of[int(v)];
      o.base_triangles.push_back(t);
    }
    o.base_ids = id_of;
    return;
  }
  o.base_ids = parse_vertex_ids(a.base, "--base", 4);  // a tetrahedron of point ids
  for (const int id : o.base_ids)
    if (id < 0 || id >= static_cast<int>(points.size()))
      throw ExitError{kBadInput, "--base: point id " + std::to_string(id) + " is out of range 0.." +
                                     std::to_string(points.size() - 1)};
}

TriangulateOptions triangulate_options(const TriangulateArgs& a) {
  TriangulateOptions o;
  o.neighbourhoods = parse_neighbours(a.neighbours);
  if (a.seed < 0)
    throw ExitError{kBadInput, "--seed " + std::to_string(a.seed) +
                                   ": give a non-negative integer (default 1)"};
  o.seed = static_cast<std::uint64_t>(a.seed);
  try {
    o.topology = cloud_topology_from_string(a.topology);
    o.weights = weights_from_string(a.weights);
    o.boundary = boundary_map_from_string(a.boundary);
    if (a.optimize == "none")
      o.optimize.reset();
    else
      o.optimize = functional_from_string(a.optimize);
  } catch (const InputError& e) {
    throw ExitError{kBadInput, e.what()};
  }
  return o;
}

std::string kind_name(NeighbourhoodKind k) {
  return k == NeighbourhoodKind::ball ? "ball" : "knn";
}

//! Vertices where more than one boundary gap meets (two fans touching at a point). A
//! SurfaceMesh cannot hold a non-manifold edge (those are counted on the triangles before it is
//! built: PointTriangulation::non_manifold_edges), so this is the other non-manifold element.
//! One pass over the halfedges: each border halfedge is one gap at its target.
int non_manifold_vertices(const SurfaceMesh& mesh) {
  std::vector<std::uint8_t> gaps(mesh.num_vertices(), 0);
  int count = 0;
  for (const Halfedge h : mesh.halfedges())
    if (mesh.is_border(h) && ++gaps[mesh.target(h).idx()] == 2) ++count;
  return count;
}

nlohmann::json report_json(const TriangulateArgs& a, const PointTriangulation& r,
                           const TopologySummary& topo, int non_manifold,
                           const std::vector<std::string>& warnings) {
  nlohmann::json j;
  j["input"] = {{"file", a.points}, {"points", r.input_points}};
  j["points"] = r.input_points;
  j["points_merged"] = r.merged_points;
  j["points_used"] = static_cast<long long>(r.mesh.number_of_vertices());
  j["faces"] = static_cast<long long>(r.mesh.number_of_faces());
  j["boundary_loops"] = topo.boundary_loop_lengths.size();
  j["genus"] = topo.genus;
  j["components"] = topo.components;
  j["non_manifold_edges"] = r.non_manifold_edges;
  j["non_manifold_vertices"] = non_manifold;
  j["topology"] = to_string(r.topology);
  j["topology_chosen"] = a.topology == "auto" ? "automatically" : "given";
  j["neighbourhoods"] = {{"option", a.neighbours},
                         {"kind", kind_name(r.neighbourhood_kind)},
                         {"k", r.k},
                         {"radius", r.radius}};
  j["weights"] = a.weights;
  j["boundary_map"] = a.boundary;
  j["boundary_points"] = r.boundary_points;
  j["boundary_candidates"] = r.boundary_candidates;
  if (r.topology == CloudTopology::disc)
    j["parameterization"] = r.height_field ? "height field: projected into the boundary's plane"
                                           : "meshless (thesis 2.2.2)";
  j["patches"] = r.patches;
  j["base_ids"] = r.base_ids;
  if (r.topology == CloudTopology::sphere) {
    j["base_chosen"] = a.base != "auto" ? "given"
                       : r.surface_base ? "automatically: disc regions of the points' "
                                          "advancing-front surface (no tetrahedron partitions them)"
                                        : "automatically: a tetrahedron of farthest points";
    j["base_genus"] = r.base_genus;
  }
  j["delaunay_flips"] = r.delaunay_flips;
  j["folded_edges"] = r.folded_edges;
  j["seed"] = a.seed;
  j["optimize"] = a.optimize;
  if (a.optimize != "none")
    j["swaps"] = {{"functional_before", r.swaps.functional_before},
                  {"functional_after", r.swaps.functional_after},
                  {"swaps", r.swaps.swaps},
                  {"evaluations", r.swaps.evaluations},
                  {"seconds", r.swaps.seconds}};
  j["seconds"] = {{"merge", r.seconds.merge},       {"neighbourhoods", r.seconds.neighbourhoods},
                  {"boundary", r.seconds.boundary}, {"parameterize", r.seconds.parameterize},
                  {"delaunay", r.seconds.delaunay}, {"sphere", r.seconds.sphere},
                  {"mesh", r.seconds.mesh},         {"optimize", r.seconds.optimize},
                  {"total", r.seconds.total}};
  j["warnings"] = warnings;
  j["output"] = a.output;
  return j;
}

int run_triangulate(const TriangulateArgs& a) {
  OutputSet files;
  files.add_input(a.points, "POINTS");
  files.add(a.output, "-o", {".obj", ".off", ".ply"}, "output mesh");
  files.add(a.layout, "--layout", {".png", ".svg", ".pdf"}, "layout");
  files.add(a.report, "--report", {".json"}, "report");
  TriangulateOptions options = triangulate_options(a);
  const auto io_start = std::chrono::steady_clock::now();
  const std::vector<Vec3> points = load_points(a.points);
  parse_base(a, points, options);
  const double seconds_read = seconds_since(io_start);

  ProgressBar progress("triangulate");
  options.progress = [&progress](const std::string& stage, double fraction) {
    progress.update(fraction, stage);
  };
  PointTriangulation result;
  try {
    result = triangulate_points(points, options);
  } catch (const InputError& e) {
    throw ExitError{kBadInput, a.points + ": " + e.what()};
  } catch (const TopologyError& e) {
    throw ExitError{kAlgorithmFailed, a.points + ": " + e.what()};
  } catch (const SolverError& e) {  // the messages name the fix (neighbours, weights, --base)
    throw ExitError{kAlgorithmFailed, a.points + ": " + e.what()};
  }
  progress.finish();
  std::vector<std::string> warnings;
  for (const std::string& w : result.warnings) {
    warn(w);
    warnings.push_back(w);
  }
  const TopologySummary topo = summarize_topology(result.mesh);
  const int non_manifold = non_manifold_vertices(result.mesh);
  if (non_manifold > 0 || result.mesh.number_of_vertices() != points.size() - result.merged_points)
    throw ExitError{kAlgorithmFailed, a.points +
                                          ": the triangulation is not manifold; please "
                                          "report this cloud"};
  nlohmann::json report = report_json(a, result, topo, non_manifold, warnings);
  const auto write_start = std::chrono::steady_clock::now();
  files.commit([&] {
    writing([&] { write_mesh(a.output, result.mesh); });
    if (!a.layout.empty() && !result.uv.empty())
      write_layout(a.layout, result.mesh, result.uv, measure_distortion(result.mesh, result.uv),
                   "meshless " + a.weights + " / " + a.boundary + " (" +
                       std::to_string(result.mesh.number_of_vertices()) + " points)");
    report["seconds"]["io"] = seconds_read + seconds_since(write_start);
    if (!a.report.empty()) write_json(a.report, report);
  });
  if (!a.layout.empty() && result.uv.empty())
    warn("--layout is drawn for the disc topology only (a sphere has no single parameter plane)");
  if (a.json)
    std::cout << report.dump(2) << '\n';
  else
    std::cout << "triangulated " << result.mesh.number_of_vertices() << " points into "
              << result.mesh.number_of_faces() << " triangles (" << to_string(result.topology)
              << ", " << topo.boundary_loop_lengths.size() << " boundary loop(s), genus "
              << topo.genus << ") in " << result.seconds.total << " s\n";
  return kSuccess;
}

}  // namespace

Command add_triangulate_command(CLI::App& parent) {
  auto a = std::make_shared<TriangulateArgs>();
  CLI::App* app = parent.add_subcommand(
      "triangulate", "Triangulate a point cloud by meshless parameterization (thesis 2.2)");
  app->add_option("POINTS", a->points,
                  "point cloud: .xyz, .pwn, .ply, or the vertices of a mesh (.off, .obj, .stl)")
      ->required();
  app->add_option("-o,--output", a->output, "triangulation: .obj, .off, .ply")->required();
  app->add_option("--neighbours", a->neighbours,
                  "knn:K | ball:R | auto (k = 10 nearest, raised while E is disconnected)")
      ->capture_default_str();
  app->add_option("--topology", a->topology, "disc | sphere | auto")->capture_default_str();
  app->add_option("--weights", a->weights,
                  "uniform | centripetal | chord | harmonic | shape-preserving | mean-value")
      ->capture_default_str();
  app->add_option("--boundary-map", a->boundary,
                  "disc: circle | circle-uniform | square | rectangle | project")
      ->capture_default_str();
  app->add_option("--base", a->base,
                  "sphere: i,j,k,l (tetrahedron over point ids) | BASE.off (closed, vertices "
                  "are input points; genus >= 1: one surface region per triangle) | auto")
      ->capture_default_str();
  app->add_option("--optimize", a->optimize, "edge swaps after (thesis 2.3): F1 | F2 | F3 | none")
      ->capture_default_str();
  app->add_option("--layout", a->layout, "disc: picture of the parameter triangulation (.png)");
  app->add_option("--report", a->report, "JSON report file");
  app->add_option("--seed", a->seed, "seed of the automatic choices")->capture_default_str();
  app->add_flag("--json", a->json, "print the JSON report on stdout");
  return {app, [a] { return run_triangulate(*a); }};
}

}  // namespace mercator::cli
