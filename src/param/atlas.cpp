// Patch maps and the texture atlas (thesis 1.4). Placeholder until implemented.
#include <mercator/error.hpp>
#include <mercator/param/atlas.hpp>

namespace mercator {

Atlas build_atlas(const SurfaceMesh&, const AtlasOptions&) {
  throw SolverError("build_atlas is not implemented yet");
}

Atlas build_atlas(const SurfaceMesh&, const BaseMesh&, const AtlasOptions&) {
  throw SolverError("build_atlas is not implemented yet");
}

}  // namespace mercator
