// Mesh writers: OFF, OBJ (+ MTL), PLY ascii/binary, STL ascii/binary; all atomic.
#include <mercator/core/atomic_file.hpp>
#include <mercator/error.hpp>
#include <mercator/io/mesh_io.hpp>

#include "io/detail/writer.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <span>
#include <utility>

namespace mercator {

namespace {

using io_detail::BufferedWriter;

static_assert(std::endian::native == std::endian::little,
              "the binary writers assume a little-endian host");

// Compact vertex numbering (skips removed vertices) and the faces as flat corner lists.
struct Indexed {
  std::vector<int> index;  // by Vertex::idx()
  std::vector<Vertex> vertices;
  std::vector<int> corners;             // the faces' corners, face after face
  std::vector<std::size_t> face_start;  // face f is corners[face_start[f], face_start[f + 1])

  [[nodiscard]] std::size_t face_count() const { return face_start.size() - 1; }
  [[nodiscard]] std::span<const int> face(std::size_t f) const {
    return std::span<const int>(corners).subspan(face_start[f], face_start[f + 1] - face_start[f]);
  }
};

Indexed index_mesh(const SurfaceMesh& mesh) {
  Indexed out;
  out.index.assign(mesh.num_vertices(), -1);
  out.vertices.reserve(mesh.number_of_vertices());
  for (const Vertex v : mesh.vertices()) {
    out.index[v.idx()] = static_cast<int>(out.vertices.size());
    out.vertices.push_back(v);
  }
  out.corners.reserve(3 * mesh.number_of_faces());
  out.face_start.reserve(mesh.number_of_faces() + 1);
  out.face_start.push_back(0);
  for (const Face f : mesh.faces()) {
    for (const Vertex v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      out.corners.push_back(out.index[v.idx()]);
    }
    out.face_start.push_back(out.corners.size());
  }
  return out;
}

void check_stream(std::ostream& os, const std::filesystem::path& path) {
  if (!os) throw IOError(path.string() + ": write failed (disk full?)");
}

void write_off(std::ostream& os, const SurfaceMesh& mesh, const Indexed& ix) {
  BufferedWriter w(os);
  w.put("OFF\n").num(ix.vertices.size()).put(' ').num(ix.face_count()).put(" 0\n");
  w.put_items(ix.vertices.size(), [&](auto& b, std::size_t i) {
    const Point3& p = mesh.point(ix.vertices[i]);
    b.num(p.x()).put(' ').num(p.y()).put(' ').num(p.z()).put('\n');
  });
  w.put_items(ix.face_count(), [&](auto& b, std::size_t f) {
    const std::span<const int> corners = ix.face(f);
    b.num(corners.size());
    for (int c : corners) b.put(' ').num(c);
    b.put('\n');
  });
  w.flush();
}

void write_obj(std::ostream& os, const SurfaceMesh& mesh, const Indexed& ix,
               const std::vector<Vec2>* uv, const std::vector<std::array<Vec2, 3>>* corner_uv,
               const std::string& mtl_name) {
  BufferedWriter w(os);
  w.put("# written by mercator\n");
  if (!mtl_name.empty()) w.put("mtllib ").put(mtl_name).put('\n');
  w.put_items(ix.vertices.size(), [&](auto& b, std::size_t i) {
    const Point3& p = mesh.point(ix.vertices[i]);
    b.put("v ").num(p.x()).put(' ').num(p.y()).put(' ').num(p.z()).put('\n');
  });
  if (uv != nullptr) {
    w.put_items(uv->size(), [&](auto& b, std::size_t i) {
      const Vec2& t = (*uv)[i];
      b.put("vt ").num(t.x()).put(' ').num(t.y()).put('\n');
    });
  }
  // Per-corner UVs: one vt per distinct (vertex, UV) pair, in order of first use.
  std::vector<std::array<int, 3>> corner_vt;
  if (corner_uv != nullptr) {
    std::vector<std::vector<std::pair<Vec2, int>>> seen(ix.vertices.size());
    corner_vt.resize(ix.face_count());
    int count = 0;
    for (std::size_t f = 0; f < ix.face_count(); ++f) {
      for (int k = 0; k < 3; ++k) {
        // FlatMesh corner k; ix.face lists target(halfedge(f)) first, source(halfedge(f)) last
        const int v = ix.face(f)[(k + 2) % 3];
        const Vec2& t = (*corner_uv)[f][k];
        auto& list = seen[v];
        const auto it = std::find_if(list.begin(), list.end(),
                                     [&](const std::pair<Vec2, int>& e) { return e.first == t; });
        if (it != list.end()) {
          corner_vt[f][k] = it->second;
        } else {
          list.emplace_back(t, count);
          corner_vt[f][k] = count++;
          w.put("vt ").num(t.x()).put(' ').num(t.y()).put('\n');
        }
      }
    }
  }
  if (!mtl_name.empty()) w.put("usemtl material0\n");
  if (corner_uv != nullptr) {
    for (std::size_t f = 0; f < ix.face_count(); ++f) {
      w.put('f');
      for (int k = 0; k < 3; ++k)
        w.put(' ').num(ix.face(f)[(k + 2) % 3] + 1).put('/').num(corner_vt[f][k] + 1);
      w.put('\n');
    }
    w.flush();
    return;
  }
  w.put_items(ix.face_count(), [&](auto& b, std::size_t f) {
    b.put('f');
    for (int c : ix.face(f)) {
      b.put(' ').num(c + 1);
      if (uv != nullptr) b.put('/').num(c + 1);
    }
    b.put('\n');
  });
  w.flush();
}

void write_ply(std::ostream& os, const SurfaceMesh& mesh, const Indexed& ix,
               const std::vector<Vec2>* uv, bool binary, const std::filesystem::path& path) {
  BufferedWriter w(os);
  w.put("ply\nformat ").put(binary ? "binary_little_endian" : "ascii").put(" 1.0\n");
  w.put("comment written by mercator\nelement vertex ").num(ix.vertices.size()).put('\n');
  w.put("property double x\nproperty double y\nproperty double z\n");
  if (uv != nullptr) w.put("property double u\nproperty double v\n");
  w.put("element face ").num(ix.face_count()).put('\n');
  w.put("property list uchar int vertex_indices\nend_header\n");
  for (std::size_t f = 0; f < ix.face_count(); ++f) {
    if (const std::size_t n = ix.face(f).size(); n > 255) {
      throw InputError(path.string() + ": face " + std::to_string(f) + " has " + std::to_string(n) +
                       " corners; PLY lists hold at most 255");
    }
  }
  w.put_items(ix.vertices.size(), [&](auto& b, std::size_t i) {
    const Point3& p = mesh.point(ix.vertices[i]);
    if (binary) {
      b.raw(p.x()).raw(p.y()).raw(p.z());
      if (uv != nullptr) b.raw((*uv)[i].x()).raw((*uv)[i].y());
    } else {
      b.num(p.x()).put(' ').num(p.y()).put(' ').num(p.z());
      if (uv != nullptr) b.put(' ').num((*uv)[i].x()).put(' ').num((*uv)[i].y());
      b.put('\n');
    }
  });
  w.put_items(ix.face_count(), [&](auto& b, std::size_t f) {
    const std::span<const int> corners = ix.face(f);
    if (binary) {
      b.raw(static_cast<std::uint8_t>(corners.size()));
      for (int c : corners) b.raw(static_cast<std::int32_t>(c));
    } else {
      b.num(corners.size());
      for (int c : corners) b.put(' ').num(c);
      b.put('\n');
    }
  });
  w.flush();
}

void write_stl(std::ostream& os, const SurfaceMesh& mesh, const Indexed& ix, bool binary) {
  BufferedWriter w(os);
  std::size_t triangles = 0;
  for (std::size_t f = 0; f < ix.face_count(); ++f)
    triangles += ix.face(f).size() >= 3 ? ix.face(f).size() - 2 : 0;
  if (binary) {
    std::string header = "binary STL written by mercator";
    header.resize(80, ' ');
    w.put(header).raw(static_cast<std::uint32_t>(triangles));
  } else {
    w.put("solid mercator\n");
  }
  for (std::size_t i = 0; i < ix.face_count(); ++i) {
    const std::span<const int> f = ix.face(i);
    for (std::size_t k = 1; k + 1 < f.size(); ++k) {  // fan for polygons
      const Point3 p[3] = {mesh.point(ix.vertices[f[0]]), mesh.point(ix.vertices[f[k]]),
                           mesh.point(ix.vertices[f[k + 1]])};
      Vector3 n = CGAL::cross_product(p[1] - p[0], p[2] - p[0]);
      const double len = std::sqrt(n.squared_length());
      if (len > 0) n = n / len;
      if (binary) {
        w.raw(static_cast<float>(n.x()))
            .raw(static_cast<float>(n.y()))
            .raw(static_cast<float>(n.z()));
        for (const Point3& q : p) {
          w.raw(static_cast<float>(q.x()))
              .raw(static_cast<float>(q.y()))
              .raw(static_cast<float>(q.z()));
        }
        w.raw(std::uint16_t{0});
      } else {
        w.put("facet normal ").num(n.x()).put(' ').num(n.y()).put(' ').num(n.z());
        w.put("\n outer loop\n");
        for (const Point3& q : p) {
          w.put("  vertex ").num(q.x()).put(' ').num(q.y()).put(' ').num(q.z()).put('\n');
        }
        w.put(" endloop\nendfacet\n");
      }
    }
  }
  if (!binary) w.put("endsolid mercator\n");
  w.flush();
}

}  // namespace

void write_mesh(const std::filesystem::path& path, const SurfaceMesh& mesh,
                const WriteMeshOptions& options) {
  const MeshFormat format = mesh_format_from_path(path);
  if (options.uv != nullptr && options.uv->size() != mesh.number_of_vertices()) {
    throw InputError(path.string() + ": " + std::to_string(options.uv->size()) +
                     " UVs given for a mesh with " + std::to_string(mesh.number_of_vertices()) +
                     " vertices; pass one per vertex");
  }
  if (options.uv != nullptr) {
    for (std::size_t i = 0; i < options.uv->size(); ++i) {
      if (!(*options.uv)[i].allFinite()) {
        throw InputError(path.string() + ": UV of vertex " + std::to_string(i) + " is not finite");
      }
    }
  }
  if (options.corner_uv != nullptr) {
    if (options.uv != nullptr)
      throw InputError(path.string() + ": give per-vertex or per-corner UVs, not both");
    if (format != MeshFormat::obj)
      throw InputError(path.string() +
                       ": per-corner UVs (texture seams) can only be written to OBJ files");
    if (options.corner_uv->size() != mesh.number_of_faces())
      throw InputError(path.string() + ": " + std::to_string(options.corner_uv->size()) +
                       " corner UV triples given for a mesh with " +
                       std::to_string(mesh.number_of_faces()) + " faces; pass one per face");
    for (std::size_t f = 0; f < options.corner_uv->size(); ++f)
      for (const Vec2& t : (*options.corner_uv)[f])
        if (!t.allFinite())
          throw InputError(path.string() + ": a corner UV of face " + std::to_string(f) +
                           " is not finite");
  }
  const Indexed ix = index_mesh(mesh);
  if (options.corner_uv != nullptr) {
    for (std::size_t f = 0; f < ix.face_count(); ++f)
      if (ix.face(f).size() != 3)
        throw InputError(path.string() + ": face " + std::to_string(f) +
                         " is not a triangle; per-corner UVs need a triangle mesh");
  }
  switch (format) {
    case MeshFormat::off:
      write_file_atomically(path, [&](std::ostream& os) {
        write_off(os, mesh, ix);
        check_stream(os, path);
      });
      break;
    case MeshFormat::obj: {
      std::string mtl_name;
      if (!options.texture_image.empty()) {
        std::filesystem::path mtl = path;
        mtl.replace_extension(".mtl");
        mtl_name = mtl.filename().string();
        write_file_atomically(mtl, [&](std::ostream& os) {
          os << "# written by mercator\nnewmtl material0\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\n"
                "illum 1\nmap_Kd "
             << options.texture_image << '\n';
          check_stream(os, mtl);
        });
      }
      write_file_atomically(path, [&](std::ostream& os) {
        write_obj(os, mesh, ix, options.uv, options.corner_uv, mtl_name);
        check_stream(os, path);
      });
      break;
    }
    case MeshFormat::ply:
      write_file_atomically(
          path,
          [&](std::ostream& os) {
            write_ply(os, mesh, ix, options.uv, options.binary, path);
            check_stream(os, path);
          },
          options.binary);
      break;
    case MeshFormat::stl:
      write_file_atomically(
          path,
          [&](std::ostream& os) {
            write_stl(os, mesh, ix, options.binary);
            check_stream(os, path);
          },
          options.binary);
      break;
  }
}

}  // namespace mercator
