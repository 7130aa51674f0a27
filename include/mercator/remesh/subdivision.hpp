//! \file subdivision.hpp
//! Loop subdivision (each level: 1-to-4 split of every triangle, Loop's smoothing masks).
//! Used to make large benchmark meshes; the subdivision-connectivity remeshing of thesis 3.2
//! builds on the same 1-to-4 split.
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <cstddef>

namespace mercator {

struct LoopSubdivisionOptions {
  int levels = 1;  //!< number of 1-to-4 refinements; faces grow by 4^levels
};

struct SubdivisionStats {
  std::size_t vertices_before = 0, faces_before = 0;
  std::size_t vertices_after = 0, faces_after = 0;
  double seconds = 0.0;
};

//! Refines `mesh` in place. Topology (genus, boundary loops) is unchanged.
//! \throw InputError if levels < 0 or > 8, or the mesh has a non-triangle face.
SubdivisionStats loop_subdivide(SurfaceMesh& mesh, const LoopSubdivisionOptions& options = {});

}  // namespace mercator
