// Internal: the ordered Delaunay neighbourhood of one point (thesis 2.2.1, Fig. 2.3).
#pragma once

#include <mercator/core/surface_mesh.hpp>
#include <mercator/points/neighbourhoods.hpp>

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

//! The largest angular gap between consecutive neighbours in E around v' in their
//! least-squares plane, per point (2 pi for fewer than 3 neighbours): boundary_points compares
//! it against its min_gap; one pass serves both the 0.7 pi candidates and the strict hull test.
[[nodiscard]] std::vector<double> largest_angular_gaps(std::span<const Vec3> points,
                                                       const Neighbourhoods& graph);

}  // namespace mercator::points_detail
