// uv checks and boundary loops for the metrics.
#include "metrics/detail/mesh_arrays.hpp"

#include <mercator/error.hpp>

#include <cmath>
#include <string>

namespace mercator::metrics_detail {

namespace {

void check_no_garbage(const SurfaceMesh& mesh) {
  if (mesh.has_garbage()) {
    throw InputError(
        "metrics: the mesh has removed elements; call collect_garbage() before measuring");
  }
}

}  // namespace

void check_uv(const SurfaceMesh& mesh, const std::vector<Vec2>& uv) {
  check_no_garbage(mesh);
  if (uv.size() != mesh.number_of_vertices()) {
    throw InputError("metrics: got " + std::to_string(uv.size()) + " uv points for a mesh of " +
                     std::to_string(mesh.number_of_vertices()) +
                     " vertices; give one uv point per vertex, indexed like the mesh");
  }
  for (std::size_t v = 0; v < uv.size(); ++v) {
    if (!std::isfinite(uv[v].x()) || !std::isfinite(uv[v].y())) {
      throw InputError("metrics: uv of vertex " + std::to_string(v) +
                       " is not finite; the parameterization failed there");
    }
  }
}

std::vector<std::vector<int>> boundary_loops_left(const SurfaceMesh& mesh) {
  check_no_garbage(mesh);
  std::vector<std::vector<int>> loops;
  std::vector<char> visited(mesh.number_of_halfedges(), 0);
  for (Halfedge h : mesh.halfedges()) {
    if (!mesh.is_border(h) || visited[h.idx()]) continue;
    // A border halfedge has the mesh on its right; walking the loop and reversing puts it left.
    std::vector<int> loop;
    Halfedge g = h;
    do {
      visited[g.idx()] = 1;
      loop.push_back(int(mesh.target(g).idx()));
      g = mesh.next(g);
    } while (g != h && !visited[g.idx()]);
    std::reverse(loop.begin(), loop.end());
    loops.push_back(std::move(loop));
  }
  return loops;
}

}  // namespace mercator::metrics_detail
