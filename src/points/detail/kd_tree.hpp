// Internal: a nanoflann k-d tree over a span of Vec3 (thesis 2.2.1 neighbourhood queries).
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <nanoflann.hpp>

#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

namespace mercator::points_detail {

//! nanoflann's dataset adaptor over a span of points.
struct PointSpanAdaptor {
  std::span<const Vec3> points;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return points.size(); }
  [[nodiscard]] double kdtree_get_pt(std::size_t i, std::size_t dim) const {
    return points[i][static_cast<Eigen::Index>(dim)];
  }
  template <class Box>
  bool kdtree_get_bbox(Box& /*unused*/) const {
    return false;
  }
};

//! A static 3D k-d tree; the points must outlive it.
class KdTree {
 public:
  explicit KdTree(std::span<const Vec3> points)
      : adaptor_{points},
        index_(
            std::make_unique<Index>(3, adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(16))) {
    index_->buildIndex();
  }

  //! The `count` nearest points to q (q itself included when it is a data point), nearest first.
  void nearest(const Vec3& q, int count, std::vector<std::uint32_t>& ids,
               std::vector<double>& squared_distances) const {
    ids.resize(static_cast<std::size_t>(count));
    squared_distances.resize(static_cast<std::size_t>(count));
    const std::size_t found = index_->knnSearch(q.data(), static_cast<std::size_t>(count),
                                                ids.data(), squared_distances.data());
    ids.resize(found);
    squared_distances.resize(found);
  }

  //! The point ids in the tree's leaf order: consecutive ids lie in the same or neighbouring
  //! leaves, so queries made in this order touch the same nodes and points (cache-friendly).
  [[nodiscard]] const std::vector<std::uint32_t>& leaf_order() const { return index_->vAcc; }

  //! Every point with |p - q|^2 < squared_radius, unsorted.
  void within(const Vec3& q, double squared_radius,
              std::vector<std::pair<std::uint32_t, double>>& hits) const {
    hits.clear();
    nanoflann::SearchParams params;
    params.sorted = false;
    index_->radiusSearch(q.data(), squared_radius, hits, params);
  }

 private:
  using Index =
      nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointSpanAdaptor>,
                                          PointSpanAdaptor, 3, std::uint32_t>;
  PointSpanAdaptor adaptor_;
  std::unique_ptr<Index> index_;
};

}  // namespace mercator::points_detail
