// Format dispatch of the mesh readers (the parsers are in read_*.cpp).
#include <mercator/io/mesh_io.hpp>

#include "io/detail/readers.hpp"
#include "io/detail/text.hpp"

namespace mercator {

MeshFormat mesh_format_from_path(const std::filesystem::path& path) {
  const std::string ext = io_detail::to_lower(path.extension().string());
  if (ext == ".off") return MeshFormat::off;
  if (ext == ".obj") return MeshFormat::obj;
  if (ext == ".ply") return MeshFormat::ply;
  if (ext == ".stl") return MeshFormat::stl;
  throw InputError(path.string() + ": unknown mesh format '" + ext +
                   "'; use .off, .obj, .ply or .stl");
}

MeshFileContent read_mesh_file_from_buffer(std::string_view data, MeshFormat format,
                                           const std::string& name) {
  bool blank = true;
  for (char c : data) {
    if (!io_detail::is_space(c)) {
      blank = false;
      break;
    }
  }
  if (blank) io_detail::fail(name, "empty file");
  switch (format) {
    case MeshFormat::off:
      return io_detail::parse_off(data, name);
    case MeshFormat::obj:
      return io_detail::parse_obj(data, name);
    case MeshFormat::ply:
      return io_detail::parse_ply(data, name);
    case MeshFormat::stl:
      return io_detail::parse_stl(data, name);
  }
  io_detail::fail(name, "unknown mesh format");
}

MeshFileContent read_mesh_file(const std::filesystem::path& path) {
  const MeshFormat format = mesh_format_from_path(path);
  const io_detail::FileBytes bytes = io_detail::read_file_bytes(path);
  return read_mesh_file_from_buffer(bytes.view(), format, path.string());
}

}  // namespace mercator
