// The one-to-four split of thesis Fig. 3.5 on flat triangle lists.
#pragma once

#include <array>
#include <span>
#include <vector>

namespace mercator::remesh_detail {

//! One dyadic refinement. Triangle t = (v1, v2, v3) with edge midpoints w1 (of v2 v3), w2 (of
//! v3 v1), w3 (of v1 v2) becomes, in this order, children 4t .. 4t+3:
//!   (v1, w3, w2), (w3, v2, w1), (w2, w1, v3), (w1, w2, w3)   (orientation kept).
//! New vertices are numbered from num_vertices on, in order of first appearance.
struct Split {
  std::vector<int> triangles;               //!< 4x the input, 3 ids each
  std::vector<std::array<int, 2>> parents;  //!< per new vertex: the edge it splits, directed as
                                            //!< in the first triangle that has it
  std::vector<unsigned char> on_boundary;   //!< per new vertex: the edge has one triangle
};
[[nodiscard]] Split split_one_to_four(int num_vertices, std::span<const int> triangles);

//! Barycentric coordinates of the corners of child c (0..3) in its parent triangle.
[[nodiscard]] std::array<std::array<double, 3>, 3> child_corners(int c);

}  // namespace mercator::remesh_detail
