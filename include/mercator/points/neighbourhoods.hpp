//! \file neighbourhoods.hpp
//! Local neighbourhoods of a point cloud and its connectivity graph E (thesis 2.2.1).
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <cstdint>
#include <numbers>
#include <span>
#include <vector>

namespace mercator {

enum class NeighbourhoodKind {
  knn,        //!< the k nearest points (thesis 2.2.1)
  ball,       //!< every point within `radius`
  automatic,  //!< chosen from the local density (the result says what was chosen)
};

struct NeighbourhoodOptions {
  NeighbourhoodKind kind = NeighbourhoodKind::automatic;
  int k = 10;           //!< knn: neighbours per point
  double radius = 0.0;  //!< ball: search radius in data units
};

//! The connectivity graph E: symmetric (w in N_v <=> v in N_w), no self loops, as CSR.
struct Neighbourhoods {
  std::vector<int> offsets;  //!< size points + 1
  std::vector<int> ids;      //!< neighbours of v: ids[offsets[v] .. offsets[v + 1])
  NeighbourhoodKind kind = NeighbourhoodKind::knn;  //!< what was used (never automatic)
  int k = 0;                                        //!< knn: the k used
  double radius = 0.0;                              //!< ball: the radius used
  //! connected components of E (graph_components' count; 1: connected), as build_neighbourhoods
  //! counts them; 0 in a graph made otherwise (not counted)
  int components = 0;

  [[nodiscard]] int size() const { return offsets.empty() ? 0 : int(offsets.size()) - 1; }
  [[nodiscard]] std::span<const int> of(int v) const {
    return {ids.data() + offsets[v], ids.data() + offsets[v + 1]};
  }
};

//! Builds N_v for every point (nanoflann) and symmetrizes it into E; each row sorted by id.
//! automatic: the k nearest points (k adapts to the local density, thesis 2.2.1), k = options.k,
//! raised to 15, 20, 30 while E is disconnected.
//! \throw InputError on fewer than 4 points, non-finite coordinates, k < 3 or radius <= 0.
[[nodiscard]] Neighbourhoods build_neighbourhoods(std::span<const Vec3> points,
                                                  const NeighbourhoodOptions& options = {});

//! Connected components of E: component id per point (0, 1, ... by smallest point id).
[[nodiscard]] std::vector<int> graph_components(const Neighbourhoods& graph, int* count = nullptr);

//! Ordered Delaunay neighbourhoods N'_v (thesis 2.2.1, Fig. 2.3): v and its neighbours in E are
//! projected into their least-squares plane, and N'_v are the neighbours of v' in the 2D Delaunay
//! triangulation of the projection, in angular order around v' (the orientation of the plane, so
//! the sense of the order, is arbitrary per point; the weights do not depend on it).
struct DelaunayNeighbourhoods {
  std::vector<int> offsets;  //!< size points + 1
  std::vector<int> ids;      //!< N'_v: ids[offsets[v] .. offsets[v + 1]), in angular order
  //! 1 where v' is on the convex hull of its local Delaunay triangulation: a boundary point by
  //! Floater-Reimers (thesis 2.2.2); its ring starts and ends at the gap.
  std::vector<std::uint8_t> open;

  [[nodiscard]] int size() const { return offsets.empty() ? 0 : int(offsets.size()) - 1; }
  [[nodiscard]] std::span<const int> of(int v) const {
    return {ids.data() + offsets[v], ids.data() + offsets[v + 1]};
  }
};

//! N'_v for every point over its neighbours in E. (The 2D Delaunay neighbours of v' are found as
//! the convex hull of the neighbours inverted about v' together with v' itself: circles through
//! v' become lines, so an empty circle through v' and w' is a supporting line of the hull.)
[[nodiscard]] DelaunayNeighbourhoods delaunay_neighbourhoods(std::span<const Vec3> points,
                                                             const Neighbourhoods& graph);

//! Boundary points by Floater-Reimers (thesis 2.2.2): v is a boundary point when v' lies on the
//! hull of its projected neighbourhood, i.e. the largest angle between consecutive neighbours
//! around v' is pi or more. Sampling jitter pushes many true boundary points slightly inside
//! their neighbours' hull, so the test here takes the largest angular gap of all neighbours in E
//! around v' (in their least-squares plane) against `min_gap` (default 0.7 pi; pi is the plain
//! hull test).
[[nodiscard]] std::vector<std::uint8_t> boundary_points(std::span<const Vec3> points,
                                                        const Neighbourhoods& graph,
                                                        double min_gap = 0.7 * std::numbers::pi);

}  // namespace mercator
