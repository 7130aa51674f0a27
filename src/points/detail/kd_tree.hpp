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

//! A static 3D k-d tree; the points must outlive it. From kSplitPoints points on, the cloud is
//! split at the median of its bounding box's longest axis and each half gets its own nanoflann
//! index, the two built on parallel tasks (nanoflann builds one index serially); a query
//! searches its own half and the other only where the other half can be nearer.
class KdTree {
 public:
  //! Clouds from this size on are split in two halves (the build is ~0.4 s CPU at 1M points).
  static constexpr std::size_t kSplitPoints = 50000;

  explicit KdTree(std::span<const Vec3> points) {
    if (points.size() < kSplitPoints) {
      halves_[0] = std::make_unique<Half>(points);
      halves_[0]->index->buildIndex();
      return;
    }
    split_in_halves(points);
  }

  //! The `count` nearest points to q (q itself included when it is a data point), nearest first.
  void nearest(const Vec3& q, int count, std::vector<std::uint32_t>& ids,
               std::vector<double>& squared_distances) const {
    const auto wanted = static_cast<std::size_t>(std::max(count, 0));
    const int own = side_of(q);
    halves_[own]->nearest(q, wanted, ids, squared_distances);
    if (!halves_[1]) return;
    const double gap = q[axis_] - split_;
    if (wanted == 0 || (ids.size() == wanted && squared_distances.back() < gap * gap)) return;
    // Only queries within their k-th distance of the split plane get here (a thin slab of the
    // cloud), so the other half's answer may take its own vectors.
    std::vector<std::uint32_t> other_ids;
    std::vector<double> other_d2;
    halves_[1 - own]->nearest(q, wanted, other_ids, other_d2);
    merge_nearest(wanted, ids, squared_distances, other_ids, other_d2);
  }

  //! The point ids in the trees' leaf order: consecutive ids lie in the same or neighbouring
  //! leaves, so queries made in this order touch the same nodes and points (cache-friendly).
  [[nodiscard]] const std::vector<std::uint32_t>& leaf_order() const {
    return halves_[1] ? leaf_order_ : halves_[0]->index->vAcc;
  }

  //! Every point with |p - q|^2 < squared_radius, unsorted.
  void within(const Vec3& q, double squared_radius,
              std::vector<std::pair<std::uint32_t, double>>& hits) const {
    const int own = side_of(q);
    halves_[own]->within(q, squared_radius, hits);
    if (!halves_[1]) return;
    const double gap = q[axis_] - split_;
    if (gap * gap >= squared_radius) return;
    std::vector<std::pair<std::uint32_t, double>> other;
    halves_[1 - own]->within(q, squared_radius, other);
    hits.insert(hits.end(), other.begin(), other.end());
  }

 private:
  using Index =
      nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointSpanAdaptor>,
                                          PointSpanAdaptor, 3, std::uint32_t>;

  //! One nanoflann index over some of the points; ids maps its points to the cloud's (empty: all
  //! of the cloud's points, in order).
  struct Half {
    explicit Half(std::span<const Vec3> cloud) : adaptor{cloud}, index(make_index(adaptor)) {}
    Half(std::span<const Vec3> cloud, std::vector<std::uint32_t> subset)
        : own(subset.size()), ids(std::move(subset)), adaptor{own}, index(make_index(adaptor)) {
      for (std::size_t i = 0; i < ids.size(); ++i) own[i] = cloud[ids[i]];
    }
    static std::unique_ptr<Index> make_index(const PointSpanAdaptor& a) {
      return std::make_unique<Index>(
          3, a,
          nanoflann::KDTreeSingleIndexAdaptorParams(
              16, nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex));
    }
    [[nodiscard]] std::uint32_t cloud_id(std::uint32_t i) const { return ids.empty() ? i : ids[i]; }
    void nearest(const Vec3& q, std::size_t count, std::vector<std::uint32_t>& out,
                 std::vector<double>& d2) const {
      out.resize(count);
      d2.resize(count);
      const std::size_t found = index->knnSearch(q.data(), count, out.data(), d2.data());
      out.resize(found);
      d2.resize(found);
      for (std::uint32_t& i : out) i = cloud_id(i);
    }
    void within(const Vec3& q, double squared_radius,
                std::vector<std::pair<std::uint32_t, double>>& hits) const {
      hits.clear();
      nanoflann::SearchParams params;
      params.sorted = false;
      index->radiusSearch(q.data(), squared_radius, hits, params);
      for (auto& hit : hits) hit.first = cloud_id(hit.first);
    }

    std::vector<Vec3> own;  // the subset's points (empty for the whole cloud)
    std::vector<std::uint32_t> ids;
    PointSpanAdaptor adaptor;
    std::unique_ptr<Index> index;
  };

  //! Halves below and above the median along the box's longest axis (ties by id), built on
  //! two tasks; the leaf order is the first half's then the second's.
  void split_in_halves(std::span<const Vec3> points) {
    Vec3 lo = points[0], hi = points[0];
    for (const Vec3& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    (hi - lo).maxCoeff(&axis_);
    std::vector<std::uint32_t> ids(points.size());
    for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<std::uint32_t>(i);
    const auto middle = ids.begin() + static_cast<std::ptrdiff_t>(ids.size() / 2);
    std::nth_element(ids.begin(), middle, ids.end(), [&](std::uint32_t a, std::uint32_t b) {
      return std::pair(points[a][axis_], a) < std::pair(points[b][axis_], b);
    });
    split_ = points[*middle][axis_];  // first half <= split_ <= second half along the axis
    std::vector<std::uint32_t> second(middle, ids.end());
    ids.erase(middle, ids.end());
    halves_[0] = std::make_unique<Half>(points, std::move(ids));
    halves_[1] = std::make_unique<Half>(points, std::move(second));
    tbb::parallel_invoke([&] { halves_[0]->index->buildIndex(); },
                         [&] { halves_[1]->index->buildIndex(); });
    leaf_order_.reserve(points.size());
    for (const auto& half : halves_)
      for (const std::uint32_t i : half->index->vAcc) leaf_order_.push_back(half->cloud_id(i));
  }

  //! The half a query searches first: strictly below the split value the first.
  [[nodiscard]] int side_of(const Vec3& q) const {
    return halves_[1] && q[axis_] >= split_ ? 1 : 0;
  }

  //! The `count` nearest of two lists sorted by distance (the first list's first on ties).
  static void merge_nearest(std::size_t count, std::vector<std::uint32_t>& ids,
                            std::vector<double>& d2, const std::vector<std::uint32_t>& other_ids,
                            const std::vector<double>& other_d2) {
    std::vector<std::uint32_t> merged_ids;
    std::vector<double> merged_d2;
    std::size_t a = 0, b = 0;
    while (merged_ids.size() < count && (a < ids.size() || b < other_ids.size())) {
      const bool take_a = b == other_ids.size() || (a < ids.size() && d2[a] <= other_d2[b]);
      merged_ids.push_back(take_a ? ids[a] : other_ids[b]);
      merged_d2.push_back(take_a ? d2[a++] : other_d2[b++]);
    }
    ids.swap(merged_ids);
    d2.swap(merged_d2);
  }

  std::unique_ptr<Half> halves_[2];
  int axis_ = 0;
  double split_ = 0.0;
  std::vector<std::uint32_t> leaf_order_;  // two halves: their leaf orders in cloud ids
};

}  // namespace mercator::points_detail
