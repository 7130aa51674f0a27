// read_mesh: parse, validate, build a manifold SurfaceMesh, carry UVs over to mesh vertices.
#include <mercator/io/mesh_io.hpp>

#include "io/detail/text.hpp"

#include <unordered_map>

namespace mercator {

namespace {

struct PointHash {
  std::size_t operator()(const Point3& p) const {
    const std::hash<double> h;
    std::size_t seed = h(p.x());
    seed ^= h(p.y()) + 0x9e3779b97f4a7c15ULL + (seed << 6) + (seed >> 2);
    seed ^= h(p.z()) + 0x9e3779b97f4a7c15ULL + (seed << 6) + (seed >> 2);
    return seed;
  }
};

// UVs of the soup points moved to the mesh vertices. Vertex i of the mesh is soup point i
// unless build_mesh merged or duplicated vertices; copies (appended) and merged vertices are
// matched to a soup point by their position.
std::vector<Vec2> map_uv(const std::vector<Point3>& soup_points, const std::vector<Vec2>& soup_uv,
                         const SurfaceMesh& mesh, const RepairReport& repairs) {
  std::vector<Vec2> uv(mesh.number_of_vertices(), Vec2::Zero());
  const bool identity_prefix =
      repairs.merged_vertices == 0 && repairs.removed_isolated_vertices == 0;
  std::unordered_map<Point3, std::size_t, PointHash> first_at;
  auto lookup = [&](const Point3& p) -> Vec2 {
    if (first_at.empty()) {
      first_at.reserve(soup_points.size());
      for (std::size_t i = 0; i < soup_points.size(); ++i) first_at.emplace(soup_points[i], i);
    }
    const auto it = first_at.find(p);
    return it == first_at.end() ? Vec2::Zero() : soup_uv[it->second];
  };
  std::size_t k = 0;
  for (const Vertex v : mesh.vertices()) {
    if (identity_prefix && k < soup_points.size()) {
      uv[k] = soup_uv[k];
    } else {
      uv[k] = lookup(mesh.point(v));
    }
    ++k;
  }
  return uv;
}

// The soup's per-corner UVs moved to the mesh faces. Face j is the j-th soup triangle with three
// distinct corners; its corners are matched to the triangle's by vertex id, or by position for
// copies made by the repair (reoriented faces list their corners in another order).
std::vector<std::array<Vec2, 3>> map_corner_uv(const std::vector<std::array<int, 3>>& triangles,
                                               const std::vector<Point3>& soup_points,
                                               const std::vector<std::array<Vec2, 3>>& corner_uv,
                                               const SurfaceMesh& mesh) {
  std::vector<std::array<Vec2, 3>> out;
  out.reserve(mesh.number_of_faces());
  auto face = mesh.faces().begin();
  for (std::size_t t = 0; t < triangles.size() && face != mesh.faces().end(); ++t) {
    const auto& tri = triangles[t];
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0]) continue;  // dropped
    std::array<Vec2, 3> uv{};
    Halfedge h = mesh.halfedge(*face);
    for (int k = 0; k < 3; ++k, h = mesh.next(h)) {
      const Vertex v = mesh.source(h);
      int match = -1;
      for (int i = 0; i < 3 && match < 0; ++i)
        if (static_cast<std::size_t>(tri[i]) == v.idx()) match = i;
      for (int i = 0; i < 3 && match < 0; ++i)
        if (soup_points[tri[i]] == mesh.point(v)) match = i;
      uv[k] = corner_uv[t][match < 0 ? k : match];
    }
    out.push_back(uv);
    ++face;
  }
  return out;
}

}  // namespace

ReadMeshResult read_mesh(const std::filesystem::path& path) {
  const MeshFormat format = mesh_format_from_path(path);
  MeshFileContent content = read_mesh_file(path);
  if (content.soup.triangles.empty()) {
    throw InputError(path.string() + ": no faces: the file has " +
                     std::to_string(content.soup.points.size()) +
                     " vertices and no faces; is it a point cloud? use read_point_cloud "
                     "(`mercator triangulate`) to mesh it");
  }
  ReadMeshResult result;
  result.validation = validate(content.soup);
  BuildMeshOptions options;
  options.merge_coincident_vertices = format == MeshFormat::stl;
  std::vector<Point3> soup_points;
  if (!content.uv.empty() || !content.corner_uv.empty()) soup_points = content.soup.points;
  std::vector<std::array<int, 3>> soup_triangles;
  if (!content.corner_uv.empty()) soup_triangles = content.soup.triangles;
  BuiltMesh built;
  try {
    built = build_mesh(std::move(content.soup), options);
  } catch (const InputError& e) {
    throw InputError(path.string() + ": " + e.what());
  }
  if (!content.uv.empty()) {
    result.uv = map_uv(soup_points, content.uv, built.mesh, built.repairs);
  }
  if (!content.corner_uv.empty()) {
    result.corner_uv = map_corner_uv(soup_triangles, soup_points, content.corner_uv, built.mesh);
    if (result.corner_uv.size() != built.mesh.number_of_faces()) result.corner_uv.clear();
  }
  result.mesh = std::move(built.mesh);
  result.repairs = std::move(built.repairs);
  result.warnings = std::move(content.warnings);
  for (const auto& w : result.repairs.warnings) result.warnings.push_back(path.string() + ": " + w);
  return result;
}

}  // namespace mercator
