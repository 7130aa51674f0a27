// Nested-dissection ordering: two-point bisector separators refined by FM, leaves ordered by
// constrained minimum degree (see ordering.hpp).
#include <mercator/error.hpp>
#include <mercator/numerics/ordering.hpp>

#include "core/parallel.hpp"

#include <camd.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <cmath>
#include <queue>
#include <string>
#include <utility>

namespace mercator {

namespace {

//! Adjacency (CSR, no self loops, each row sorted, no duplicates) of the pattern of A + A^T.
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
  // Column j in ascending order: row i receives j in ascending order, and column j's own rows
  // (ascending) are appended to row j; a merge of both sorted runs per row below.
  for (int j = 0; j < g.n; ++j)
    for (SparseMatrix::InnerIterator it(A, j); it; ++it)
      if (const int i = static_cast<int>(it.row()); i != j) {
        raw[static_cast<size_t>(fill[static_cast<size_t>(i)]++)] = j;
        raw[static_cast<size_t>(fill[static_cast<size_t>(j)]++)] = i;
      }
  g.ptr.assign(n + 1, 0);
  g.adj.reserve(raw.size() / 2 + 1);
  std::vector<int> seen(n, -1);
  for (int v = 0; v < g.n; ++v) {
    const auto row_begin = g.adj.size();
    for (int k = start[static_cast<size_t>(v)]; k < start[static_cast<size_t>(v) + 1]; ++k) {
      const int u = raw[static_cast<size_t>(k)];
      if (seen[static_cast<size_t>(u)] != v) {  // an entry stored in both triangles: once
        seen[static_cast<size_t>(u)] = v;
        g.adj.push_back(u);
      }
    }
    std::sort(g.adj.begin() + static_cast<std::ptrdiff_t>(row_begin), g.adj.end());
    g.ptr[static_cast<size_t>(v) + 1] = static_cast<int>(g.adj.size());
  }
  return g;
}

//! The neighbours of v in a graph, or in a matrix whose pattern is symmetric (its column v
//! without the diagonal): rows(v, f) calls f(u) for each.
struct GraphRows {
  const Graph& g;
  template <class F>
  void operator()(int v, F&& f) const {
    for (int k = g.ptr[static_cast<size_t>(v)]; k < g.ptr[static_cast<size_t>(v) + 1]; ++k)
      f(g.adj[static_cast<size_t>(k)]);
  }
};
struct MatrixRows {
  const SparseMatrix& a;
  template <class F>
  void operator()(int v, F&& f) const {
    for (SparseMatrix::InnerIterator it(a, v); it; ++it)
      if (it.row() != v) f(static_cast<int>(it.row()));
  }
};

//! The graph given by `rows` (n vertices) renumbered in breadth-first order, each component
//! from its least vertex; old_of[i] = the original id of new vertex i. Rows are not sorted.
template <class Rows>
Graph bfs_renumbered(int n, const Rows& rows, std::vector<int>& old_of) {
  Graph h;
  h.n = n;
  h.ptr.assign(static_cast<size_t>(n) + 1, 0);
  std::vector<int> new_of(static_cast<size_t>(n), -1);
  old_of.clear();
  old_of.reserve(static_cast<size_t>(n));
  for (int root = 0; root < n; ++root) {
    if (new_of[static_cast<size_t>(root)] >= 0) continue;
    size_t head = old_of.size();
    new_of[static_cast<size_t>(root)] = static_cast<int>(old_of.size());
    old_of.push_back(root);
    while (head < old_of.size()) {
      int degree = 0;
      rows(old_of[head], [&](int u) {
        ++degree;
        if (new_of[static_cast<size_t>(u)] < 0) {
          new_of[static_cast<size_t>(u)] = static_cast<int>(old_of.size());
          old_of.push_back(u);
        }
      });
      h.ptr[++head] = degree;  // new vertex head - 1
    }
  }
  for (size_t i = 0; i < static_cast<size_t>(n); ++i) h.ptr[i + 1] += h.ptr[i];
  h.adj.resize(static_cast<size_t>(h.ptr.back()));
  const auto fill = [&](const tbb::blocked_range<int>& r) {
    for (int i = r.begin(); i < r.end(); ++i) {
      int at = h.ptr[static_cast<size_t>(i)];
      rows(old_of[static_cast<size_t>(i)],
           [&](int u) { h.adj[static_cast<size_t>(at++)] = new_of[static_cast<size_t>(u)]; });
    }
  };
  core_detail::for_range(n, fill, 4096);
  return h;
}

//! Each side of a split has at least this share of the part's vertices (a mild balance rule:
//! see best_threshold), except the first split's (NestedDissectionOptions).
constexpr double kMinShare = 0.1;

enum Side : signed char { kPartA = 0, kPartB = 1, kSeparator = 2 };

//! Vertex bisection of one connected graph (local ids): sides A, B and a separator S with no
//! edge between A and B.
class Bisector {
 public:
  //! min_share: the smaller side's least share of the two sides' vertices.
  Bisector(const Graph& g, const NestedDissectionOptions& options, double min_share)
      : g_(g),
        opt_(options),
        min_share_(min_share),
        queue_(size()),
        dist_r_(size(), 0),
        dist_s_(size(), 0),
        key_(size(), 0),
        low_(size(), 0),
        low_other_(size(), 0),
        stamp_of_(size(), 0),
        locked_(size(), 0),
        count_a_(size(), 0),
        count_b_(size(), 0) {}

  enum class Outcome { separated, disconnected, no_separator };

  //! Fills side (size n). disconnected: side = A for the component of the first BFS's root, B
  //! for the rest, no separator. no_separator: the graph is (nearly) a clique. `peripheral`: a
  //! vertex known to lie at one end of the graph (an end of the parent's split), or -1.
  Outcome bisect(std::vector<Side>& side, int peripheral = -1) {
    side.assign(size(), kPartB);
    side_ = &side;
    // Two far-apart vertices r, s (pseudo-peripheral: r farthest from vertex 0, s farthest
    // from r), then the cheaper separator of two: a level of the BFS from r (George & Liu's
    // level structure) or a level of d_r - d_s (a "bisector" of r and s, which crosses the
    // domain across its long direction where the former is a circular arc around r). A given
    // peripheral vertex is r, which saves the first of the three searches.
    int r = peripheral, s = -1;
    const int n = g_.n;
    const bool given = r >= 0;
    const int count = given ? bfs(r, dist_r_, s) : bfs(0, dist_s_, r);
    if (count < n) {
      for (int k = 0; k < count; ++k)
        side[static_cast<size_t>(queue_[static_cast<size_t>(k)])] = kPartA;
      return Outcome::disconnected;
    }
    if (!given) bfs(r, dist_r_, s);
    if (dist_r_[static_cast<size_t>(s)] < 3) return Outcome::no_separator;
    ends_ = {r, s};
    int ignored = -1;
    bfs(s, dist_s_, ignored);
    for (int v = 0; v < n; ++v)
      key_[static_cast<size_t>(v)] =
          dist_r_[static_cast<size_t>(v)] - dist_s_[static_cast<size_t>(v)];
    neighbour_minima();
    auto [t, cost] = best_threshold(key_, low_);
    const auto [t_level, cost_level] = best_threshold(dist_r_, low_other_);
    const bool level = cost_level < cost;
    if (level) t = t_level;
    const std::vector<int>& key = level ? dist_r_ : key_;
    const std::vector<int>& low = level ? low_other_ : low_;
    int na = 0, nb = 0, ns = 0;
    for (int v = 0; v < n; ++v) {
      const auto sv = static_cast<size_t>(v);
      if (key[sv] < t) {
        side[sv] = kPartA;
        ++na;
      } else if (low[sv] < t) {
        side[sv] = kSeparator;
        ++ns;
      } else {
        side[sv] = kPartB;
        ++nb;
      }
    }
    if (opt_.refinement_passes > 0) refine(na, nb, ns);
    return Outcome::separated;
  }

  //! After a separated bisection: r (in part A unless the refinement moved it) and s (in B
  //! unless moved), the two far-apart vertices it started from; each is at one end of its part.
  [[nodiscard]] std::pair<int, int> ends() const { return ends_; }

 private:
  [[nodiscard]] size_t size() const { return static_cast<size_t>(g_.n); }
  void mark(int v) { stamp_of_[static_cast<size_t>(v)] = stamp_; }
  [[nodiscard]] bool marked(int v) const { return stamp_of_[static_cast<size_t>(v)] == stamp_; }
  [[nodiscard]] int begin(int v) const { return g_.ptr[static_cast<size_t>(v)]; }
  [[nodiscard]] int end(int v) const { return g_.ptr[static_cast<size_t>(v) + 1]; }
  [[nodiscard]] int nbr(int k) const { return g_.adj[static_cast<size_t>(k)]; }
  [[nodiscard]] Side side(int v) const { return (*side_)[static_cast<size_t>(v)]; }
  void set_side(int v, Side sd) { (*side_)[static_cast<size_t>(v)] = sd; }

  //! BFS from `root`, distances into `dist`, visit order into queue_. Returns the number
  //! reached; `far` = a vertex of the last level with fewest neighbours.
  int bfs(int root, std::vector<int>& dist, int& far) {
    int head = 0, tail = 0;
    queue_[static_cast<size_t>(tail++)] = root;
    dist[static_cast<size_t>(root)] = 0;
    ++stamp_;
    mark(root);
    while (head < tail) {
      const int v = queue_[static_cast<size_t>(head++)];
      const int dv = dist[static_cast<size_t>(v)] + 1;
      for (int k = begin(v); k < end(v); ++k) {
        const int u = nbr(k);
        if (!marked(u)) {
          mark(u);
          dist[static_cast<size_t>(u)] = dv;
          queue_[static_cast<size_t>(tail++)] = u;
        }
      }
    }
    const int last = dist[static_cast<size_t>(queue_[static_cast<size_t>(tail - 1)])];
    far = -1;
    int far_degree = 0;
    for (int k = tail - 1; k >= 0; --k) {
      const int v = queue_[static_cast<size_t>(k)];
      if (dist[static_cast<size_t>(v)] != last) break;
      const int d = end(v) - begin(v);
      if (far < 0 || d < far_degree) far = v, far_degree = d;
    }
    return tail;
  }

  //! low_[v] = least bisector key (key_) and low_other_[v] = least BFS level (dist_r_) over v
  //! and its neighbours: one pass over the edges.
  void neighbour_minima() {
    for (int v = 0; v < g_.n; ++v) {
      int low_key = key_[static_cast<size_t>(v)], low_level = dist_r_[static_cast<size_t>(v)];
      for (int e = begin(v); e < end(v); ++e) {
        const auto u = static_cast<size_t>(nbr(e));
        low_key = std::min(low_key, key_[u]);
        low_level = std::min(low_level, dist_r_[u]);
      }
      low_[static_cast<size_t>(v)] = low_key;
      low_other_[static_cast<size_t>(v)] = low_level;
    }
  }

  //! Best threshold t of `key`: part A = {key < t}, separator = the vertices with key >= t and
  //! a neighbour with key < t (lows < t), part B = the rest. Minimizes
  //! |S| (|A| + |B|) / (2 sqrt(|A| |B|)) over the thresholds leaving >= 10% on either side
  //! (else the median). On the lion-head meshes this mild balance term gives 25% fewer flops
  //! than |S| (|A| + |B|)^2 / (4 |A| |B|) with >= 25% a side. Returns {t, cost}.
  std::pair<int, double> best_threshold(const std::vector<int>& key, const std::vector<int>& lows) {
    const int count = g_.n;
    const auto [lo_it, hi_it] = std::minmax_element(key.begin(), key.begin() + count);
    const int kmin = *lo_it, kmax = *hi_it;
    const auto span = static_cast<size_t>(kmax - kmin) + 2;
    hist_.assign(span, 0);
    sep_diff_.assign(span, 0);
    for (int v = 0; v < count; ++v) {
      const int kv = key[static_cast<size_t>(v)] - kmin, low = lows[static_cast<size_t>(v)] - kmin;
      ++hist_[static_cast<size_t>(kv)];
      if (low < kv) {  // in the separator for low < t <= kv
        ++sep_diff_[static_cast<size_t>(low) + 1];
        --sep_diff_[static_cast<size_t>(kv) + 1];
      }
    }
    int best_t = kmin;
    double best_cost = -1.0;
    long below = hist_[0], sep = sep_diff_[0];
    int median_t = kmin + 1;
    for (size_t t = 1; t + 1 < span; ++t) {  // thresholds kmin + 1 .. kmax
      sep += sep_diff_[t];
      const long a = below, b = count - below - sep;
      if (2 * below < count) median_t = kmin + static_cast<int>(t) + 1;
      if (a > 0 && b > 0 &&
          static_cast<double>(std::min(a, b)) >= min_share_ * static_cast<double>(a + b)) {
        const double cost = static_cast<double>(sep) * static_cast<double>(a + b) /
                            (2.0 * std::sqrt(static_cast<double>(a) * static_cast<double>(b)));
        if (best_cost < 0.0 || cost < best_cost)
          best_cost = cost, best_t = kmin + static_cast<int>(t);
      }
      below += hist_[t];
    }
    if (best_cost < 0.0) return {std::min(median_t, kmax), 1e300};
    return {best_t, best_cost};
  }

  //! Counts of A and B neighbours of separator vertex v.
  void count_neighbours(int v) {
    int a = 0, b = 0;
    for (int e = begin(v); e < end(v); ++e) {
      const Side su = side(nbr(e));
      a += su == kPartA;
      b += su == kPartB;
    }
    count_a_[static_cast<size_t>(v)] = a;
    count_b_[static_cast<size_t>(v)] = b;
  }

  //! Fiduccia-Mattheyses refinement of the vertex separator: moving a separator vertex to one
  //! part pulls its neighbours in the other part into the separator; each pass moves the best
  //! unlocked vertex while the larger part stays below max(its size, 60% of all), and rolls back
  //! to the smallest separator seen.
  void refine(int& na, int& nb, int& ns) {
    const int count = g_.n;
    const int max_part = std::max(std::max(na, nb), static_cast<int>(0.6 * count));
    using Entry = std::pair<int, int>;  // (gain, vertex); stale entries are skipped
    for (int pass = 0; pass < opt_.refinement_passes; ++pass) {
      std::priority_queue<Entry> to_a, to_b;
      ++stamp_;
      const int pass_stamp = stamp_;
      for (int v = 0; v < count; ++v) {
        if (side(v) != kSeparator) continue;
        count_neighbours(v);
        to_a.emplace(1 - count_b_[static_cast<size_t>(v)], v);
        to_b.emplace(1 - count_a_[static_cast<size_t>(v)], v);
      }
      moves_.clear();
      pulled_.clear();
      const int start_ns = ns;
      int best_ns = ns, best_imbalance = std::abs(na - nb), best_moves = 0;
      int best_na = na, best_nb = nb;
      auto valid = [&](std::priority_queue<Entry>& q, bool to_part_a) {
        while (!q.empty()) {
          const auto [gain, v] = q.top();
          const auto sv = static_cast<size_t>(v);
          if (side(v) == kSeparator && locked_[sv] != pass_stamp &&
              gain == 1 - (to_part_a ? count_b_[sv] : count_a_[sv]))
            return true;
          q.pop();
        }
        return false;
      };
      const int patience = std::max(64, ns / 2);
      while (true) {
        const bool can_a = na < max_part && valid(to_a, true);
        const bool can_b = nb < max_part && valid(to_b, false);
        if (!can_a && !can_b) break;
        bool move_a;
        if (can_a && can_b) {
          const int ga = to_a.top().first, gb = to_b.top().first;
          move_a = ga > gb || (ga == gb && na <= nb);
        } else {
          move_a = can_a;
        }
        const int v = (move_a ? to_a : to_b).top().second;
        (move_a ? to_a : to_b).pop();
        const Side to = move_a ? kPartA : kPartB, from = move_a ? kPartB : kPartA;
        locked_[static_cast<size_t>(v)] = pass_stamp;
        set_side(v, to);
        --ns;
        ++(move_a ? na : nb);
        moves_.emplace_back(v, static_cast<int>(pulled_.size()));
        // v left the separator for `to`: its separator neighbours gain a `to` neighbour.
        for (int e = begin(v); e < end(v); ++e) {
          const int u = nbr(e);
          const auto su = static_cast<size_t>(u);
          if (side(u) != kSeparator) continue;
          if (move_a) {
            ++count_a_[su];
            to_b.emplace(1 - count_a_[su], u);
          } else {
            ++count_b_[su];
            to_a.emplace(1 - count_b_[su], u);
          }
        }
        // Its neighbours in `from` join the separator.
        for (int e = begin(v); e < end(v); ++e) {
          const int u = nbr(e);
          const auto su = static_cast<size_t>(u);
          if (side(u) != from) continue;
          set_side(u, kSeparator);
          pulled_.push_back(u);
          ++ns;
          --(move_a ? nb : na);
          for (int f = begin(u); f < end(u); ++f) {
            const int w = nbr(f);
            const auto sw = static_cast<size_t>(w);
            if (w == u || side(w) != kSeparator) continue;
            if (move_a) {
              --count_b_[sw];
              to_a.emplace(1 - count_b_[sw], w);
            } else {
              --count_a_[sw];
              to_b.emplace(1 - count_a_[sw], w);
            }
          }
          count_neighbours(u);
          to_a.emplace(1 - count_b_[su], u);
          to_b.emplace(1 - count_a_[su], u);
        }
        const int imbalance = std::abs(na - nb);
        if (ns < best_ns || (ns == best_ns && imbalance < best_imbalance)) {
          best_ns = ns;
          best_imbalance = imbalance;
          best_moves = static_cast<int>(moves_.size());
          best_na = na;
          best_nb = nb;
        } else if (static_cast<int>(moves_.size()) - best_moves > patience) {
          break;
        }
      }
      // Roll back the moves after the best state.
      for (auto m = static_cast<int>(moves_.size()) - 1; m >= best_moves; --m) {
        const auto [v, first_pulled] = moves_[static_cast<size_t>(m)];
        const int end_pulled = m + 1 < static_cast<int>(moves_.size())
                                   ? moves_[static_cast<size_t>(m) + 1].second
                                   : static_cast<int>(pulled_.size());
        const Side from = side(v) == kPartA ? kPartB : kPartA;
        for (int p = first_pulled; p < end_pulled; ++p)
          set_side(pulled_[static_cast<size_t>(p)], from);
        set_side(v, kSeparator);
      }
      na = best_na;
      nb = best_nb;
      ns = best_ns;
      if (ns >= start_ns) break;  // no gain in this pass
    }
  }

  const Graph& g_;
  const NestedDissectionOptions& opt_;
  double min_share_;
  std::vector<Side>* side_ = nullptr;
  std::vector<int> queue_, dist_r_, dist_s_, key_, low_, low_other_, stamp_of_, locked_;
  std::vector<int> count_a_, count_b_, hist_, sep_diff_, pulled_;
  std::vector<std::pair<int, int>> moves_;  // (vertex, first index in pulled_)
  std::pair<int, int> ends_{-1, -1};
  int stamp_ = 0;
};

//! The subgraph of g induced by the vertices with part[v] == which, renumbered in order;
//! ids: the global id of each (ids of g's vertices given).
void induced_subgraph(const Graph& g, const std::vector<int>& ids, const std::vector<Side>& part,
                      Side which, std::vector<int>& local, Graph& sub, std::vector<int>& sub_ids) {
  sub.n = 0;
  sub_ids.clear();
  for (int v = 0; v < g.n; ++v)
    if (part[static_cast<size_t>(v)] == which) {
      local[static_cast<size_t>(v)] = sub.n++;
      sub_ids.push_back(ids[static_cast<size_t>(v)]);
    }
  sub.ptr.assign(static_cast<size_t>(sub.n) + 1, 0);
  sub.adj.clear();
  int i = 0;
  for (int v = 0; v < g.n; ++v) {
    if (part[static_cast<size_t>(v)] != which) continue;
    for (int k = g.ptr[static_cast<size_t>(v)]; k < g.ptr[static_cast<size_t>(v) + 1]; ++k)
      if (const int u = g.adj[static_cast<size_t>(k)]; part[static_cast<size_t>(u)] == which)
        sub.adj.push_back(local[static_cast<size_t>(u)]);
    sub.ptr[static_cast<size_t>(++i)] = static_cast<int>(sub.adj.size());
  }
}

//! Nested dissection of the whole graph g (global ids): parts are split on compact copies
//! (cache-friendly at depth), the two halves of a large part in parallel (TBB); leaves are
//! ordered against the global graph.
class Dissector {
 public:
  Dissector(const Graph& g, const NestedDissectionOptions& options)
      : g_(g), opt_(options), perm_(static_cast<size_t>(g.n)) {}

  //! The ND post-order: each part's leaves, then its separator.
  NestedDissection run() {
    if (g_.n == 0) return {};
    Task all{g_, std::vector<int>(static_cast<size_t>(g_.n)), 0};
    for (int v = 0; v < g_.n; ++v) all.ids[static_cast<size_t>(v)] = v;
    dissect(std::move(all));
    return NestedDissection{std::move(perm_), top_a_, top_b_};
  }

 private:
  struct Task {
    Graph graph;
    std::vector<int> ids;  //!< global id of each vertex of graph
    int lo = 0;            //!< its vertices go to perm_[lo, lo + graph.n)
    int peripheral = -1;   //!< a vertex at one end of graph (local id), -1 if none known
  };

  //! Parts from this size on are split in parallel with their sibling.
  static constexpr int kParallelPart = 8000;

  void dissect(Task task) {
    while (true) {
      const Graph& g = task.graph;
      if (g.n <= opt_.leaf_size) {
        order_leaf(task.ids, task.lo);
        return;
      }
      std::vector<Side> side;
      const double min_share = top_a_ == 0 ? opt_.first_split_min_share : kMinShare;
      Bisector bisector(g, opt_, min_share);
      const Bisector::Outcome outcome = bisector.bisect(side, task.peripheral);
      if (outcome == Bisector::Outcome::no_separator) {
        order_leaf(task.ids, task.lo);
        return;
      }
      const auto [r, s] =
          outcome == Bisector::Outcome::separated ? bisector.ends() : std::pair<int, int>{-1, -1};
      Task a, b;
      const auto split_part = [&](Side which, int end, Task& part) {
        std::vector<int> local(static_cast<size_t>(g.n));
        induced_subgraph(g, task.ids, side, which, local, part.graph, part.ids);
        if (end >= 0 && side[static_cast<size_t>(end)] == which)
          part.peripheral = local[static_cast<size_t>(end)];
      };
      if (g.n >= 2 * kParallelPart) {  // both copies at once
        tbb::task_group group;
        group.run([&] { split_part(kPartA, r, a); });
        split_part(kPartB, s, b);
        group.wait();
      } else {
        split_part(kPartA, r, a);
        split_part(kPartB, s, b);
      }
      a.lo = task.lo;
      b.lo = task.lo + a.graph.n;
      int at = b.lo + b.graph.n;  // the separator: after both parts
      for (int v = 0; v < g.n; ++v)
        if (side[static_cast<size_t>(v)] == kSeparator)
          perm_[static_cast<size_t>(at++)] = task.ids[static_cast<size_t>(v)];
      task = Task{};  // release the parent before descending
      if (a.graph.n == 0 || b.graph.n == 0) {
        task = std::move(a.graph.n == 0 ? b : a);
        continue;
      }
      if (top_a_ == 0) {  // the first two-sided split; every split before it had an empty side
        top_a_ = a.graph.n;
        top_b_ = b.graph.n;
      }
      if (std::min(a.graph.n, b.graph.n) >= kParallelPart) {
        tbb::task_group group;
        group.run([this, &a] { dissect(std::move(a)); });
        dissect(std::move(b));
        group.wait();
        return;
      }
      dissect(std::move(b));
      task = std::move(a);
    }
  }

  //! Per-thread scratch of order_leaf.
  struct LeafScratch {
    std::vector<int> local;  //!< leaf-local index of a vertex, -1 if none
    std::vector<int> ptr, adj, set, order, halo;
  };

  //! Leaf vertices `ids` (global) into perm_[lo, lo + size): in the given (BFS-local) order,
  //! or by minimum degree: CAMD on the leaf and its halo (the separator vertices next to it, a
  //! later constraint set), so that fill into the separators counts in the degrees.
  void order_leaf(const std::vector<int>& ids, int lo) {
    const int m = static_cast<int>(ids.size());
    if (!opt_.minimum_degree_leaves || m <= 2) {
      std::copy(ids.begin(), ids.end(), perm_.begin() + lo);
      return;
    }
    LeafScratch& w = scratch_.local();
    if (w.local.empty()) w.local.assign(static_cast<size_t>(g_.n), -1);
    w.ptr.assign(1, 0);
    w.adj.clear();
    w.halo.clear();
    for (int i = 0; i < m; ++i) w.local[static_cast<size_t>(ids[static_cast<size_t>(i)])] = i;
    for (int i = 0; i < m; ++i) {
      const int v = ids[static_cast<size_t>(i)];
      const auto row = w.adj.size();
      for (int e = g_.ptr[static_cast<size_t>(v)]; e < g_.ptr[static_cast<size_t>(v) + 1]; ++e) {
        const auto su = static_cast<size_t>(g_.adj[static_cast<size_t>(e)]);
        if (w.local[su] < 0) {  // outside the leaf: a separator vertex, into the halo
          w.local[su] = m + static_cast<int>(w.halo.size());
          w.halo.push_back(static_cast<int>(su));
        }
        w.adj.push_back(w.local[su]);
      }
      std::sort(w.adj.begin() + static_cast<std::ptrdiff_t>(row), w.adj.end());
      w.ptr.push_back(static_cast<int>(w.adj.size()));
    }
    const int total = m + static_cast<int>(w.halo.size());
    w.ptr.resize(static_cast<size_t>(total) + 1, w.ptr.back());  // halo: no columns
    w.set.assign(static_cast<size_t>(total), 1);
    std::fill(w.set.begin(), w.set.begin() + m, 0);
    w.order.resize(static_cast<size_t>(total));
    double control[CAMD_CONTROL];
    double info[CAMD_INFO];
    camd_defaults(control);
    const int status =
        camd_order(total, w.ptr.data(), w.adj.data(), w.order.data(), control, info, w.set.data());
    for (const int v : ids) w.local[static_cast<size_t>(v)] = -1;
    for (const int u : w.halo) w.local[static_cast<size_t>(u)] = -1;
    bool ok = status == CAMD_OK || status == CAMD_OK_BUT_JUMBLED;
    for (int k = 0; ok && k < m; ++k) ok = w.order[static_cast<size_t>(k)] < m;
    for (int k = 0; k < m; ++k)  // CAMD's order, or the given one if CAMD failed
      perm_[static_cast<size_t>(lo + k)] =
          ids[static_cast<size_t>(ok ? w.order[static_cast<size_t>(k)] : k)];
  }

  const Graph& g_;
  const NestedDissectionOptions& opt_;
  std::vector<int> perm_;
  int top_a_ = 0, top_b_ = 0;  //!< sizes of the two sides of the first split (root task only)
  tbb::enumerable_thread_specific<LeafScratch> scratch_;
};

}  // namespace

NestedDissection nested_dissection(const SparseMatrix& A, const NestedDissectionOptions& options) {
  if (A.rows() != A.cols())
    throw InputError("nested_dissection_ordering needs a square matrix, got " +
                     std::to_string(A.rows()) + "x" + std::to_string(A.cols()));
  if (options.leaf_size < 1)
    throw InputError("nested_dissection_ordering: leaf_size must be at least 1, got " +
                     std::to_string(options.leaf_size));
  if (options.refinement_passes < 0)
    throw InputError("nested_dissection_ordering: refinement_passes must be >= 0, got " +
                     std::to_string(options.refinement_passes));
  if (!(options.first_split_min_share > 0.0 && options.first_split_min_share <= 0.5))
    throw InputError("nested_dissection_ordering: first_split_min_share must be in (0, 0.5], got " +
                     std::to_string(options.first_split_min_share));
  // Renumbered by breadth-first search (each component from its first vertex): the dissection's
  // many passes then touch nearby memory. A known symmetric pattern is read from A directly.
  std::vector<int> old_of;
  Graph h;
  if (options.symmetric_pattern) {
    h = bfs_renumbered(static_cast<int>(A.rows()), MatrixRows{A}, old_of);
  } else {
    const Graph g = symmetric_graph(A);
    h = bfs_renumbered(g.n, GraphRows{g}, old_of);
  }
  NestedDissection nd = Dissector(h, options).run();
  for (int& p : nd.perm) p = old_of[static_cast<size_t>(p)];
  return nd;
}

std::vector<int> nested_dissection_ordering(const SparseMatrix& A,
                                            const NestedDissectionOptions& options) {
  return nested_dissection(A, options).perm;
}

std::vector<int> nested_dissection_ordering(const SparseMatrix& A, int leaf_size) {
  NestedDissectionOptions options;
  options.leaf_size = leaf_size;
  return nested_dissection_ordering(A, options);
}

}  // namespace mercator
