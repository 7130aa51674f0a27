// Internal: the ordered Delaunay neighbourhood of one point (thesis 2.2.1, Fig. 2.3).
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <span>
#include <vector>

namespace mercator::points_detail {

//! Reused buffers of delaunay_ring (one per thread).
struct RingScratch {
  std::vector<Vec3> local;
  std::vector<Vec2> inverted;
  std::vector<int> order, hull, candidate_of;
};

//! The Delaunay neighbours of v' among the projections of `candidates` into the least-squares
//! plane of v and the candidates, in angular order around v'; `ring` receives point ids.
//! \return true if v' lies on the convex hull of the projection (the ring is open; it then runs
//!         from one side of the gap to the other).
bool delaunay_ring(std::span<const Vec3> points, int v, std::span<const int> candidates,
                   std::vector<int>& ring, RingScratch& scratch);

}  // namespace mercator::points_detail
