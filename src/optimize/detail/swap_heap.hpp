// The priority queue P of thesis 2.3.2: an indexed binary max-heap of swap values, one slot per
// edge, so that a changed value moves in O(log |E|) and an edge leaves when its value drops.
#pragma once

#include <vector>

namespace mercator::optimize_detail {

class SwapHeap {
 public:
  explicit SwapHeap(int edges) : position_(edges, -1) {}

  [[nodiscard]] bool empty() const { return heap_.empty(); }
  [[nodiscard]] int size() const { return static_cast<int>(heap_.size()); }
  //! The edge of largest swap value.
  [[nodiscard]] int top() const { return heap_.front().edge; }
  [[nodiscard]] double value(int e) const { return heap_[position_[e]].value; }
  [[nodiscard]] bool contains(int e) const { return position_[e] >= 0; }

  //! All edges with a positive value at once (the heap empty before), in O(|E|) (Floyd's
  //! heap construction) instead of one insertion each. The order is total (ties by edge id),
  //! so the tops are the same as after inserting them one by one.
  void assign_positive(const std::vector<double>& values) {
    heap_.clear();
    for (int e = 0; e < static_cast<int>(values.size()); ++e)
      if (values[e] > 0.0) heap_.push_back({values[e], e});
    for (int i = 0; i < size(); ++i) position_[heap_[i].edge] = i;
    for (int i = size() / 2 - 1; i >= 0; --i) down(i);
  }
  //! Inserts e or changes its value.
  void set(int e, double v) {
    if (position_[e] < 0) {
      position_[e] = size();
      heap_.push_back({v, e});
      up(position_[e]);
      return;
    }
    const int i = position_[e];
    const double old = heap_[i].value;
    heap_[i].value = v;
    if (v > old)
      up(i);
    else
      down(i);
  }
  void remove(int e) {
    const int i = position_[e];
    if (i < 0) return;
    const Entry last = heap_.back();
    heap_.pop_back();
    position_[e] = -1;
    if (last.edge == e) return;
    place(i, last);
    up(i);
    down(position_[last.edge]);
  }

 private:
  struct Entry {  // the value beside its edge: comparisons read the heap array only
    double value;
    int edge;
  };
  [[nodiscard]] static bool above(const Entry& a, const Entry& b) {  // ties by edge id
    return a.value > b.value || (a.value == b.value && a.edge < b.edge);
  }
  void place(int i, const Entry& x) {
    heap_[i] = x;
    position_[x.edge] = i;
  }
  void up(int i) {
    const Entry x = heap_[i];
    while (i > 0) {
      const int parent = (i - 1) / 2;
      if (!above(x, heap_[parent])) break;
      place(i, heap_[parent]);
      i = parent;
    }
    place(i, x);
  }
  void down(int i) {
    const int n = size();
    const Entry x = heap_[i];
    for (;;) {
      int best = -1;
      const int l = 2 * i + 1, r = l + 1;
      if (l < n) best = r < n && above(heap_[r], heap_[l]) ? r : l;
      if (best < 0 || !above(heap_[best], x)) break;
      place(i, heap_[best]);
      i = best;
    }
    place(i, x);
  }

  std::vector<Entry> heap_;
  std::vector<int> position_;
};

}  // namespace mercator::optimize_detail
