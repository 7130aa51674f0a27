// One-to-four split (thesis Fig. 3.5, 3.6).
#include "remesh/detail/split.hpp"

#include <algorithm>
#include <cstdint>

namespace mercator::remesh_detail {

Split split_one_to_four(int num_vertices, std::span<const int> triangles) {
  const std::size_t nt = triangles.size() / 3;
  // Every half edge as (min, max, triangle * 3 + edge), sorted: equal keys are one edge.
  struct HalfEdge {
    std::uint64_t key;
    std::uint32_t slot;
  };
  std::vector<HalfEdge> half(3 * nt);
  for (std::size_t t = 0; t < nt; ++t)
    for (int e = 0; e < 3; ++e) {
      // edge e is opposite corner e: (v[e+1], v[e+2])
      const std::uint64_t a = static_cast<std::uint32_t>(triangles[3 * t + (e + 1) % 3]);
      const std::uint64_t b = static_cast<std::uint32_t>(triangles[3 * t + (e + 2) % 3]);
      half[3 * t + e] = {std::min(a, b) << 32 | std::max(a, b),
                         static_cast<std::uint32_t>(3 * t + e)};
    }
  std::sort(half.begin(), half.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.key != y.key ? x.key < y.key : x.slot < y.slot;
  });
  std::vector<int> mid(3 * nt, -1);
  Split s;
  // Number the midpoints in order of first appearance (smallest slot of each edge): collect the
  // edges with their first slot, then sort by it.
  std::vector<std::array<std::uint32_t, 3>> edges;  // first slot, begin, end in `half`
  for (std::size_t i = 0; i < half.size();) {
    std::size_t j = i + 1;
    while (j < half.size() && half[j].key == half[i].key) ++j;
    edges.push_back({half[i].slot, static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
    i = j;
  }
  std::sort(edges.begin(), edges.end());
  s.parents.reserve(edges.size());
  s.on_boundary.reserve(edges.size());
  for (const auto& e : edges) {
    const int id = num_vertices + static_cast<int>(s.parents.size());
    const std::uint32_t t = e[0] / 3, k = e[0] % 3;
    s.parents.push_back({triangles[3 * t + (k + 1) % 3], triangles[3 * t + (k + 2) % 3]});
    s.on_boundary.push_back(e[2] - e[1] == 1 ? 1 : 0);
    for (std::uint32_t i = e[1]; i < e[2]; ++i) mid[half[i].slot] = id;
  }
  s.triangles.resize(12 * nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const int v1 = triangles[3 * t], v2 = triangles[3 * t + 1], v3 = triangles[3 * t + 2];
    const int w1 = mid[3 * t], w2 = mid[3 * t + 1], w3 = mid[3 * t + 2];
    const int c[12] = {v1, w3, w2, w3, v2, w1, w2, w1, v3, w1, w2, w3};
    std::copy(c, c + 12, s.triangles.begin() + 12 * t);
  }
  return s;
}

std::array<std::array<double, 3>, 3> child_corners(int c) {
  constexpr double h = 0.5;
  // corners of v1, v2, v3, w1, w2, w3 in the parent
  static const std::array<double, 3> v1{1, 0, 0}, v2{0, 1, 0}, v3{0, 0, 1}, w1{0, h, h},
      w2{h, 0, h}, w3{h, h, 0};
  switch (c) {
    case 0:
      return {v1, w3, w2};
    case 1:
      return {w3, v2, w1};
    case 2:
      return {w2, w1, v3};
    default:
      return {w1, w2, w3};
  }
}

}  // namespace mercator::remesh_detail
