// Internal: spherical topology by partition into disc patches over a base mesh (thesis 2.2.3).
#pragma once

#include <mercator/param/weights.hpp>
#include <mercator/points/neighbourhoods.hpp>

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace mercator::points_detail {

struct SphereOptions {
  //! Base vertices as point ids: four for a tetrahedron, or the vertices of `base_triangles`;
  //! empty: chosen automatically (farthest points in E, seeded).
  std::vector<int> base_ids;
  //! A base mesh over point ids (closed, any genus the implementation supports); empty: the
  //! tetrahedron on base_ids.
  std::vector<std::array<int, 3>> base_triangles;
  Weights weights = Weights::shape_preserving;
  std::uint64_t seed = 1;
};

struct SphereTriangulation {
  std::vector<std::array<int, 3>> triangles;  //!< closed, consistently oriented, every point used
  std::vector<int> base_ids;                  //!< the base vertices used
  int patches = 0;
  std::vector<std::string> warnings;
};

//! Paths between base vertices by Dijkstra in E, the partition by growing the paths and
//! regrowing (Fig. 2.9, 2.10, 2.14), each patch by triangulate_disc_patch, merged along the paths.
//! \throw TopologyError / InputError naming the problem and the fix.
[[nodiscard]] SphereTriangulation triangulate_sphere(std::span<const Vec3> points,
                                                     const Neighbourhoods& graph,
                                                     const SphereOptions& options);

}  // namespace mercator::points_detail
