// Internal: a nanoflann k-d tree over a span of Vec3 (thesis 2.2.1 neighbourhood queries).
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <tbb/parallel_invoke.h>
#include <nanoflann.hpp>

#include <algorithm>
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

//! A static 3D k-d tree; the points must outlive it. Built as nanoflann's buildIndex builds it
//! (the same splits, nodes and leaf order), its upper subtrees on parallel tasks.
class KdTree {
 public:
  explicit KdTree(std::span<const Vec3> points)
      : adaptor_{points},
        pools_(std::make_unique<nanoflann::PooledAllocator[]>(std::size_t{2} << kParallelDepth)),
        index_(std::make_unique<Index>(
            3, adaptor_,
            nanoflann::KDTreeSingleIndexAdaptorParams(
                16, nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex))) {
    build();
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
  using NodePtr = Index::NodePtr;
  using Node = Index::Node;
  using BoundingBox = Index::BoundingBox;
  using Offset = Index::Offset;
  //! Subtrees of depth up to this are built on their own tasks, each deeper subtree on one.
  static constexpr int kParallelDepth = 6;
  //! Ranges of fewer points than this are built on the calling thread.
  static constexpr Offset kParallelPoints = 20000;

  //! nanoflann's buildIndex with divide in place of divideTree.
  void build() {
    Index& ix = *index_;
    ix.m_size = ix.m_size_at_index_build = adaptor_.points.size();
    ix.init_vind();
    if (ix.m_size == 0) return;
    ix.computeBoundingBox(ix.root_bbox);
    ix.root_node = divide(0, ix.m_size, ix.root_bbox, 1, 0);
  }

  //! nanoflann's divideTree over vAcc[left, right): node `heap` (root 1, children 2h and 2h + 1)
  //! at `depth` takes its nodes from pools_[heap], so that no two tasks share an allocator; below
  //! kParallelDepth a subtree stays in its root's pool.
  NodePtr divide(Offset left, Offset right, BoundingBox& bbox, std::size_t heap, int depth) {
    Index& ix = *index_;
    NodePtr node = pools_[heap].template allocate<Node>();
    if (right - left <= static_cast<Offset>(ix.m_leaf_max_size)) {
      node->child1 = node->child2 = nullptr;
      node->node_type.lr.left = left;
      node->node_type.lr.right = right;
      for (int i = 0; i < 3; ++i) bbox[i].low = bbox[i].high = ix.dataset_get(ix, ix.vAcc[left], i);
      for (Offset k = left + 1; k < right; ++k)
        for (int i = 0; i < 3; ++i) {
          const double x = ix.dataset_get(ix, ix.vAcc[k], i);
          if (bbox[i].low > x) bbox[i].low = x;
          if (bbox[i].high < x) bbox[i].high = x;
        }
      return node;
    }
    Offset idx = 0;
    typename Index::Dimension cutfeat = 0;
    double cutval = 0.0;
    ix.middleSplit_(ix, left, right - left, idx, cutfeat, cutval, bbox);
    node->node_type.sub.divfeat = cutfeat;
    BoundingBox left_bbox(bbox), right_bbox(bbox);
    left_bbox[cutfeat].high = cutval;
    right_bbox[cutfeat].low = cutval;
    const bool split = depth < kParallelDepth;
    const std::size_t left_heap = split ? 2 * heap : heap, right_heap = split ? 2 * heap + 1 : heap;
    const auto build_left = [&] {
      node->child1 = divide(left, left + idx, left_bbox, left_heap, depth + 1);
    };
    const auto build_right = [&] {
      node->child2 = divide(left + idx, right, right_bbox, right_heap, depth + 1);
    };
    if (split && right - left >= kParallelPoints) {
      tbb::parallel_invoke(build_left, build_right);
    } else {
      build_left();
      build_right();
    }
    node->node_type.sub.divlow = left_bbox[cutfeat].high;
    node->node_type.sub.divhigh = right_bbox[cutfeat].low;
    for (int i = 0; i < 3; ++i) {
      bbox[i].low = std::min(left_bbox[i].low, right_bbox[i].low);
      bbox[i].high = std::max(left_bbox[i].high, right_bbox[i].high);
    }
    return node;
  }

  PointSpanAdaptor adaptor_;
  std::unique_ptr<nanoflann::PooledAllocator[]> pools_;  // the tree's nodes (see divide)
  std::unique_ptr<Index> index_;
};

}  // namespace mercator::points_detail
