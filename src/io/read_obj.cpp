// Wavefront OBJ reader: v, vt and f (v, v/vt, v//vn, v/vt/vn; negative = relative indices).
#include "io/detail/readers.hpp"
#include "io/detail/text.hpp"

#include <algorithm>
#include <climits>

namespace mercator::io_detail {

namespace {

std::string line_msg(const TextScanner& in, const std::string& what) {
  return "line " + std::to_string(in.line()) + ": " + what;
}

// Parses one index field of a face corner; false if malformed. An empty field gives 0.
bool parse_index_field(std::string_view field, long long& out) {
  if (field.empty()) {
    out = 0;
    return true;
  }
  return parse_int(field, out);
}

// The first texture coordinate each vertex is used with; `conflicts` counts the vertices used
// with several different ones (UV seams).
std::vector<Vec2> first_uv_of_vertices(std::size_t vertices, const PolygonList& polygons,
                                       const std::vector<int>& corner_texcoords,
                                       const std::vector<Vec2>& texcoords, std::size_t& conflicts) {
  std::vector<int> first(vertices, -1);
  std::vector<char> conflict(vertices, 0);
  for (std::size_t k = 0; k < polygons.corners.size(); ++k) {
    const int v = polygons.corners[k], t = corner_texcoords[k];
    if (first[v] < 0) {
      first[v] = t;
    } else if (first[v] != t && texcoords[first[v]] != texcoords[t]) {
      conflict[v] = 1;
    }
  }
  std::vector<Vec2> uv(vertices, Vec2::Zero());
  conflicts = 0;
  for (std::size_t v = 0; v < vertices; ++v) {
    if (first[v] >= 0) uv[v] = texcoords[first[v]];
    conflicts += conflict[v];
  }
  return uv;
}

// triangulate_all, keeping each triangle corner's texture coordinate (the polygon corner with
// the same vertex; the first one if a polygon repeats a vertex).
void triangulate_with_corner_uv(const PolygonList& polygons,
                                const std::vector<int>& corner_texcoords,
                                const std::vector<Vec2>& texcoords, MeshFileContent& content) {
  auto& triangles = content.soup.triangles;
  triangles.reserve(triangles.size() + polygons.corners.size() / 3);
  content.corner_uv.reserve(triangles.capacity());
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    const std::size_t begin = polygons.offsets[f], end = polygons.offsets[f + 1];
    const std::span<const int> corners(polygons.corners.data() + begin, end - begin);
    if (corners.size() > 3) ++content.polygons_triangulated;
    const std::size_t first_new = triangles.size();
    triangulate_polygon(corners, content.soup.points, triangles);
    for (std::size_t t = first_new; t < triangles.size(); ++t) {
      std::array<Vec2, 3> uv{};
      for (int k = 0; k < 3; ++k) {
        const auto at = std::find(corners.begin(), corners.end(), triangles[t][k]);
        uv[k] = texcoords[corner_texcoords[begin + std::size_t(at - corners.begin())]];
      }
      content.corner_uv.push_back(uv);
    }
  }
}

}  // namespace

MeshFileContent parse_obj(std::string_view data, const std::string& name) {
  TextScanner in(data);
  if (!in.skip_space()) fail(name, "empty file");
  MeshFileContent content;
  auto& points = content.soup.points;
  std::vector<Vec2> texcoords;
  PolygonList polygons;
  std::vector<int> corner_texcoords;  // one per corner, -1 when the corner has no vt
  std::size_t face_count = 0;
  // Guesses from the size, bounded by it.
  points.reserve(data.size() / 40 + 1);
  polygons.corners.reserve(data.size() / 20 + 1);

  while (in.skip_space()) {
    const std::string_view keyword = in.token();
    if (keyword == "v") {
      double xyz[3];
      for (double& c : xyz) {
        const std::string_view t = in.line_token();
        if (t.empty()) fail(name, line_msg(in, "a vertex needs three coordinates"));
        if (!parse_double(t, c)) {
          fail(name, line_msg(in, "vertex " + std::to_string(points.size()) +
                                      ": expected a coordinate, found '" +
                                      std::string(t.substr(0, 40)) + "'"));
        }
      }
      check_finite(name, points.size(), xyz[0], xyz[1], xyz[2]);
      if (points.size() >= static_cast<std::size_t>(INT_MAX)) fail(name, "too many vertices");
      points.emplace_back(xyz[0], xyz[1], xyz[2]);
    } else if (keyword == "vt") {
      double uv[2] = {0.0, 0.0};
      for (int k = 0; k < 2; ++k) {
        const std::string_view t = in.line_token();
        if (t.empty()) {
          if (k == 0) fail(name, line_msg(in, "a texture coordinate needs at least one value"));
          break;
        }
        if (!parse_double(t, uv[k]) || !std::isfinite(uv[k])) {
          fail(name, line_msg(in, "texture coordinate " + std::to_string(texcoords.size() + 1) +
                                      ": expected a finite number, found '" +
                                      std::string(t.substr(0, 40)) + "'"));
        }
      }
      texcoords.emplace_back(uv[0], uv[1]);
    } else if (keyword == "f") {
      std::size_t corners = 0;
      for (std::string_view t = in.line_token(); !t.empty(); t = in.line_token()) {
        const std::size_t s1 = t.find('/');
        const std::string_view vfield = t.substr(0, s1);
        std::string_view tfield;
        if (s1 != std::string_view::npos) {
          const std::string_view rest = t.substr(s1 + 1);
          tfield = rest.substr(0, rest.find('/'));
        }
        long long v = 0, vt = 0;
        if (vfield.empty() || !parse_int(vfield, v) || !parse_index_field(tfield, vt)) {
          fail(name, line_msg(in, "face " + std::to_string(face_count) + ": malformed corner '" +
                                      std::string(t.substr(0, 40)) + "'"));
        }
        if (v == 0) {
          fail(name, line_msg(in, "face " + std::to_string(face_count) +
                                      " refers to vertex 0; OBJ indices start at 1"));
        }
        const long long nv = static_cast<long long>(points.size());
        long long vi = v > 0 ? v - 1 : nv + v;
        if (vi < 0 || vi >= INT_MAX) {
          fail(name, "face " + std::to_string(face_count) + " refers to vertex " +
                         std::to_string(v) + ", but the file has " + std::to_string(nv) +
                         " vertices before it");
        }
        long long ti = -1;
        if (vt != 0) {
          const long long nt = static_cast<long long>(texcoords.size());
          ti = vt > 0 ? vt - 1 : nt + vt;
          if (ti < 0 || ti >= INT_MAX) {
            fail(name, "face " + std::to_string(face_count) + " refers to texture coordinate " +
                           std::to_string(vt) + ", but the file has " + std::to_string(nt) +
                           " before it");
          }
        }
        polygons.corners.push_back(static_cast<int>(vi));
        corner_texcoords.push_back(static_cast<int>(ti));
        ++corners;
      }
      if (corners < 3) {
        fail(name, line_msg(in, "face " + std::to_string(face_count) + " has " +
                                    std::to_string(corners) + " corners; a face needs at least 3"));
      }
      polygons.close_polygon();
      ++face_count;
    }
    // Everything else (vn, o, g, s, usemtl, mtllib, l, p, ...) is skipped.
    in.rest_of_line();
  }

  // Indices may refer forward; check them against the final counts.
  const long long nv = static_cast<long long>(points.size());
  const long long nt = static_cast<long long>(texcoords.size());
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    for (std::size_t k = polygons.offsets[f]; k < polygons.offsets[f + 1]; ++k) {
      if (polygons.corners[k] >= nv) {
        fail(name, "face " + std::to_string(f) + " refers to vertex " +
                       std::to_string(polygons.corners[k] + 1) + ", but the file has " +
                       std::to_string(nv) + " vertices");
      }
      if (corner_texcoords[k] >= nt) {
        fail(name, "face " + std::to_string(f) + " refers to texture coordinate " +
                       std::to_string(corner_texcoords[k] + 1) + ", but the file has " +
                       std::to_string(nt));
      }
    }
  }

  // Per-vertex UVs: the first vt each vertex is used with; per-corner UVs too when they differ.
  std::size_t with_vt = 0;
  for (int t : corner_texcoords) with_vt += t >= 0 ? 1 : 0;
  std::size_t conflicts = 0;
  if (with_vt > 0) {
    if (with_vt < corner_texcoords.size()) {
      content.warnings.push_back(name + ": " + std::to_string(corner_texcoords.size() - with_vt) +
                                 " face corners have no texture coordinate; UVs ignored");
    } else {
      content.uv =
          first_uv_of_vertices(points.size(), polygons, corner_texcoords, texcoords, conflicts);
    }
  }
  if (conflicts == 0) {
    triangulate_all(polygons, content);
  } else {
    triangulate_with_corner_uv(polygons, corner_texcoords, texcoords, content);
  }
  return content;
}

}  // namespace mercator::io_detail
