//! \file neighbourhoods.hpp
//! Local neighbourhoods of a point cloud and its connectivity graph E (thesis 2.2.1).
#pragma once

#include <mercator/core/surface_mesh.hpp>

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
  int k = 0;                 //!< knn: the k used
  double radius = 0.0;       //!< ball: the radius used

  [[nodiscard]] int size() const { return offsets.empty() ? 0 : int(offsets.size()) - 1; }
  [[nodiscard]] std::span<const int> of(int v) const {
    return {ids.data() + offsets[v], ids.data() + offsets[v + 1]};
  }
};

//! Builds N_v for every point (nanoflann) and symmetrizes it into E.
//! \throw InputError on fewer than 4 points, non-finite coordinates, k < 3 or radius <= 0.
[[nodiscard]] Neighbourhoods build_neighbourhoods(std::span<const Vec3> points,
                                                  const NeighbourhoodOptions& options = {});

}  // namespace mercator
