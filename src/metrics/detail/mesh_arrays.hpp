// Internal helpers of the metrics module: uv checks and boundary loops as vertex ids.
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <vector>

namespace mercator::metrics_detail {

//! \throw InputError if uv.size() differs from the vertex count or a uv is not finite.
void check_uv(const SurfaceMesh& mesh, const std::vector<Vec2>& uv);

//! Boundary loops as vertex ids, oriented so that the mesh lies to their left.
[[nodiscard]] std::vector<std::vector<int>> boundary_loops_left(const SurfaceMesh& mesh);

}  // namespace mercator::metrics_detail
