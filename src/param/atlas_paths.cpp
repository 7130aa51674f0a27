// Surface paths of the base edges (thesis 1.4, Fig. 1.38, 1.39). Placeholder until implemented.
#include <mercator/error.hpp>
#include <mercator/param/atlas.hpp>

namespace mercator {

SurfacePaths trace_surface_paths(const SurfaceMesh&, const BaseMesh&, const SurfacePathsOptions&) {
  throw SolverError("trace_surface_paths is not implemented yet");
}

}  // namespace mercator
