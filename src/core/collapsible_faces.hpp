//! \file collapsible_faces.hpp
//! Triangles on flat arrays with each vertex's faces, for half-edge collapses: the atlas's base
//! mesh simplification (thesis 1.4.1) and the parameterization hierarchy (not public).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace mercator::core_detail {

//! Faces keep their index (and so their orientation and the input face they descend from); a
//! collapse of v into w renames v to w in v's faces and removes the one or two that hold both.
struct CollapsibleFaces {
  CollapsibleFaces(int num_vertices, std::vector<int> triangles)
      : tris(std::move(triangles)), vertex_faces(num_vertices) {
    const int nf = static_cast<int>(tris.size() / 3);
    alive.assign(nf, 1);
    live = nf;
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) vertex_faces[tris[3 * f + k]].push_back(f);
  }

  [[nodiscard]] const int* corners(int f) const { return &tris[3 * f]; }

  //! Collapses v into w; on_removed(x) for each corner x != v of a removed face (w included).
  template <class OnRemoved>
  void collapse(int v, int w, const OnRemoved& on_removed) {
    for (int f : vertex_faces[v]) {
      int* t = &tris[3 * f];
      if (t[0] == w || t[1] == w || t[2] == w) {
        alive[f] = 0;
        --live;
        for (int k = 0; k < 3; ++k) {
          if (t[k] == v) continue;
          auto& list = vertex_faces[t[k]];
          list.erase(std::find(list.begin(), list.end(), f));
          on_removed(t[k]);
        }
      } else {
        for (int k = 0; k < 3; ++k)
          if (t[k] == v) t[k] = w;
        vertex_faces[w].push_back(f);
      }
    }
    vertex_faces[v].clear();
  }

  //! The corners of the faces still alive, in face order.
  [[nodiscard]] std::vector<int> live_triangles() const {
    std::vector<int> out;
    out.reserve(3 * static_cast<std::size_t>(live));
    for (std::size_t f = 0; f < alive.size(); ++f)
      if (alive[f]) out.insert(out.end(), tris.begin() + 3 * f, tris.begin() + 3 * f + 3);
    return out;
  }

  std::vector<int> tris;                       //!< three corners per face
  std::vector<std::uint8_t> alive;             //!< per face
  std::vector<std::vector<int>> vertex_faces;  //!< live faces around each vertex
  int live = 0;                                //!< faces alive
};

}  // namespace mercator::core_detail
