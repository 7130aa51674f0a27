//! \file mesh_io.hpp
//! Reading and writing triangle meshes: OFF, OBJ, PLY (ascii, binary), STL (ascii, binary).
#pragma once

#include <mercator/core/polygon_soup.hpp>
#include <mercator/core/surface_mesh.hpp>

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mercator {

//! Formats, chosen by file extension (case-insensitive): .off .obj .ply .stl
enum class MeshFormat { off, obj, ply, stl };

//! \throw InputError naming the file when the extension is unknown.
[[nodiscard]] MeshFormat mesh_format_from_path(const std::filesystem::path& path);

//! The raw content of a mesh file: polygons already triangulated, nothing repaired yet.
struct MeshFileContent {
  PolygonSoup soup;
  std::vector<Vec2> uv;  //!< per soup point when the file has them (OBJ vt, PLY u v)
  //! OBJ with UV seams (a vertex used with different `vt`): one UV per corner of each soup
  //! triangle, in the triangle's corner order; empty otherwise.
  std::vector<std::array<Vec2, 3>> corner_uv;
  std::size_t polygons_triangulated = 0;  //!< faces with more than three corners
  std::vector<std::string> warnings;
};

//! Parses a file without repairing anything. Polygons with more than three corners are
//! triangulated by ear clipping in their best-fit plane (fanned beyond 512 corners). OBJ `vt`
//! become per-vertex UVs when every face corner has one (a vertex used with several different
//! `vt` keeps the first); with such UV seams corner_uv keeps every corner's `vt` as well. STL
//! corners are one point per facet corner, unmerged.
//! A file without faces is returned as it is (read_mesh rejects it).
//! \throw IOError if the file is missing, a directory, or unreadable;
//!        InputError (message names the file and the problem) if it is empty, truncated,
//!        malformed, has NaN/Inf coordinates, negative counts or out-of-range indices.
[[nodiscard]] MeshFileContent read_mesh_file(const std::filesystem::path& path);

//! Parses file content already in memory, as read_mesh_file does; `name` is the file name used
//! in messages. Never allocates much more than a small multiple of data.size().
//! \throw InputError as read_mesh_file.
[[nodiscard]] MeshFileContent read_mesh_file_from_buffer(std::string_view data, MeshFormat format,
                                                         const std::string& name);

struct ReadMeshResult {
  SurfaceMesh mesh;
  std::vector<Vec2> uv;  //!< per mesh vertex, empty if the file had none; with
                         //!< UV seams the first `vt` of each vertex
  //! OBJ with UV seams only (else empty): one UV per face corner, indexed like mesh.faces(),
  //! corner k of face f the k-th vertex from source(halfedge(f)), as WriteMeshOptions::corner_uv.
  std::vector<std::array<Vec2, 3>> corner_uv;
  ValidationReport validation;        //!< problems of the file content before repair
  RepairReport repairs;               //!< what was changed to make it a manifold mesh
  std::vector<std::string> warnings;  //!< reader warnings + repair warnings
};

//! read_mesh_file + validate + build_mesh (STL: coincident vertices merged).
//! \throw as read_mesh_file; InputError for a file with zero faces.
[[nodiscard]] ReadMeshResult read_mesh(const std::filesystem::path& path);

struct WriteMeshOptions {
  const std::vector<Vec2>* uv =
      nullptr;  //!< per-vertex UVs: OBJ `vt`, PLY `u v` (ignored by OFF, STL)
  //! OBJ only, instead of `uv`: one UV per face corner (texture atlases, seams), indexed like
  //! mesh.faces() in order; corner k of face f is the k-th vertex of FlatMesh::triangles (the
  //! source of halfedge(f) first, then along the face). Triangle meshes only. Equal (vertex, UV)
  //! pairs share one `vt`.
  const std::vector<std::array<Vec2, 3>>* corner_uv = nullptr;
  std::string texture_image;  //!< OBJ only: write OUT.mtl next to OUT.obj with map_Kd set to this
                              //!< file name (relative to the OBJ's folder)
  bool binary = false;        //!< PLY and STL: binary little-endian instead of ascii
};

//! Writes atomically (temporary file + rename), format by extension, numbers in the shortest
//! form that reads back to the same double. `uv` is indexed like mesh.vertices() in order.
//! \throw IOError on failure (an existing file at `path` is left untouched);
//!        InputError if the extension is unknown, uv is given with the wrong size or non-finite
//!        values, or (PLY) a face has more than 255 corners; corner_uv with uv, with another
//!        format than OBJ, with the wrong size, non-finite values, or a face that is no triangle.
void write_mesh(const std::filesystem::path& path, const SurfaceMesh& mesh,
                const WriteMeshOptions& options = {});

}  // namespace mercator
