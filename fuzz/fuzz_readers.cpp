// libFuzzer target for the mesh readers: every input is parsed as OFF, OBJ, PLY and STL from
// memory. The only exception allowed out of a parser is InputError; anything else (another
// exception, a sanitizer report, a hang, a huge allocation) is a bug.
// Build and run: `make fuzz` (clang, -fsanitize=fuzzer,address,undefined).
#include <mercator/core/polygon_soup.hpp>
#include <mercator/error.hpp>
#include <mercator/io/mesh_io.hpp>

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  for (const auto format : {mercator::MeshFormat::off, mercator::MeshFormat::obj,
                            mercator::MeshFormat::ply, mercator::MeshFormat::stl}) {
    try {
      mercator::MeshFileContent content =
          mercator::read_mesh_file_from_buffer(bytes, format, "fuzz-input");
      // Whatever parses must be consistent: indices in range, UVs one per point.
      const std::size_t n = content.soup.points.size();
      for (const auto& t : content.soup.triangles) {
        for (const int v : t) {
          if (v < 0 || static_cast<std::size_t>(v) >= n) __builtin_trap();
        }
      }
      if (!content.uv.empty() && content.uv.size() != n) __builtin_trap();
      // And it must go through validation and the repairing build like read_mesh does.
      if (!content.soup.triangles.empty() && content.soup.triangles.size() < 20000) {
        (void)mercator::validate(content.soup);
        mercator::BuildMeshOptions options;
        options.merge_coincident_vertices = format == mercator::MeshFormat::stl;
        (void)mercator::build_mesh(std::move(content.soup), options);
      }
    } catch (const mercator::InputError&) {
      // expected for malformed input
    }
  }
  return 0;
}
