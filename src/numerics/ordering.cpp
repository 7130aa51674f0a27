// Nested-dissection ordering by BFS level-structure bisection (see ordering.hpp).
#include <mercator/error.hpp>
#include <mercator/numerics/ordering.hpp>

#include <algorithm>
#include <string>
#include <utility>

namespace mercator {

namespace {

//! Adjacency (CSR, no self loops) of the pattern of A + A^T.
struct Graph {
  int n = 0;
  std::vector<int> ptr, adj;
};

Graph symmetric_graph(const SparseMatrix& A) {
  Graph g;
  g.n = static_cast<int>(A.rows());
  const auto n = static_cast<size_t>(g.n);
  std::vector<int> count(n + 1, 0);
  for (int j = 0; j < g.n; ++j)
    for (SparseMatrix::InnerIterator it(A, j); it; ++it)
      if (it.row() != j) {
        ++count[static_cast<size_t>(it.row())];
        ++count[static_cast<size_t>(j)];
      }
  std::vector<int> start(n + 1, 0);
  for (size_t i = 0; i < n; ++i) start[i + 1] = start[i] + count[i];
  std::vector<int> raw(static_cast<size_t>(start[n]));
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int j = 0; j < g.n; ++j)
    for (SparseMatrix::InnerIterator it(A, j); it; ++it)
      if (const int i = static_cast<int>(it.row()); i != j) {
        raw[static_cast<size_t>(fill[static_cast<size_t>(i)]++)] = j;
        raw[static_cast<size_t>(fill[static_cast<size_t>(j)]++)] = i;
      }
  // Remove duplicates (an entry stored in both triangles appears twice).
  g.ptr.assign(n + 1, 0);
  g.adj.reserve(raw.size() / 2 + 1);
  std::vector<int> seen(n, -1);
  for (int v = 0; v < g.n; ++v) {
    for (int k = start[static_cast<size_t>(v)]; k < start[static_cast<size_t>(v) + 1]; ++k) {
      const int u = raw[static_cast<size_t>(k)];
      if (seen[static_cast<size_t>(u)] != v) {
        seen[static_cast<size_t>(u)] = v;
        g.adj.push_back(u);
      }
    }
    g.ptr[static_cast<size_t>(v) + 1] = static_cast<int>(g.adj.size());
  }
  return g;
}

class Dissector {
 public:
  Dissector(const Graph& g, int leaf_size)
      : g_(g),
        leaf_(leaf_size),
        where_(static_cast<size_t>(g.n), 0),
        level_(static_cast<size_t>(g.n), -1),
        perm_(static_cast<size_t>(g.n)),
        queue_(static_cast<size_t>(g.n)),
        stamp_of_(static_cast<size_t>(g.n), 0) {
    for (int v = 0; v < g.n; ++v) perm_[static_cast<size_t>(v)] = v;
  }

  std::vector<int> run() {
    // Work list of ranges [lo, hi) of perm_; the vertices of a range have where_ == lo.
    std::vector<std::pair<int, int>> work;
    if (g_.n > 0) work.emplace_back(0, g_.n);
    while (!work.empty()) {
      const auto [lo, hi] = work.back();
      work.pop_back();
      split(lo, hi, work);
    }
    return std::move(perm_);
  }

 private:
  [[nodiscard]] bool inside(int u, int lo) const { return where_[static_cast<size_t>(u)] == lo; }

  //! BFS within range `lo` from `root`: fills queue_[0, count), level_; returns the count and
  //! sets last_level_.
  int bfs(int root, int lo) {
    int head = 0, tail = 0;
    queue_[static_cast<size_t>(tail++)] = root;
    level_[static_cast<size_t>(root)] = 0;
    ++stamp_;
    mark(root);
    while (head < tail) {
      const int v = queue_[static_cast<size_t>(head++)];
      const int lv = level_[static_cast<size_t>(v)];
      for (int k = g_.ptr[static_cast<size_t>(v)]; k < g_.ptr[static_cast<size_t>(v) + 1]; ++k) {
        const int u = g_.adj[static_cast<size_t>(k)];
        if (inside(u, lo) && !marked(u)) {
          mark(u);
          level_[static_cast<size_t>(u)] = lv + 1;
          queue_[static_cast<size_t>(tail++)] = u;
        }
      }
    }
    last_level_ = level_[static_cast<size_t>(queue_[static_cast<size_t>(tail - 1)])];
    return tail;
  }

  void mark(int v) { stamp_of_[static_cast<size_t>(v)] = stamp_; }
  [[nodiscard]] bool marked(int v) const { return stamp_of_[static_cast<size_t>(v)] == stamp_; }

  [[nodiscard]] int degree_in(int v, int lo) const {
    int d = 0;
    for (int k = g_.ptr[static_cast<size_t>(v)]; k < g_.ptr[static_cast<size_t>(v) + 1]; ++k)
      d += inside(g_.adj[static_cast<size_t>(k)], lo) ? 1 : 0;
    return d;
  }

  //! Moves `vertices` (in order) into perm_[at, at + size) and labels them with `label`.
  void place(const std::vector<int>& vertices, int at, int label) {
    for (const int v : vertices) {
      perm_[static_cast<size_t>(at++)] = v;
      where_[static_cast<size_t>(v)] = label;
    }
  }

  void split(int lo, int hi, std::vector<std::pair<int, int>>& work) {
    const int size = hi - lo;
    if (size <= leaf_) {
      // A leaf: keep BFS order (banded, little fill) within each connected piece.
      order_leaf(lo, hi);
      return;
    }
    // Pseudo-peripheral root: repeat BFS from a minimum-degree vertex of the last level while
    // the eccentricity grows (George & Liu).
    int root = perm_[static_cast<size_t>(lo)];
    int count = bfs(root, lo);
    if (count < size) {  // disconnected: split off this component, no separator
      split_component(lo, hi, count, work);
      return;
    }
    for (int pass = 0; pass < 3; ++pass) {
      const int ecc = last_level_;
      int best = -1, best_degree = 0;
      for (int k = count - 1; k >= 0; --k) {
        const int v = queue_[static_cast<size_t>(k)];
        if (level_[static_cast<size_t>(v)] != ecc) break;
        const int d = degree_in(v, lo);
        if (best < 0 || d < best_degree) best = v, best_degree = d;
      }
      count = bfs(best, lo);
      if (last_level_ <= ecc) break;
      root = best;
    }
    if (last_level_ < 2) {  // (nearly) a clique: no useful separator
      order_leaf(lo, hi);
      return;
    }
    // Separator level: among the levels that leave at least 30% of the vertices on either
    // side, the one of fewest vertices, weighted by the imbalance (a level is a separator of
    // the BFS level structure; George & Liu's automatic nested dissection takes the middle one).
    level_count_.assign(static_cast<size_t>(last_level_) + 1, 0);
    for (int k = 0; k < count; ++k)
      ++level_count_[static_cast<size_t>(
          level_[static_cast<size_t>(queue_[static_cast<size_t>(k)])])];
    int mid = -1;
    {
      double best_cost = 0.0;
      long before = 0;
      for (int l = 0; l <= last_level_; ++l) {
        const long here = level_count_[static_cast<size_t>(l)];
        const long after = count - before - here;
        const bool balanced = 10 * before >= 3L * count && 10 * after >= 3L * count;
        if (l > 0 && l < last_level_ && balanced) {
          const double cost = static_cast<double>(here) * static_cast<double>(count) *
                              static_cast<double>(count) /
                              (4.0 * static_cast<double>(before) * static_cast<double>(after));
          if (mid < 0 || cost < best_cost) mid = l, best_cost = cost;
        }
        before += here;
      }
      if (mid < 0) {  // no balanced level: the one holding the median vertex
        mid = std::clamp(level_[static_cast<size_t>(queue_[static_cast<size_t>(count / 2)])], 1,
                         last_level_ - 1);
      }
    }
    // Separator: vertices of level mid with a neighbour in level mid + 1. Part A: levels < mid
    // and the rest of level mid; part B: levels > mid.
    part_a_.clear();
    part_b_.clear();
    sep_.clear();
    for (int k = 0; k < count; ++k) {
      const int v = queue_[static_cast<size_t>(k)];
      const int lv = level_[static_cast<size_t>(v)];
      if (lv < mid) {
        part_a_.push_back(v);
      } else if (lv > mid) {
        part_b_.push_back(v);
      } else {
        bool touches = false;
        for (int e = g_.ptr[static_cast<size_t>(v)]; e < g_.ptr[static_cast<size_t>(v) + 1]; ++e) {
          const int u = g_.adj[static_cast<size_t>(e)];
          if (inside(u, lo) && level_[static_cast<size_t>(u)] == mid + 1) {
            touches = true;
            break;
          }
        }
        (touches ? sep_ : part_a_).push_back(v);
      }
    }
    const int na = static_cast<int>(part_a_.size());
    const int nb = static_cast<int>(part_b_.size());
    place(part_a_, lo, lo);
    place(part_b_, lo + na, lo + na);
    place(sep_, lo + na + nb, -1);  // ordered last; no longer part of any subgraph
    work.emplace_back(lo, lo + na);
    work.emplace_back(lo + na, lo + na + nb);
  }

  //! queue_[0, count) is one component of range [lo, hi): it goes first, the rest after.
  void split_component(int lo, int hi, int count, std::vector<std::pair<int, int>>& work) {
    part_a_.assign(queue_.begin(), queue_.begin() + count);
    part_b_.clear();
    for (int k = lo; k < hi; ++k) {
      const int v = perm_[static_cast<size_t>(k)];
      if (!marked(v)) part_b_.push_back(v);
    }
    place(part_a_, lo, lo);
    place(part_b_, lo + count, lo + count);
    work.emplace_back(lo, lo + count);
    work.emplace_back(lo + count, hi);
  }

  void order_leaf(int lo, int hi) {
    part_a_.clear();
    ++stamp_;
    const int stamp = stamp_;
    for (int k = lo; k < hi; ++k) {
      const int r = perm_[static_cast<size_t>(k)];
      if (stamp_of_[static_cast<size_t>(r)] == stamp) continue;
      stamp_of_[static_cast<size_t>(r)] = stamp;
      size_t head = part_a_.size();
      part_a_.push_back(r);
      while (head < part_a_.size()) {
        const int v = part_a_[head++];
        for (int e = g_.ptr[static_cast<size_t>(v)]; e < g_.ptr[static_cast<size_t>(v) + 1]; ++e) {
          const int u = g_.adj[static_cast<size_t>(e)];
          if (inside(u, lo) && stamp_of_[static_cast<size_t>(u)] != stamp) {
            stamp_of_[static_cast<size_t>(u)] = stamp;
            part_a_.push_back(u);
          }
        }
      }
    }
    place(part_a_, lo, -1);
  }

  const Graph& g_;
  int leaf_;
  std::vector<int> where_, level_, perm_, queue_, stamp_of_;
  std::vector<int> part_a_, part_b_, sep_, level_count_;
  int stamp_ = 0;
  int last_level_ = 0;
};

}  // namespace

std::vector<int> nested_dissection_ordering(const SparseMatrix& A, int leaf_size) {
  if (A.rows() != A.cols())
    throw InputError("nested_dissection_ordering needs a square matrix, got " +
                     std::to_string(A.rows()) + "x" + std::to_string(A.cols()));
  if (leaf_size < 1)
    throw InputError("nested_dissection_ordering: leaf_size must be at least 1, got " +
                     std::to_string(leaf_size));
  const Graph g = symmetric_graph(A);
  return Dissector(g, leaf_size).run();
}

}  // namespace mercator
