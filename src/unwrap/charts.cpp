// Charts of unwrap(): the face graph, growth from seeds along the normal field, disc checks,
// splits and merges. Charts are sets of input faces; seams run along existing edges only.
#include "unwrap/detail/unwrap_detail.hpp"

#include <mercator/core/flat_mesh.hpp>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <Eigen/Geometry>
#include <mercator/error.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <queue>
#include <set>
#include <tuple>
#include <unordered_map>
#include <unordered_set>
#include <utility>

namespace mercator::unwrap_detail {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
}

void compute_face_geometry(FaceGraph& g) {
  g.normal.assign(g.num_faces, Vec3::Zero());
  g.centroid.assign(g.num_faces, Vec3::Zero());
  g.area.assign(g.num_faces, 0.0);
  for (int f = 0; f < g.num_faces; ++f) {
    const Vec3 a = g.point(g.tri[3 * f]), b = g.point(g.tri[3 * f + 1]),
               c = g.point(g.tri[3 * f + 2]);
    const Vec3 n = (b - a).cross(c - a);
    const double len = n.norm();
    g.area[f] = 0.5 * len;
    if (len > 0.0) g.normal[f] = n / len;
    g.centroid[f] = (a + b + c) / 3.0;
  }
}

void find_neighbours(const SurfaceMesh& mesh, FaceGraph& g) {
  g.across.assign(3 * static_cast<std::size_t>(g.num_faces), -1);
  for (const Face f : mesh.faces()) {
    Halfedge h = mesh.halfedge(f);
    for (int k = 0; k < 3; ++k, h = mesh.next(h)) {
      const Face o = mesh.face(mesh.opposite(h));
      g.across[3 * f.idx() + k] = o == mesh.null_face() ? -1 : static_cast<int>(o.idx());
    }
  }
}

void block_edges(FaceGraph& g, const UnwrapOptions& options) {
  g.blocked.assign(3 * static_cast<std::size_t>(g.num_faces), 0);
  std::unordered_set<std::uint64_t> seams;
  if (!options.seams.empty()) {
    std::unordered_set<std::uint64_t> edges;
    for (int c = 0; c < 3 * g.num_faces; ++c)
      edges.insert(edge_key(g.tri[c], g.tri[c - c % 3 + (c % 3 + 1) % 3]));
    for (const auto& s : options.seams) {
      if (s[0] < 0 || s[1] < 0 || s[0] >= g.num_vertices || s[1] >= g.num_vertices ||
          edges.count(edge_key(s[0], s[1])) == 0)
        throw InputError("unwrap: seam " + std::to_string(s[0]) + " " + std::to_string(s[1]) +
                         " is no edge of the mesh; give pairs of vertex ids joined by an edge");
      seams.insert(edge_key(s[0], s[1]));
    }
  }
  const double crease_cos = std::cos(options.crease_angle * kPi / 180.0);
  for (int f = 0; f < g.num_faces; ++f)
    for (int k = 0; k < 3; ++k) {
      const int o = g.across[3 * f + k];
      if (o < 0) {
        g.blocked[3 * f + k] = 1;
        continue;
      }
      const bool crease = g.normal[f].dot(g.normal[o]) < crease_cos;
      const bool seam =
          !seams.empty() && seams.count(edge_key(g.tri[3 * f + k], g.tri[3 * f + (k + 1) % 3]));
      if (crease || seam) g.blocked[3 * f + k] = 1;
      if (crease && f < o) ++g.crease_edges;
    }
}

//! Face labels as grow_from_seeds reads and writes them: -2 for a face it may take, -1 for one
//! it may not, the seed's label once taken. MeshLabels: an array over the whole mesh.
struct MeshLabels {
  std::vector<int>& label;
  [[nodiscard]] int get(int f) const { return label[f]; }
  void set(int f, int l) { label[f] = l; }
};

//! The faces of one chart on a ScratchIndex (label + 2 stored; a face outside the chart reads
//! -1): no array over the whole mesh per split.
class ChartLabels {
 public:
  explicit ChartLabels(const FaceGraph& g) : shifted_(g.num_faces) {}
  [[nodiscard]] int get(int f) const {
    const int s = shifted_.get(f);
    return s < 0 ? -1 : s - 2;
  }
  void set(int f, int l) { shifted_.set(f, l + 2); }

 private:
  ScratchIndex shifted_;
};

//! Multi-source Dijkstra over unblocked edges inside `member` (label.get(f) == -2 marks a face
//! that may be taken); the cost of a step is the centroid distance times (2 - n_f . n_seed).
template <class Labels>
void grow_from_seeds(const FaceGraph& g, const std::vector<int>& seeds, Labels& label,
                     int first_label) {
  using Item = std::pair<double, int>;
  constexpr double kUnreached = std::numeric_limits<double>::infinity();
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  ScratchIndex slot(g.num_faces);  // face reached in this call -> its entry in dist
  std::vector<double> dist;
  auto distance = [&](int f) {
    const int s = slot.get(f);
    return s < 0 ? kUnreached : dist[s];
  };
  auto set_distance = [&](int f, double d) {
    if (const int s = slot.get(f); s >= 0) {
      dist[s] = d;
      return;
    }
    slot.set(f, static_cast<int>(dist.size()));
    dist.push_back(d);
  };
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    label.set(seeds[i], first_label + static_cast<int>(i));
    set_distance(seeds[i], 0.0);
    queue.emplace(0.0, seeds[i]);
  }
  while (!queue.empty()) {
    const auto [d, f] = queue.top();
    queue.pop();
    if (d > distance(f)) continue;
    const int l = label.get(f);
    const Vec3& seed_normal = g.normal[seeds[l - first_label]];
    for (int k = 0; k < 3; ++k) {
      const int o = g.across[3 * f + k];
      if (o < 0 || g.blocked[3 * f + k]) continue;
      const double old = distance(o);
      if (label.get(o) != -2 && old == kUnreached) continue;  // not ours to take
      const double next =
          d + (g.centroid[o] - g.centroid[f]).norm() * (2.0 - g.normal[o].dot(seed_normal));
      if (next < old) {
        label.set(o, l);
        set_distance(o, next);
        queue.emplace(next, o);
      }
    }
  }
}

//! The face of `faces` farthest (hops over unblocked edges, then index) from `from`.
int farthest_face(const FaceGraph& g, const std::vector<int>& faces, int from, ScratchIndex& mark,
                  int tag) {
  for (int f : faces) mark.set(f, tag);
  std::vector<int> frontier{from}, next;
  mark.set(from, tag + 1);
  int last = from;
  while (!frontier.empty()) {
    last = *std::min_element(frontier.begin(), frontier.end());
    next.clear();
    for (int f : frontier)
      for (int k = 0; k < 3; ++k) {
        const int o = g.across[3 * f + k];
        if (mark.get(o) == tag) {
          mark.set(o, tag + 1);
          next.push_back(o);
        }
      }
    frontier.swap(next);
  }
  return last;
}

//! Sequential growth: a chart takes the cheapest neighbouring face while its normal stays within
//! max_normal_angle of the chart's area-weighted mean normal; then the next seed starts.
void grow_by_normal_cone(const FaceGraph& g, const UnwrapOptions& options, std::vector<int>& chart,
                         int& count) {
  const double cone_cos = std::cos(options.max_normal_angle * kPi / 180.0);
  using Item = std::pair<double, int>;
  std::vector<int> in_queue(g.num_faces, -1);
  for (int seed = 0; seed < g.num_faces; ++seed) {
    if (chart[seed] != -1) continue;
    const int c = count++;
    Vec3 sum = g.normal[seed] * std::max(g.area[seed], 1e-300);
    chart[seed] = c;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    auto push_neighbours = [&](int f) {
      for (int k = 0; k < 3; ++k) {
        const int o = g.across[3 * f + k];
        if (o < 0 || g.blocked[3 * f + k] || chart[o] != -1 || in_queue[o] == c) continue;
        in_queue[o] = c;
        queue.emplace(1.0 - g.normal[o].dot(sum.normalized()), o);
      }
    };
    push_neighbours(seed);
    while (!queue.empty()) {
      const auto [cost, f] = queue.top();
      queue.pop();
      if (chart[f] != -1) continue;
      const Vec3 mean = sum.normalized();
      const double now = 1.0 - g.normal[f].dot(mean);
      if (now > cost + 1e-12) {  // the mean normal moved: re-queue with the current cost
        queue.emplace(now, f);
        continue;
      }
      if (g.normal[f].dot(mean) < cone_cos) continue;
      chart[f] = c;
      sum += g.normal[f] * g.area[f];
      push_neighbours(f);
    }
  }
}

//! charts = N: N seeds by farthest-point sampling over the dual graph (hops), grown together.
void grow_from_n_seeds(const FaceGraph& g, int n, std::vector<int>& chart, int& count) {
  std::vector<int> seeds;
  std::vector<int> hops(g.num_faces, -1);
  auto bfs_from = [&](int s) {
    std::vector<int> frontier{s}, next;
    hops[s] = 0;
    for (int d = 1; !frontier.empty(); ++d) {
      next.clear();
      for (int f : frontier)
        for (int k = 0; k < 3; ++k) {
          const int o = g.across[3 * f + k];
          if (o >= 0 && !g.blocked[3 * f + k] && (hops[o] < 0 || hops[o] > d)) {
            hops[o] = d;
            next.push_back(o);
          }
        }
      frontier.swap(next);
    }
  };
  while (static_cast<int>(seeds.size()) < n) {
    int pick = -1;
    for (int f = 0; f < g.num_faces; ++f) {
      if (hops[f] < 0) {  // unreached (another component): take it at once
        pick = f;
        break;
      }
      if (pick < 0 || hops[f] > hops[pick]) pick = f;
    }
    if (pick < 0 || hops[pick] == 0) break;
    seeds.push_back(pick);
    bfs_from(pick);
  }
  std::fill(chart.begin(), chart.end(), -2);
  MeshLabels labels{chart};
  grow_from_seeds(g, seeds, labels, 0);
  count = static_cast<int>(seeds.size());
  for (int f = 0; f < g.num_faces; ++f)  // faces cut off by creases: charts of their own
    if (chart[f] == -2) {
      std::vector<int> one{f};
      grow_from_seeds(g, one, labels, count++);
    }
}

}  // namespace

namespace {

//! Per thread, the arrays of the ScratchIndex scopes open on it (innermost last).
struct ScratchPool {
  std::vector<std::unique_ptr<std::vector<int>>> arrays;
  std::size_t open = 0;
};
thread_local ScratchPool scratch_pool;

}  // namespace

ScratchIndex::ScratchIndex(std::size_t size) {
  ScratchPool& pool = scratch_pool;
  if (pool.open == pool.arrays.size()) pool.arrays.push_back(std::make_unique<std::vector<int>>());
  slots_ = pool.arrays[pool.open++].get();
  if (slots_->size() < size) slots_->resize(size, -1);
}

ScratchIndex::~ScratchIndex() {
  for (int id : touched_) (*slots_)[id] = -1;
  --scratch_pool.open;
}

FaceGraph build_face_graph(const SurfaceMesh& mesh, const UnwrapOptions& options) {
  FlatMesh flat;
  try {
    flat = flatten(mesh);
  } catch (const InputError& e) {
    throw TopologyError(std::string("unwrap: ") + e.what() +
                        "; the unwrapper needs a manifold triangle mesh: repair it first");
  }
  FaceGraph g;
  g.num_vertices = flat.num_vertices;
  g.num_faces = flat.num_faces;
  g.positions = std::move(flat.positions);
  g.tri = std::move(flat.triangles);
  for (double x : g.positions)
    if (!std::isfinite(x))
      throw InputError("unwrap: a vertex has a non-finite coordinate; fix or remove it");
  compute_face_geometry(g);
  find_neighbours(mesh, g);
  block_edges(g, options);
  return g;
}

std::vector<int> grow_charts(const FaceGraph& g, const UnwrapOptions& options) {
  std::vector<int> chart(g.num_faces, -1);
  int count = 0;
  if (options.charts > 0)
    grow_from_n_seeds(g, options.charts, chart, count);
  else
    grow_by_normal_cone(g, options, chart, count);
  return chart;
}

std::vector<std::vector<int>> charts_as_lists(const std::vector<int>& chart_of_face, int count) {
  std::vector<std::vector<int>> lists(count);
  for (int f = 0; f < static_cast<int>(chart_of_face.size()); ++f)
    lists[chart_of_face[f]].push_back(f);
  return lists;
}

int merge_tiny_charts(const FaceGraph& g, std::vector<int>& chart, int min_faces) {
  int count = 0;
  for (int c : chart) count = std::max(count, c + 1);
  std::vector<int> size(count, 0);
  for (int c : chart) ++size[c];
  std::vector<int> target(count);
  std::iota(target.begin(), target.end(), 0);
  const auto lists = charts_as_lists(chart, count);
  int merges = 0;
  for (int c = 0; c < count; ++c) {
    if (size[c] >= min_faces) continue;
    std::unordered_map<int, double> shared;
    for (int f : lists[c])
      for (int k = 0; k < 3; ++k) {
        const int o = g.across[3 * f + k];
        if (o < 0 || g.blocked[3 * f + k]) continue;
        int t = target[chart[o]];
        while (target[t] != t) t = target[t];
        if (t == c) continue;
        shared[t] += (g.point(g.tri[3 * f + k]) - g.point(g.tri[3 * f + (k + 1) % 3])).norm();
      }
    int best = -1;
    for (const auto& [t, len] : shared)
      if (best < 0 || len > shared[best] || (len == shared[best] && t < best)) best = t;
    if (best < 0) continue;
    target[c] = best;
    size[best] += size[c];
    ++merges;
  }
  std::vector<int> renumber(count, -1);
  int next = 0;
  for (int f = 0; f < g.num_faces; ++f) {
    int t = chart[f];
    while (target[t] != t) t = target[t];
    if (renumber[t] < 0) renumber[t] = next++;
    chart[f] = renumber[t];
  }
  return merges;
}

bool is_disc(const FaceGraph& g, const std::vector<int>& faces) {
  if (faces.empty()) return false;
  constexpr int kIn = 0, kSeen = 1;
  ScratchIndex face_state(g.num_faces);
  for (int f : faces) face_state.set(f, kIn);
  // Edge-connected.
  std::vector<int> stack{faces[0]};
  face_state.set(faces[0], kSeen);
  std::size_t seen = 1;
  while (!stack.empty()) {
    const int f = stack.back();
    stack.pop_back();
    for (int k = 0; k < 3; ++k) {
      const int o = g.across[3 * f + k];
      if (face_state.get(o) == kIn) {
        face_state.set(o, kSeen);
        ++seen;
        stack.push_back(o);
      }
    }
  }
  if (seen != faces.size()) return false;
  // Boundary edges (directed along the faces) and the vertex conditions: per vertex the next
  // one along the boundary, or kNoNext.
  const int kNoNext = g.num_vertices;
  ScratchIndex next_on_boundary(g.num_vertices);
  std::size_t vertices = 0, boundary_edges = 0, interior_edge_sides = 0;
  int start = -1;
  for (int f : faces)
    for (int k = 0; k < 3; ++k) {
      const int a = g.tri[3 * f + k], b = g.tri[3 * f + (k + 1) % 3];
      if (next_on_boundary.get(a) < 0) {
        next_on_boundary.set(a, kNoNext);
        ++vertices;
      }
      if (face_state.get(g.across[3 * f + k]) >= 0) {
        ++interior_edge_sides;
      } else if (next_on_boundary.get(a) != kNoNext) {
        return false;  // two boundary edges leave a: a pinched vertex
      } else {
        next_on_boundary.set(a, b);
        ++boundary_edges;
        start = a;
      }
    }
  const long edges = static_cast<long>(interior_edge_sides / 2 + boundary_edges);
  const long chi = static_cast<long>(vertices) - edges + static_cast<long>(faces.size());
  if (chi != 1 || boundary_edges == 0) return false;
  // One loop: walk from a boundary vertex.
  std::size_t steps = 0;
  int v = start;
  do {
    v = next_on_boundary.get(v);
    if (v == kNoNext) return false;
    ++steps;
  } while (v != start && steps <= boundary_edges);
  return v == start && steps == boundary_edges;
}

std::array<int, 2> blocked_edge_inside(const FaceGraph& g, const std::vector<int>& faces) {
  ScratchIndex in(g.num_faces);
  for (int f : faces) in.set(f, 0);
  for (int f : faces)
    for (int k = 0; k < 3; ++k) {
      const int o = g.across[3 * f + k];
      if (g.blocked[3 * f + k] && in.get(o) >= 0) return {f, o};
    }
  return {-1, -1};
}

std::string topology_failure(const FaceGraph& g, const std::vector<int>& faces) {
  if (!is_disc(g, faces)) return "disc";
  if (blocked_edge_inside(g, faces)[0] >= 0) return "seam";
  return {};
}

std::array<std::vector<int>, 2> split_in_two(const FaceGraph& g, const std::vector<int>& faces) {
  ScratchIndex mark(g.num_faces);
  int a = -1, b = -1;
  if (const auto inside = blocked_edge_inside(g, faces); inside[0] >= 0) {
    a = inside[0];
    b = inside[1];
  } else {
    a = farthest_face(g, faces, faces[0], mark, 10);
    b = farthest_face(g, faces, a, mark, 20);
  }
  ChartLabels label(g);
  for (int f : faces) label.set(f, -2);
  std::vector<int> seeds{a, b};
  if (a == b) seeds = {faces.front(), faces.back()};
  grow_from_seeds(g, seeds, label, 0);
  std::array<std::vector<int>, 2> halves;
  for (int f : faces) {
    // A face reached by neither seed (only across blocked edges, not expected): the first half.
    halves[label.get(f) == 1 ? 1 : 0].push_back(f);
  }
  if (halves[1].empty() || halves[0].empty()) {  // degenerate: split by index
    halves = {};
    for (std::size_t i = 0; i < faces.size(); ++i)
      halves[2 * i < faces.size() ? 0 : 1].push_back(faces[i]);
  }
  return halves;
}

}  // namespace mercator::unwrap_detail

namespace mercator::unwrap_detail {
namespace {

//! Shared unblocked edge length between every two neighbouring charts, and every chart's whole
//! boundary length (mesh border and seams).
struct ChartAdjacency {
  std::map<std::pair<int, int>, double> shared;  //!< (lower chart, higher chart) -> length
  std::vector<double> perimeter;
};

ChartAdjacency chart_adjacency(const FaceGraph& g, const std::vector<int>& owner, int count) {
  ChartAdjacency adj;
  adj.perimeter.assign(count, 0.0);
  for (int f = 0; f < g.num_faces; ++f)
    for (int k = 0; k < 3; ++k) {
      const int o = g.across[3 * f + k];
      if (o >= 0 && owner[o] == owner[f]) continue;
      const double len = (g.point(g.tri[3 * f + k]) - g.point(g.tri[3 * f + (k + 1) % 3])).norm();
      adj.perimeter[owner[f]] += len;
      if (o > f && !g.blocked[3 * f + k])
        adj.shared[{std::min(owner[f], owner[o]), std::max(owner[f], owner[o])}] += len;
    }
  return adj;
}

//! Pairs sharing less than this share of the smaller chart's boundary are not tried: their union
//! would be a thin or star-like shape that packs badly and rarely flattens well.
constexpr double kMinSharedBoundary = 0.1;
//! Merged charts must fill this share of their convex hull (grown charts: min_hull_fill), so that
//! merging does not leave holes in the packing.
constexpr double kMergedHullFill = 0.8;
//! All merge trials together flatten at most this many times the mesh's faces (a bound on the
//! time: lion-head loop1 ends with 75 charts at 4, 44 at 8, 39 without a bound).
constexpr double kMergeBudget = 8.0;

struct MergeCandidate {
  std::size_t faces;  //!< of the union: its flattening's cost
  double score;       //!< shared length over the smaller chart's perimeter
  int a, b;           //!< chart indices
};

//! Disjoint pairs, smallest union first (most merges for the work), none tried before, at most
//! `budget` faces in all.
std::vector<std::array<int, 2>> pick_disjoint_pairs(const ChartAdjacency& adj,
                                                    const std::vector<FlatChart>& charts,
                                                    const std::vector<long>& ids,
                                                    const std::set<std::pair<long, long>>& failed,
                                                    double& budget) {
  std::vector<MergeCandidate> candidates;
  for (const auto& [pair, len] : adj.shared) {
    const auto [a, b] = pair;
    if (failed.count({std::min(ids[a], ids[b]), std::max(ids[a], ids[b])})) continue;
    const double score = len / std::min(adj.perimeter[a], adj.perimeter[b]);
    if (score < kMinSharedBoundary) continue;
    candidates.push_back({charts[a].faces.size() + charts[b].faces.size(), score, a, b});
  }
  std::sort(candidates.begin(), candidates.end(), [](const auto& x, const auto& y) {
    return std::tie(x.faces, y.score, x.a, x.b) < std::tie(y.faces, x.score, y.a, y.b);
  });
  std::vector<char> used(adj.perimeter.size(), 0);
  std::vector<std::array<int, 2>> pairs;
  for (const auto& c : candidates) {
    if (used[c.a] || used[c.b] || static_cast<double>(c.faces) > budget) continue;
    used[c.a] = used[c.b] = 1;
    budget -= static_cast<double>(c.faces);
    pairs.push_back({c.a, c.b});
  }
  return pairs;
}

//! work(i) for every i of `order`, on all threads, each free thread taking the next index (so the
//! first, most costly ones start first and no core idles at the end of a round while the other
//! solves its largest trial); each call isolated, so that a thread waiting for its own nested
//! work never starts another index inside it. The caller stores results by index: they do not
//! depend on the schedule.
template <class Work>
void run_in_order(const std::vector<std::size_t>& order, const Work& work) {
  std::atomic<std::size_t> next{0};
  const int workers = std::max(
      1, std::min(tbb::this_task_arena::max_concurrency(), static_cast<int>(order.size())));
  tbb::parallel_for(0, workers, [&](int) {
    for (std::size_t k = next++; k < order.size(); k = next++)
      tbb::this_task_arena::isolate([&] { work(order[k]); });
  });
}

//! A pair is flattened only when the two flat charts, glued along their shared vertices by the
//! rotation and translation that fits them best (2D Procrustes; both are at 3D-area scale), fill
//! at least this share of the hull fill the union needs. The union's own flattening is close to
//! the glued layout (both halves have E_M near 2), so a glued layout far below the bound predicts
//! the "shape" failure without a MIPS solve. 0.94 x 0.8 = 0.75: on bunny00, elephant and
//! lion-head loop1 no pair that merged had a glued fill below 0.77.
constexpr double kGluedFillSlack = 0.94;
//! flatten.cpp's share of min_hull_fill for a chart bounded only by blocked edges.
constexpr double kCreaseBoundedFill = 0.75;

//! Chart b laid onto chart a by the rotation and translation that fit their shared vertices best
//! (2D Procrustes; both charts are at 3D-area scale).
struct Glue {
  bool ok = false;             //!< the charts share at least two vertices
  bool crease_bounded = true;  //!< every boundary edge of the union is blocked
  double cos = 1.0, sin = 0.0;
  Vec2 from = Vec2::Zero(), to = Vec2::Zero();  //!< centroids of the shared vertices in b, a
  [[nodiscard]] Vec2 apply(const Vec2& p) const {
    const Vec2 u = p - from;
    return {to.x() + cos * u.x() - sin * u.y(), to.y() + sin * u.x() + cos * u.y()};
  }
};

Glue glue_pair(const FaceGraph& g, const std::vector<int>& owner, const FlatChart& a,
               const FlatChart& b, int ia, int ib) {
  Glue glue;
  std::unordered_map<int, Vec2> uv_a;  // shared vertex -> uv in a
  for (std::size_t i = 0; i < a.faces.size(); ++i) {
    const int f = a.faces[i];
    for (int k = 0; k < 3; ++k) {
      const int o = g.across[3 * f + k];
      if (o >= 0 && owner[o] == ia) continue;
      if (o >= 0 && owner[o] != ib && !g.blocked[3 * f + k]) glue.crease_bounded = false;
      if (o < 0 || owner[o] != ib) continue;
      uv_a.emplace(g.tri[3 * f + k], a.uv[i][k]);
      uv_a.emplace(g.tri[3 * f + (k + 1) % 3], a.uv[i][(k + 1) % 3]);
    }
  }
  std::vector<std::pair<Vec2, Vec2>> matches;  // (uv in b, uv in a)
  std::unordered_set<int> matched;
  for (std::size_t i = 0; i < b.faces.size(); ++i) {
    const int f = b.faces[i];
    for (int k = 0; k < 3; ++k) {
      const int o = g.across[3 * f + k];
      if (o >= 0 && owner[o] != ib && owner[o] != ia && !g.blocked[3 * f + k])
        glue.crease_bounded = false;
      const auto it = uv_a.find(g.tri[3 * f + k]);
      if (it != uv_a.end() && matched.insert(it->first).second)
        matches.emplace_back(b.uv[i][k], it->second);
    }
  }
  if (matches.size() < 2) return glue;
  for (const auto& [pb, pa] : matches) {
    glue.from += pb;
    glue.to += pa;
  }
  glue.from /= static_cast<double>(matches.size());
  glue.to /= static_cast<double>(matches.size());
  double dot = 0.0, cross = 0.0;
  for (const auto& [pb, pa] : matches) {
    const Vec2 u = pb - glue.from, v = pa - glue.to;
    dot += u.dot(v);
    cross += u.x() * v.y() - u.y() * v.x();
  }
  const double angle = std::atan2(cross, dot);
  glue.cos = std::cos(angle);
  glue.sin = std::sin(angle);
  glue.ok = true;
  return glue;
}

//! The uv of chart c's boundary vertices (each once: the start of its boundary edge), through
//! `map`: a flip-free chart's hull is its boundary's.
template <class Map>
void append_boundary_uv(const FaceGraph& g, const std::vector<int>& owner, const FlatChart& chart,
                        int c, const Map& map, std::vector<Vec2>& points) {
  for (std::size_t i = 0; i < chart.faces.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const int o = g.across[3 * chart.faces[i] + k];
      if (o < 0 || owner[o] != c) points.push_back(map(chart.uv[i][k]));
    }
}

//! Hull fill (uv area over convex hull area) of charts a and b glued rigidly; 1 (no evidence
//! against the merge) when they could not be glued.
double glued_hull_fill(const FaceGraph& g, const std::vector<int>& owner, const FlatChart& a,
                       const FlatChart& b, int ia, int ib, const Glue& glue) {
  if (!glue.ok) return 1.0;
  std::vector<Vec2> points;
  points.reserve(a.boundary_edges + b.boundary_edges);
  append_boundary_uv(
      g, owner, a, ia, [](const Vec2& p) { return p; }, points);
  append_boundary_uv(
      g, owner, b, ib, [&](const Vec2& p) { return glue.apply(p); }, points);
  const std::vector<Vec2> hull = convex_hull(std::move(points));
  double hull_area = 0.0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Vec2& p = hull[i];
    const Vec2& q = hull[(i + 1) % hull.size()];
    hull_area += 0.5 * (p.x() * q.y() - p.y() * q.x());
  }
  return hull_area > 0.0 ? (a.area + b.area) / hull_area : 1.0;
}

//! True when the glued layout of the pair already fills its hull so badly that the union would
//! fail flatten_chart's shape check (the same thresholds as there, times kGluedFillSlack).
bool glued_shape_fails(const FaceGraph& g, const std::vector<int>& owner, const FlatChart& a,
                       const FlatChart& b, int ia, int ib, const Glue& glue, double min_hull_fill) {
  if (!(min_hull_fill > 0.0)) return false;
  const double need = (glue.crease_bounded ? kCreaseBoundedFill : 1.0) * min_hull_fill;
  return glued_hull_fill(g, owner, a, b, ia, ib, glue) < kGluedFillSlack * need;
}

//! Rings over which the mismatch of the glued charts at their shared vertices is spread, per
//! mismatch over the mean uv edge length (the spread deforms each triangle by about 1/6 of it).
constexpr double kFeatherRingsPerMismatch = 6.0;
constexpr int kMaxFeatherRings = 4096;

//! Per local vertex, its neighbours over the faces (once per face they share), compressed rows.
struct Adjacency {
  std::vector<int> start, next;
};

Adjacency side_adjacency(const FaceGraph& g, const std::vector<int>& faces, const ScratchIndex& id,
                         std::size_t n) {
  std::vector<int> corner_ids;
  corner_ids.reserve(3 * faces.size());
  for (int f : faces)
    for (int k = 0; k < 3; ++k) corner_ids.push_back(id.get(g.tri[3 * f + k]));
  Adjacency adj;
  adj.start.assign(n + 1, 0);
  for (int v : corner_ids) adj.start[v + 1] += 2;
  for (std::size_t v = 0; v < n; ++v) adj.start[v + 1] += adj.start[v];
  adj.next.resize(adj.start[n]);
  std::vector<int> fill(adj.start.begin(), adj.start.end() - 1);
  for (std::size_t c = 0; c < corner_ids.size(); c += 3)
    for (int k = 0; k < 3; ++k)
      for (int j = 1; j < 3; ++j) adj.next[fill[corner_ids[c + k]]++] = corner_ids[c + (k + j) % 3];
  return adj;
}

//! Rings 1 .. rings - 1 around the ring-0 vertices (breadth first): each vertex of ring r takes
//! the mean shift of its ring r - 1 neighbours (counted once per shared face).
void spread_by_rings(const Adjacency& adj, int rings, std::vector<int>& ring,
                     std::vector<Vec2>& shift) {
  std::vector<int> frontier, next;
  for (std::size_t v = 0; v < ring.size(); ++v)
    if (ring[v] == 0) frontier.push_back(static_cast<int>(v));
  std::vector<Vec2> sum(ring.size(), Vec2::Zero());
  std::vector<int> count(ring.size(), 0);
  for (int r = 1; r < rings && !frontier.empty(); ++r) {
    next.clear();
    for (int u : frontier)
      for (int i = adj.start[u]; i < adj.start[u + 1]; ++i) {
        const int v = adj.next[i];
        if (ring[v] >= 0 && ring[v] < r) continue;
        if (ring[v] < 0) next.push_back(v);
        ring[v] = r;
        sum[v] += shift[u];
        ++count[v];
      }
    for (int v : next) shift[v] = sum[v] / count[v];
    frontier.swap(next);
  }
}

//! The glued layout with its seam closed: each shared vertex goes to the midpoint of its two
//! positions, and every vertex of either chart moves by its side's displacement, propagated ring
//! by ring from the seam and fading linearly to zero at the last ring, so that no triangle is
//! squeezed (the start of the union's MIPS must flip no face). corner_uv: per corner of the
//! faces of both charts (a's faces first), overwritten.
void close_seam(const FaceGraph& g, const std::vector<std::vector<int>>& side_faces,
                std::vector<std::array<Vec2, 3>>& corner_uv) {
  ScratchIndex id(g.num_vertices);  // mesh vertex -> local vertex
  int n_local = 0;
  for (const auto& faces : side_faces)
    for (int f : faces)
      for (int k = 0; k < 3; ++k)
        if (id.get(g.tri[3 * f + k]) < 0) id.set(g.tri[3 * f + k], n_local++);
  const auto n = static_cast<std::size_t>(n_local);
  std::array<std::vector<Vec2>, 2> pos{std::vector<Vec2>(n), std::vector<Vec2>(n)};
  std::array<std::vector<char>, 2> has{std::vector<char>(n, 0), std::vector<char>(n, 0)};
  std::size_t corner = 0;
  for (int s = 0; s < 2; ++s)
    for (int f : side_faces[s])
      for (int k = 0; k < 3; ++k, ++corner) {
        const int v = id.get(g.tri[3 * f + k]);
        pos[s][v] = corner_uv[corner / 3][corner % 3];
        has[s][v] = 1;
      }
  corner = 0;
  for (int s = 0; s < 2; ++s) {
    std::vector<Vec2> shift(n, Vec2::Zero());
    std::vector<int> ring(n, -1);
    double max_shift = 0.0, edge_sum = 0.0;
    const double share = static_cast<double>(side_faces[s].size()) /
                         static_cast<double>(side_faces[0].size() + side_faces[1].size());
    for (std::size_t v = 0; v < n; ++v)
      if (has[0][v] && has[1][v]) {
        shift[v] = share * (pos[1 - s][v] - pos[s][v]);
        ring[v] = 0;
        max_shift = std::max(max_shift, shift[v].norm());
      }
    for (int f : side_faces[s])
      edge_sum += (pos[s][id.get(g.tri[3 * f])] - pos[s][id.get(g.tri[3 * f + 1])]).norm();
    const double edge = edge_sum / std::max<std::size_t>(side_faces[s].size(), 1);
    const int rings =
        edge > 0.0
            ? std::clamp(static_cast<int>(std::ceil(kFeatherRingsPerMismatch * max_shift / edge)),
                         1, kMaxFeatherRings)
            : 1;
    spread_by_rings(side_adjacency(g, side_faces[s], id, n), rings, ring, shift);
    for (int f : side_faces[s])
      for (int k = 0; k < 3; ++k, ++corner) {
        const int v = id.get(g.tri[3 * f + k]);
        const double fade = ring[v] < 0 ? 0.0 : 1.0 - static_cast<double>(ring[v]) / rings;
        corner_uv[corner / 3][corner % 3] = pos[s][v] + fade * shift[v];
      }
  }
}

//! The union's faces (ascending) and, when the pair could be glued, the glued layout per corner
//! with its seam closed: the start of the union's MIPS.
struct GluedUnion {
  std::vector<int> faces;
  std::vector<std::array<Vec2, 3>> start;
};

GluedUnion glued_union(const FaceGraph& g, const FlatChart& a, const FlatChart& b,
                       const Glue& glue) {
  std::vector<std::array<Vec2, 3>> uv(a.uv);
  uv.reserve(a.faces.size() + b.faces.size());
  for (const auto& tri : b.uv)
    uv.push_back({glue.apply(tri[0]), glue.apply(tri[1]), glue.apply(tri[2])});
  if (glue.ok) close_seam(g, {a.faces, b.faces}, uv);
  std::vector<std::pair<int, int>> order;  // (face, index into a's faces then b's)
  order.reserve(uv.size());
  for (std::size_t i = 0; i < a.faces.size(); ++i) order.emplace_back(a.faces[i], i);
  for (std::size_t i = 0; i < b.faces.size(); ++i)
    order.emplace_back(b.faces[i], a.faces.size() + i);
  std::sort(order.begin(), order.end());
  GluedUnion u;
  u.faces.reserve(order.size());
  for (const auto& [f, i] : order) u.faces.push_back(f);
  if (glue.ok) {
    u.start.reserve(order.size());
    for (const auto& [f, i] : order) u.start.push_back(uv[i]);
  }
  return u;
}

}  // namespace

int merge_flat_charts(const FaceGraph& g, std::vector<FlatChart>& charts,
                      const UnwrapOptions& options) {
  std::vector<long> ids(charts.size());  // stable names: a merged chart gets a new one
  std::iota(ids.begin(), ids.end(), 0L);
  long next_id = static_cast<long>(charts.size());
  std::set<std::pair<long, long>> failed;
  std::vector<int> owner(g.num_faces, -1);
  double budget = kMergeBudget * g.num_faces;
  UnwrapOptions merge_options = options;
  if (options.min_hull_fill > 0.0)
    merge_options.min_hull_fill = std::max(options.min_hull_fill, kMergedHullFill);
  int merges = 0;
  for (;;) {
    for (std::size_t c = 0; c < charts.size(); ++c)
      for (int f : charts[c].faces) owner[f] = static_cast<int>(c);
    const auto pairs = pick_disjoint_pairs(
        chart_adjacency(g, owner, static_cast<int>(charts.size())), charts, ids, failed, budget);
    if (pairs.empty()) break;
    std::vector<FlatChart> merged(pairs.size());
    std::vector<std::size_t> largest_first(pairs.size());  // pairs are smallest union first
    std::iota(largest_first.rbegin(), largest_first.rend(), std::size_t(0));
    run_in_order(largest_first, [&](std::size_t i) {
      const FlatChart& a = charts[pairs[i][0]];
      const FlatChart& b = charts[pairs[i][1]];
      const Glue glue = glue_pair(g, owner, a, b, pairs[i][0], pairs[i][1]);
      if (glued_shape_fails(g, owner, a, b, pairs[i][0], pairs[i][1], glue,
                            merge_options.min_hull_fill)) {
        merged[i].failure = "shape";
        return;
      }
      GluedUnion u = glued_union(g, a, b, glue);
      merged[i] = flatten_chart(g, std::move(u.faces), merge_options,
                                u.start.empty() ? nullptr : &u.start, StartUse::pretest);
    });
    std::vector<char> gone(charts.size(), 0);
    std::vector<FlatChart> kept;
    std::vector<long> kept_ids;
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      const auto [a, b] = pairs[i];
      if (!merged[i].ok) {
        failed.insert({std::min(ids[a], ids[b]), std::max(ids[a], ids[b])});
        continue;
      }
      gone[a] = gone[b] = 1;
      kept.push_back(std::move(merged[i]));
      kept_ids.push_back(next_id++);
      ++merges;
    }
    for (std::size_t c = 0; c < charts.size(); ++c)
      if (!gone[c]) {
        kept.push_back(std::move(charts[c]));
        kept_ids.push_back(ids[c]);
      }
    charts = std::move(kept);
    ids = std::move(kept_ids);
  }
  return merges;
}

}  // namespace mercator::unwrap_detail
