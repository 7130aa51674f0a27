// mercator atlas MESH -o OUT.obj: parameterization over a base mesh and texture atlas for meshes
// of any topology (thesis 1.4).
#include "cli_common.hpp"
#include "commands.hpp"
#include "outputs.hpp"

#include <mercator/atlas/atlas.hpp>
#include <mercator/core/atomic_file.hpp>
#include <mercator/error.hpp>
#include <mercator/render/texture.hpp>
#include <mercator/render/uv_layout.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>

namespace mercator::cli {
namespace {

struct AtlasArgs {
  std::string mesh;
  std::string output;
  std::optional<int> base_faces;
  std::string base;
  std::string base_out;
  std::string map;
  std::string layout;
  std::string report;
  bool json = false;
  bool no_texture = false;
  long long seed = 1;  // signed, so that "-1" is refused instead of wrapping to 2^64 - 1
  double padding = AtlasOptions{}.chart_padding;
};

//! Inputs, outputs (by extension, with the OBJ's companions) and options, before any work.
void check_arguments(const AtlasArgs& a, OutputSet& files) {
  files.add_input(a.mesh, "MESH");
  if (!a.base.empty()) files.add_input(a.base, "--base");
  files.add(a.output, "-o", {".obj"}, "atlas mesh (per-corner texture coordinates)");
  if (!a.no_texture) add_texture_companions(files, a.output);
  files.add(a.base_out, "--base-out", {".off", ".obj", ".ply", ".stl"}, "base mesh");
  files.add(a.map, "--map", {".json", ".ply"}, "map");
  files.add(a.layout, "--layout", {".png", ".svg", ".pdf"}, "layout");
  files.add(a.report, "--report", {".json"}, "report");
  if (a.base_faces && *a.base_faces < 1)
    throw ExitError{kBadInput, "--base-faces must be positive, got " +
                                   std::to_string(*a.base_faces) + " (default 100)"};
  if (!(a.padding >= 0.0 && a.padding < 0.25))
    throw ExitError{kBadInput, "--padding must be in [0, 0.25), got " + std::to_string(a.padding)};
  if (a.seed < 0)
    throw ExitError{kBadInput, "--seed " + std::to_string(a.seed) +
                                   ": give a non-negative integer (default 1)"};
}

SurfaceMesh base_surface(const Atlas& atlas) {
  SurfaceMesh base;
  for (int v : atlas.base.vertices) base.add_vertex(atlas.paths.refined.point(Vertex(v)));
  for (const auto& f : atlas.base.faces)
    if (base.add_face(Vertex(f[0]), Vertex(f[1]), Vertex(f[2])) == base.null_face())
      throw ExitError{kAlgorithmFailed, "the base mesh is not manifold (internal error)"};
  return base;
}

//! One vertex per (vertex of T', chart): the charts as disjoint discs, for the layout picture.
void write_atlas_layout(const std::filesystem::path& path, const Atlas& atlas) {
  const SurfaceMesh& refined = atlas.paths.refined;
  SurfaceMesh split;
  std::vector<Vec2> uv;
  std::vector<std::vector<std::pair<int, Vertex>>> copies(refined.number_of_vertices());
  std::vector<double> values;
  std::vector<int> flipped;
  int f = 0;
  for (const Face face : refined.faces()) {
    const Halfedge h = refined.halfedge(face);
    const std::array<Vertex, 3> c = {refined.source(h), refined.target(h),
                                     refined.target(refined.next(h))};
    const int chart = atlas.paths.face_patch[f];
    std::array<Vertex, 3> s;
    for (int k = 0; k < 3; ++k) {
      auto& list = copies[c[k].idx()];
      const auto it =
          std::find_if(list.begin(), list.end(), [&](const auto& e) { return e.first == chart; });
      if (it != list.end()) {
        s[k] = it->second;
      } else {
        s[k] = split.add_vertex(refined.point(c[k]));
        uv.push_back(atlas.corner_uv[f][k]);
        list.emplace_back(chart, s[k]);
      }
    }
    if (split.add_face(s[0], s[1], s[2]) == split.null_face())
      throw ExitError{kAlgorithmFailed, "the atlas charts are not discs (internal error)"};
    values.push_back(atlas.face_mips[f]);
    if (!(std::isfinite(atlas.face_mips[f]))) flipped.push_back(f);
    ++f;
  }
  LayoutOptions options;
  options.path = path;
  options.per_face_values = std::move(values);
  options.value_label = "MIPS energy per face (2 = isometric up to scale)";
  options.title = "atlas: " + std::to_string(atlas.charts.size()) + " charts over the base mesh";
  options.highlight_faces = std::move(flipped);
  writing([&] { (void)draw_uv_layout(split, uv, options); });
}

void write_map(const std::filesystem::path& path, const Atlas& atlas) {
  const SurfaceMesh& refined = atlas.paths.refined;
  const std::size_t nv = refined.number_of_vertices();
  if (lower_extension(path) == ".json") {
    nlohmann::json bary = nlohmann::json::array(), faces = nlohmann::json::array();
    for (std::size_t v = 0; v < nv; ++v) {
      const Vec3& b = atlas.vertex_barycentric[v];
      bary.push_back({b[0], b[1], b[2]});
    }
    for (const auto& f : atlas.base.faces) faces.push_back({f[0], f[1], f[2]});
    const nlohmann::json map = {
        {"description",
         "per vertex of the refined mesh (the vertices of the atlas OBJ, in order): a base face "
         "containing it and its barycentric coordinates w.r.t. that face's corners"},
        {"vertices", nv},
        {"base_vertices", atlas.base.vertices},
        {"base_faces", faces},
        {"base_face", atlas.vertex_base_face},
        {"barycentric", bary}};
    write_json(path, map);
    return;
  }
  // PLY: the refined mesh with per-vertex base_face and barycentric coordinates.
  writing([&] {
    write_file_atomically(path, [&](std::ostream& out) {
      out << "ply\nformat ascii 1.0\ncomment written by mercator atlas: base face and "
             "barycentric coordinates per vertex\nelement vertex "
          << nv
          << "\nproperty double x\nproperty double y\nproperty double z\nproperty int "
             "base_face\nproperty double b0\nproperty double b1\nproperty double b2\n"
             "element face "
          << refined.number_of_faces() << "\nproperty list uchar int vertex_indices\nend_header\n";
      char line[256];
      for (std::size_t v = 0; v < nv; ++v) {
        const Point3& p = refined.point(Vertex(static_cast<SurfaceMesh::size_type>(v)));
        const Vec3& b = atlas.vertex_barycentric[v];
        std::snprintf(line, sizeof line, "%.17g %.17g %.17g %d %.17g %.17g %.17g\n", p.x(), p.y(),
                      p.z(), atlas.vertex_base_face[v], b[0], b[1], b[2]);
        out << line;
      }
      for (const Face f : refined.faces()) {
        const Halfedge h = refined.halfedge(f);
        out << "3 " << refined.source(h).idx() << ' ' << refined.target(h).idx() << ' '
            << refined.target(refined.next(h)).idx() << '\n';
      }
    });
  });
}

int run_atlas(const AtlasArgs& a) {
  OutputSet files;
  check_arguments(a, files);
  const auto io_start = std::chrono::steady_clock::now();
  const ReadMeshResult read = load_mesh(
      a.mesh, [&](const ReadMeshResult& r) { require_connected_manifold(a.mesh, r, "the atlas"); });
  std::optional<ReadMeshResult> base_file;
  if (!a.base.empty()) base_file = load_mesh(a.base);
  const double seconds_read = seconds_since(io_start);

  AtlasOptions options;
  if (a.base_faces) options.base.target_faces = *a.base_faces;
  options.base.seed = static_cast<std::uint64_t>(a.seed);
  options.paths.seed = static_cast<std::uint64_t>(a.seed);
  options.chart_padding = a.padding;
  ProgressBar progress("atlas");
  options.progress = [&progress](const std::string& stage, double fraction) {
    static const std::vector<std::pair<std::string, std::pair<double, double>>> spans = {
        {"simplify", {0.0, 0.35}},
        {"paths", {0.35, 0.7}},
        {"patch maps", {0.7, 0.97}},
        {"packing", {0.97, 1.0}}};
    for (const auto& [name, span] : spans)
      if (name == stage) progress.update(span.first + fraction * (span.second - span.first), stage);
  };

  const auto start = std::chrono::steady_clock::now();
  Atlas atlas;
  try {
    if (base_file) {
      const BaseMesh base = base_mesh_from_mesh(read.mesh, base_file->mesh);
      atlas = build_atlas(read.mesh, base, options);
    } else {
      atlas = build_atlas(read.mesh, options);
    }
  } catch (const Error& e) {
    if (dynamic_cast<const InputError*>(&e) == nullptr &&
        dynamic_cast<const TopologyError*>(&e) == nullptr)
      throw;
    // Library names become the options that change them.
    const std::string what = for_cli_user(e.what(), {{"target_faces", "--base-faces"},
                                                     {"ask for at least", "use --base-faces"},
                                                     {"ask for more faces", "raise --base-faces"},
                                                     {"chart_padding", "--padding"}});
    throw ExitError{kBadInput, (base_file ? "--base " + a.base : a.mesh) + ": " + what};
  }
  const double seconds_total = seconds_since(start);
  progress.finish();
  std::vector<std::string> warnings = atlas.warnings;
  if (atlas.flipped_triangles > 0)
    warnings.push_back("the patch maps flip " + std::to_string(atlas.flipped_triangles) +
                       " triangle(s); the surface paths are not shortest paths (Cor. 1.3 needs "
                       "them)");
  for (const std::string& w : warnings) warn(w);
  warnings.insert(warnings.begin(), read.warnings.begin(), read.warnings.end());  // printed

  nlohmann::json report;
  report["input"] = input_json(read.mesh, summarize_topology(read.mesh));
  report["input"]["file"] = a.mesh;
  report["base"] = {{"faces", atlas.base.faces.size()},
                    {"vertices", atlas.base.vertices.size()},
                    {"genus", atlas.base.genus},
                    {"boundary_loops", atlas.base.boundary_loops},
                    {"collapses", atlas.base.collapses},
                    {"rejected_collapses", atlas.base.rejected_collapses},
                    {"file", a.base.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.base)}};
  report["paths"] = {{"reroutes", atlas.paths.reroutes},
                     {"edge_splits", atlas.paths.edge_splits},
                     {"face_splits", atlas.paths.face_splits}};
  report["refined"] = {{"vertices", atlas.paths.refined.number_of_vertices()},
                       {"faces", atlas.paths.refined.number_of_faces()}};
  nlohmann::json patches = nlohmann::json::array();
  double mips = 0.0;
  std::size_t faces = 0;
  for (const AtlasChart& c : atlas.charts) {
    patches.push_back({{"base_face", c.base_face},
                       {"vertices", c.vertices},
                       {"faces", c.faces},
                       {"surface_area", c.surface_area},
                       {"flipped_triangles", c.flipped_triangles},
                       {"mips_energy", c.mips_energy}});
    mips += c.mips_energy;
    faces += static_cast<std::size_t>(c.faces);
  }
  report["patches"] = patches;
  report["metrics"] = {{"flipped_triangles", atlas.flipped_triangles},
                       {"bijective", atlas.flipped_triangles == 0},
                       {"mips_energy", mips},
                       {"mips_energy_per_face", faces ? mips / double(faces) : 0.0}};
  report["seed"] = a.seed;
  report["warnings"] = warnings;
  report["output"] = a.output;
  // Outputs: each written atomically, all of them after the work succeeded (or none).
  const auto write_start = std::chrono::steady_clock::now();
  files.commit([&] {
    WriteMeshOptions mesh_options;
    mesh_options.corner_uv = &atlas.corner_uv;
    const std::filesystem::path out(a.output);
    if (!a.no_texture) {
      const std::filesystem::path image = checker_texture_path(out);
      write_checkerboard_texture(image);
      mesh_options.texture_image = image.filename().string();
    }
    write_mesh(out, atlas.paths.refined, mesh_options);
    if (!a.base_out.empty()) write_mesh(a.base_out, base_surface(atlas));
    if (!a.map.empty()) write_map(a.map, atlas);
    if (!a.layout.empty()) write_atlas_layout(a.layout, atlas);
    report["seconds"] = {{"simplify", atlas.seconds_simplify},
                         {"paths", atlas.seconds_paths},
                         {"patch_maps", atlas.seconds_patch_maps},
                         {"packing", atlas.seconds_packing},
                         {"total", seconds_total},
                         {"io", seconds_read + seconds_since(write_start)}};
    if (!a.report.empty()) write_json(a.report, report);
  });

  if (a.json) {
    std::cout << report.dump(2) << '\n';
  } else {
    std::printf(
        "%s: atlas of %zu charts over a base mesh of %zu faces (genus %d, %d boundary "
        "loops)\n",
        a.output.c_str(), atlas.charts.size(), atlas.base.faces.size(), atlas.base.genus,
        atlas.base.boundary_loops);
    std::printf(
        "  refined mesh %zu vertices, %zu faces (%d edge splits, %d face splits, %d "
        "re-routes) in %.3f s\n",
        std::size_t(atlas.paths.refined.number_of_vertices()),
        std::size_t(atlas.paths.refined.number_of_faces()), atlas.paths.edge_splits,
        atlas.paths.face_splits, atlas.paths.reroutes, seconds_total);
    std::printf("  flipped %d, MIPS energy per face %.6g\n", atlas.flipped_triangles,
                faces ? mips / double(faces) : 0.0);
  }
  return kSuccess;
}

}  // namespace

Command add_atlas_command(CLI::App& parent) {
  auto a = std::make_shared<AtlasArgs>();
  CLI::App* app = parent.add_subcommand(
      "atlas",
      "Parameterize a mesh of any topology over a base mesh and write a texture atlas "
      "(thesis 1.4)");
  app->add_option("MESH", a->mesh, "connected manifold triangle mesh (any genus and boundaries)")
      ->required();
  app->add_option("-o,--output", a->output,
                  "the refined mesh with per-corner texture coordinates (.obj, with .mtl and a "
                  "checkerboard PNG)")
      ->required();
  auto* faces = app->add_option("--base-faces", a->base_faces,
                                "simplify to a base mesh of at most N faces (default 100)");
  app->add_option("--base", a->base,
                  "use this base mesh; its vertices must be vertices of MESH (within 1e-9 of the "
                  "bounding-box diagonal)")
      ->excludes(faces);
  app->add_option("--base-out", a->base_out, "write the base mesh (.off .obj .ply .stl)");
  app->add_option("--map", a->map,
                  "per refined vertex its base face and barycentric coordinates (.json | .ply)");
  app->add_option("--layout", a->layout, "picture of the atlas: .png | .svg | .pdf");
  app->add_option("--padding", a->padding, "gap between charts, fraction of the unit square")
      ->capture_default_str();
  app->add_option("--seed", a->seed, "seed of the collapse order and path order")
      ->capture_default_str();
  app->add_option("--report", a->report, "JSON report file");
  app->add_flag("--json", a->json, "print the JSON report on stdout");
  app->add_flag("--no-texture", a->no_texture, "do not write the .mtl and checkerboard PNG");
  return {app, [a] { return run_atlas(*a); }};
}

}  // namespace mercator::cli
