// Base mesh by half-edge collapses (thesis 1.4). Placeholder until implemented.
#include <mercator/error.hpp>
#include <mercator/param/atlas.hpp>

namespace mercator {

BaseMesh simplify_to_base_mesh(const SurfaceMesh&, const BaseMeshOptions&) {
  throw SolverError("simplify_to_base_mesh is not implemented yet");
}

BaseMesh base_mesh_from_mesh(const SurfaceMesh&, const SurfaceMesh&) {
  throw SolverError("base_mesh_from_mesh is not implemented yet");
}

}  // namespace mercator
