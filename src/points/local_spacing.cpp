// A point's local spacing and plane from its nearest neighbours in E (thesis 2.2.1's N_v).
#include "points/detail/local_spacing.hpp"

#include <mercator/error.hpp>
#include <mercator/param/boundary.hpp>

#include "core/parallel.hpp"

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

namespace mercator::points_detail {

LocalFrames local_frames(std::span<const Vec3> points, const Neighbourhoods& graph, bool normals) {
  const int n = graph.size();
  if (static_cast<std::size_t>(n) != points.size())
    throw InputError("local_frames: the neighbourhoods have " + std::to_string(n) + " rows for " +
                     std::to_string(points.size()) + " points; build them on the same points");
  LocalFrames frames{std::vector<double>(points.size(), 0.0), {}};
  if (normals) frames.normal.assign(points.size(), Vec3::UnitZ());
  struct Scratch {
    std::vector<std::pair<double, int>> by_distance;  // (squared distance, id)
    std::vector<Vec3> near;
  };
  tbb::enumerable_thread_specific<Scratch> scratch;
  core_detail::for_range(
      n,
      [&](const tbb::blocked_range<int>& range) {
        Scratch& s = scratch.local();
        for (int v = range.begin(); v < range.end(); ++v) {
          const std::span<const int> row = graph.of(v);
          if (row.empty()) continue;
          s.by_distance.clear();
          for (const int w : row)
            s.by_distance.emplace_back((points[w] - points[v]).squaredNorm(), w);
          const auto count = std::min<std::size_t>(kSpacingNeighbours, row.size());
          std::nth_element(s.by_distance.begin(), s.by_distance.begin() + (count - 1),
                           s.by_distance.end());
          double sum = 0.0;
          for (std::size_t i = 0; i < count; ++i) sum += std::sqrt(s.by_distance[i].first);
          frames.spacing[v] = sum / double(count);
          if (!normals) continue;
          s.near.assign(1, points[v]);
          for (std::size_t i = 0; i < count; ++i) s.near.push_back(points[s.by_distance[i].second]);
          frames.normal[v] = fit_plane(s.near).normal;
        }
      },
      1024);
  return frames;
}

}  // namespace mercator::points_detail
