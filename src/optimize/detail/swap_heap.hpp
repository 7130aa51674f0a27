// The priority queue P of thesis 2.3.2: an indexed binary max-heap of swap values, one slot per
// edge, so that a changed value moves in O(log |E|) and an edge leaves when its value drops.
#pragma once

#include <vector>

namespace mercator::optimize_detail {

class SwapHeap {
 public:
  explicit SwapHeap(int edges) : position_(edges, -1), value_(edges, 0.0) {}

  [[nodiscard]] bool empty() const { return heap_.empty(); }
  [[nodiscard]] int size() const { return static_cast<int>(heap_.size()); }
  //! The edge of largest swap value.
  [[nodiscard]] int top() const { return heap_.front(); }
  [[nodiscard]] double value(int e) const { return value_[e]; }
  [[nodiscard]] bool contains(int e) const { return position_[e] >= 0; }

  //! Inserts e or changes its value.
  void set(int e, double v) {
    if (position_[e] < 0) {
      position_[e] = size();
      heap_.push_back(e);
      value_[e] = v;
      up(position_[e]);
      return;
    }
    const double old = value_[e];
    value_[e] = v;
    if (v > old)
      up(position_[e]);
    else
      down(position_[e]);
  }

  void remove(int e) {
    const int i = position_[e];
    if (i < 0) return;
    const int last = heap_.back();
    heap_.pop_back();
    position_[e] = -1;
    if (last == e) return;
    heap_[i] = last;
    position_[last] = i;
    up(i);
    down(position_[last]);
  }

 private:
  [[nodiscard]] bool above(int i, int j) const {  // ties by edge id: deterministic order
    const int a = heap_[i], b = heap_[j];
    return value_[a] > value_[b] || (value_[a] == value_[b] && a < b);
  }
  void place(int i, int e) {
    heap_[i] = e;
    position_[e] = i;
  }
  void up(int i) {
    while (i > 0) {
      const int parent = (i - 1) / 2;
      if (!above(i, parent)) return;
      const int e = heap_[i];
      place(i, heap_[parent]);
      place(parent, e);
      i = parent;
    }
  }
  void down(int i) {
    const int n = size();
    for (;;) {
      int best = i;
      const int l = 2 * i + 1, r = l + 1;
      if (l < n && above(l, best)) best = l;
      if (r < n && above(r, best)) best = r;
      if (best == i) return;
      const int e = heap_[i];
      place(i, heap_[best]);
      place(best, e);
      i = best;
    }
  }

  std::vector<int> heap_;
  std::vector<int> position_;
  std::vector<double> value_;
};

}  // namespace mercator::optimize_detail
