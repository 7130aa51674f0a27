#include <mercator/error.hpp>
#include <mercator/remesh/subdivision.hpp>

#include <CGAL/boost/graph/helpers.h>
#include <CGAL/subdivision_method_3.h>

#include <chrono>
#include <string>

namespace mercator {

SubdivisionStats loop_subdivide(SurfaceMesh& mesh, const LoopSubdivisionOptions& options) {
  if (options.levels < 0 || options.levels > 8)
    throw InputError("Loop subdivision levels must be in 0..8, got " +
                     std::to_string(options.levels));
  if (!CGAL::is_triangle_mesh(mesh))
    throw InputError("Loop subdivision needs a triangle mesh; triangulate the faces first");
  const auto start = std::chrono::steady_clock::now();
  SubdivisionStats stats;
  stats.vertices_before = mesh.number_of_vertices();
  stats.faces_before = mesh.number_of_faces();
  if (options.levels > 0)
    CGAL::Subdivision_method_3::Loop_subdivision(
        mesh, CGAL::parameters::number_of_iterations(options.levels));
  stats.vertices_after = mesh.number_of_vertices();
  stats.faces_after = mesh.number_of_faces();
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

}  // namespace mercator
