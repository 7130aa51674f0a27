// Greedy edge swaps that lower a discrete smoothness functional (thesis 2.3.2), on flat
// halfedge arrays, in parallel rounds of swaps that share no vertex (Fig. 2.18).
#include <mercator/error.hpp>
#include <mercator/optimize/edge_swap.hpp>

#include "optimize/detail/halfedge_arrays.hpp"

#include <CGAL/boost/graph/Euler_operations.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <numeric>
#include <span>

namespace mercator {

std::string to_string(SmoothnessFunctional f) {
  switch (f) {
    case SmoothnessFunctional::mean_curvature_l2:
      return "F1";
    case SmoothnessFunctional::mean_curvature_l1:
      return "F2";
    case SmoothnessFunctional::gauss_curvature_l1:
      return "F3";
  }
  return "F2";
}

SmoothnessFunctional functional_from_string(const std::string& name) {
  if (name == "F1" || name == "f1") return SmoothnessFunctional::mean_curvature_l2;
  if (name == "F2" || name == "f2") return SmoothnessFunctional::mean_curvature_l1;
  if (name == "F3" || name == "f3") return SmoothnessFunctional::gauss_curvature_l1;
  throw InputError("unknown functional '" + name +
                   "'; use F1 (||H||_2^2), F2 (||H||_1) or F3 (||kappa||_1)");
}

namespace {

using namespace optimize_detail;

//! One vertex's share of the functional (thesis 2.3.2): F1 |H̄|²/S, F2 |H̄|, F3 the integral of
//! |κ1| + |κ2| (2|H̄| where K̄ >= 0, else 2 sqrt(|H̄|² - S K̄)); boundary vertices 2|H̄| in F3.
double vertex_term(SmoothnessFunctional f, double mean, double gauss, double area, bool boundary) {
  switch (f) {
    case SmoothnessFunctional::mean_curvature_l2:
      return area > 0.0 ? mean * mean / area : 0.0;
    case SmoothnessFunctional::mean_curvature_l1:
      return mean;
    case SmoothnessFunctional::gauss_curvature_l1:
      if (boundary || gauss >= 0.0) return 2.0 * mean;
      return 2.0 * std::sqrt(std::max(0.0, mean * mean - area * gauss));
  }
  return mean;
}

//! A swap to be: edge e between (a, b, c) and (b, a, d) becomes (c, d) with the new triangles
//! t1 = (c, d, b) and t2 = (d, c, a); what it changes and its swap value.
struct SwapCandidate {
  int e = -1;
  int a = 0, b = 0, c = 0, d = 0;
  int e_bc = 0, e_db = 0, e_ca = 0, e_ad = 0;  // the quad's edges
  TriangleMeasures t1, t2;
  double diagonal_length = 0, diagonal_term = 0;        // ||cd|| and ||cd|| |β|
  double q_bc = 0, q_db = 0, q_ca = 0, q_ad = 0;        // the quad edges' new ||e|| |β|
  std::array<double, 4> d_mean{}, d_gauss{}, d_area{};  // per a, b, c, d (F1, F3)
  double gain = 0;   // the swap value s_j: functional before minus after
  double scale = 0;  // the functional's local part before the swap (for the tolerance)
};

//! Relative size of a swap value below which it counts as no gain (rounding).
constexpr double kRelativeTolerance = 1e-10;
//! A new triangle whose twice area is below this times its longest squared edge is degenerate
//! (a sliver): such swaps are forbidden.
constexpr double kDegenerate = 1e-12;
//! The valence kept for a pinched vertex (below any count: no swap changes it).
constexpr int kPinched = std::numeric_limits<int>::min() / 2;

class SwapOptimizer {
 public:
  SwapOptimizer(HalfedgeArrays& m, SmoothnessFunctional f) : m_(m), f_(f) { measure_all(); }

  //! Fills s for edge e; false if the swap is forbidden (boundary, valence <= 3, pinched
  //! vertex, degenerate new triangle). Does not test whether (c, d) exists (see swappable).
  //! s.gain is exact where worth_it(s); F2 may give a refused swap an upper bound of it.
  bool evaluate(int e, SwapCandidate& s) const;
  [[nodiscard]] bool worth_it(const SwapCandidate& s) const {
    return s.gain > kRelativeTolerance * s.scale && s.gain > 0.0;
  }
  //! (c, d) is not an edge yet: d is not a neighbour of c. The triangles at c form one fan
  //! (evaluate refuses pinched vertices), so a walk around c, from its corner c -> a of the
  //! evaluated edge, meets every neighbour as the second or third corner of a triangle.
  [[nodiscard]] bool creates_new_edge(const SwapCandidate& s) const {
    bool found = false;
    for_each_outgoing(prev_half(m_.edge_half[s.e]), [&](int slot) {
      found = found || m_.tri[next_half(slot)] == s.d || m_.tri[prev_half(slot)] == s.d;
    });
    return !found;
  }
  //! Swaps s.e. Writes only the two triangles, the slots facing them and the per-vertex values
  //! of the quad's corners: swaps without a common corner may be applied at the same time.
  void apply(const SwapCandidate& s);
  //! Appends the edges whose swap values the applied swap of s changed (Fig. 2.18), some twice.
  void changed_edges(const SwapCandidate& s, std::vector<int>& out) const;
  //! F2 = 1/2 Σ_e ||e|| |β| of the current triangles from the edge terms kept up to date (the
  //! values curvatures_of computes, summed by edge instead of by vertex).
  [[nodiscard]] double mean_curvature_l1() const {
    return 0.5 * std::accumulate(term_.begin(), term_.end(), 0.0);
  }
  [[nodiscard]] int pinched_vertices() const { return pinched_vertices_; }

 private:
  void measure_all();
  //! Gives the pinched vertices the valence kPinched.
  void find_pinched_vertices();
  //! F2 = 1/2 Σ_e ||e|| |β|: the five edges of the butterfly change (thesis 2.3.2). The new β
  //! are first bounded from below by their sines (DihedralSides::lower_bound): a swap that
  //! gains nothing even so is refused without the five atan2 (most evaluations are).
  //! quad_slots: the halfedges of bc, db, ca, ad in the old triangles.
  bool butterfly_gain(const std::array<int, 4>& quad_slots, SwapCandidate& s) const;
  void add_face_edges(int f, std::vector<int>& out) const;
  template <class Fn>
  void for_each_outgoing(int start, Fn&& fn) const;
  [[nodiscard]] double vertex_part(int v, double d_mean, double d_gauss, double d_area) const {
    return vertex_term(f_, mean_[v] + d_mean, gauss_[v] + d_gauss, area_[v] + d_area,
                       boundary_[v] != 0);
  }

  HalfedgeArrays& m_;
  SmoothnessFunctional f_;
  bool per_vertex_ = false;                  // F1, F3: per-vertex sums and the 2-neighbourhood
  std::vector<Vec3> normal_;                 // per face
  std::vector<double> angle_, voronoi_;      // per halfedge slot: its source corner
  std::vector<double> length_, term_;        // per edge: ||e||, ||e|| |β| (0 on the boundary)
  std::vector<double> mean_, gauss_, area_;  // per vertex: |H̄|, K̄, S
  // Per vertex; kPinched at a vertex where two fans meet (never swapped at): evaluate reads one
  // array for both tests.
  std::vector<int> valence_;
  std::vector<std::uint8_t> boundary_;
  int pinched_vertices_ = 0;
};

void SwapOptimizer::measure_all() {
  per_vertex_ = f_ != SmoothnessFunctional::mean_curvature_l1;
  const int faces = m_.num_faces(), n = m_.num_vertices;
  normal_.assign(faces, Vec3::Zero());
  // F2 reads normals only: no angles and Voronoi areas (three atan2 per face)
  angle_.assign(per_vertex_ ? m_.tri.size() : 0, 0.0);
  voronoi_.assign(per_vertex_ ? m_.tri.size() : 0, 0.0);
  mean_.assign(n, 0.0);
  gauss_.assign(n, 0.0);
  area_.assign(n, 0.0);
  boundary_.assign(n, 0);
  valence_.assign(n, 0);
  for_each_index(faces, [&](std::size_t f) {
    const int* t = &m_.tri[3 * f];
    const Vec3 p0 = m_.point(t[0]), p1 = m_.point(t[1]), p2 = m_.point(t[2]);
    if (!per_vertex_) {
      normal_[f] = measure_normal(p0, p1, p2).normal;
      return;
    }
    const TriangleMeasures tm = measure_triangle(p0, p1, p2);
    normal_[f] = tm.normal;
    for (int k = 0; k < 3; ++k)
      angle_[3 * f + k] = tm.angle[k], voronoi_[3 * f + k] = tm.voronoi[k];
  });
  std::vector<double> angle_sum(n, 0.0);
  for (std::size_t s = 0; s < angle_.size(); ++s) {  // the sums in face order, on any thread count
    angle_sum[m_.tri[s]] += angle_[s];
    area_[m_.tri[s]] += voronoi_[s];
  }
  const int edges = m_.num_edges();
  length_.assign(edges, 0.0);
  term_.assign(edges, 0.0);
  for_each_index(edges, [&](std::size_t e) {
    const int h = m_.edge_half[e];
    if (h < 0) return;
    const int g = m_.opp[h];
    length_[e] = (m_.point(m_.tri[next_half(h)]) - m_.point(m_.tri[h])).norm();
    if (g >= 0)
      term_[e] = length_[e] * dihedral_angle(normal_[h / 3], normal_[g / 3]);  // thesis eq. 2.1
  });
  for (int e = 0; e < edges; ++e) {
    const int h = m_.edge_half[e];
    if (h < 0) continue;
    const int a = m_.tri[h], b = m_.tri[next_half(h)];
    ++valence_[a], ++valence_[b];
    if (m_.opp[h] < 0) boundary_[a] = boundary_[b] = 1;
    mean_[a] += 0.25 * term_[e];
    mean_[b] += 0.25 * term_[e];
  }
  for (int v = 0; v < n; ++v)
    gauss_[v] = (boundary_[v] ? std::numbers::pi : 2.0 * std::numbers::pi) - angle_sum[v];
  find_pinched_vertices();
}

template <class Fn>
void SwapOptimizer::for_each_outgoing(int start, Fn&& fn) const {
  for (int s = start;;) {
    fn(s);
    const int p = m_.opp[prev_half(s)];
    if (p == start) return;
    if (p < 0) break;
    s = p;
  }
  for (int s = start;;) {  // hit the boundary: the rest of the fan the other way round
    const int o = m_.opp[s];
    if (o < 0) return;
    s = next_half(o);
    fn(s);
  }
}

void SwapOptimizer::find_pinched_vertices() {
  // A vertex whose corners do not all lie in one fan (two umbrellas meet there).
  const int n = m_.num_vertices;
  std::vector<int> corners(n, 0), first(n, -1);
  for (int s = 0; s < static_cast<int>(m_.tri.size()); ++s) {
    ++corners[m_.tri[s]];
    if (first[m_.tri[s]] < 0) first[m_.tri[s]] = s;
  }
  std::vector<std::uint8_t> pinched(n, 0);
  for_each_index(n, [&](std::size_t v) {
    if (first[v] < 0) return;
    int fan = 0;
    for_each_outgoing(first[v], [&fan](int) { ++fan; });
    pinched[v] = fan != corners[v];
  });
  for (int v = 0; v < n; ++v)
    if (pinched[v]) valence_[v] = kPinched, ++pinched_vertices_;
}

bool SwapOptimizer::evaluate(int e, SwapCandidate& s) const {
  const int h = m_.edge_half[e];
  if (h < 0) return false;
  const int g = m_.opp[h];
  if (g < 0) return false;  // boundary edge
  const int h1 = next_half(h), h2 = prev_half(h), g1 = next_half(g), g2 = prev_half(g);
  s.e = e;
  s.a = m_.tri[h], s.b = m_.tri[h1], s.c = m_.tri[h2], s.d = m_.tri[g2];
  if (s.c == s.d || valence_[s.a] <= 3 || valence_[s.b] <= 3) return false;  // or pinched
  if (valence_[s.c] == kPinched || valence_[s.d] == kPinched) return false;
  const Vec3 pa = m_.point(s.a), pb = m_.point(s.b), pc = m_.point(s.c), pd = m_.point(s.d);
  // F2 reads normals only: the angles and Voronoi areas (six atan2) are for F1 and F3.
  s.t1 = per_vertex_ ? measure_triangle(pc, pd, pb) : measure_normal(pc, pd, pb);
  s.t2 = per_vertex_ ? measure_triangle(pd, pc, pa) : measure_normal(pd, pc, pa);
  const double cd2 = (pd - pc).squaredNorm();
  const double longest1 = std::max({cd2, (pb - pd).squaredNorm(), (pc - pb).squaredNorm()});
  const double longest2 = std::max({cd2, (pa - pc).squaredNorm(), (pd - pa).squaredNorm()});
  if (!(s.t1.twice_area > kDegenerate * longest1) || !(s.t2.twice_area > kDegenerate * longest2))
    return false;
  s.e_bc = m_.edge_of[h1], s.e_ca = m_.edge_of[h2], s.e_ad = m_.edge_of[g1],
  s.e_db = m_.edge_of[g2];
  s.diagonal_length = std::sqrt(cd2);
  if (!per_vertex_) return butterfly_gain({h1, g2, h2, g1}, s);
  // ||e|| |β| of a quad edge between a new triangle and the outer one (0 on the boundary).
  auto quad_term = [this](int slot, int edge, const Vec3& n) {
    const int o = m_.opp[slot];
    return o < 0 ? 0.0 : length_[edge] * dihedral_angle(n, normal_[o / 3]);
  };
  s.q_bc = quad_term(h1, s.e_bc, s.t1.normal);
  s.q_db = quad_term(g2, s.e_db, s.t1.normal);
  s.q_ca = quad_term(h2, s.e_ca, s.t2.normal);
  s.q_ad = quad_term(g1, s.e_ad, s.t2.normal);
  s.diagonal_term = s.diagonal_length * dihedral_angle(s.t1.normal, s.t2.normal);
  const double dbc = s.q_bc - term_[s.e_bc], ddb = s.q_db - term_[s.e_db];
  const double dca = s.q_ca - term_[s.e_ca], dad = s.q_ad - term_[s.e_ad];
  s.d_mean = {0.25 * (-term_[e] + dca + dad), 0.25 * (-term_[e] + dbc + ddb),
              0.25 * (s.diagonal_term + dbc + dca), 0.25 * (s.diagonal_term + dad + ddb)};
  // Corner slots before: a at h, g1; b at h1, g; c at h2; d at g2. After: t1 = (c, d, b),
  // t2 = (d, c, a).
  s.d_gauss = {angle_[h] + angle_[g1] - s.t2.angle[2], angle_[h1] + angle_[g] - s.t1.angle[2],
               angle_[h2] - s.t1.angle[0] - s.t2.angle[1],
               angle_[g2] - s.t1.angle[1] - s.t2.angle[0]};
  s.d_area = {s.t2.voronoi[2] - voronoi_[h] - voronoi_[g1],
              s.t1.voronoi[2] - voronoi_[h1] - voronoi_[g],
              s.t1.voronoi[0] + s.t2.voronoi[1] - voronoi_[h2],
              s.t1.voronoi[1] + s.t2.voronoi[0] - voronoi_[g2]};
  const std::array<int, 4> v = {s.a, s.b, s.c, s.d};
  s.scale = 0.0;
  s.gain = 0.0;
  for (int i = 0; i < 4; ++i) {
    const double before = vertex_part(v[i], 0.0, 0.0, 0.0);
    s.scale += before;
    s.gain += before - vertex_part(v[i], s.d_mean[i], s.d_gauss[i], s.d_area[i]);
  }
  return true;
}

bool SwapOptimizer::butterfly_gain(const std::array<int, 4>& quad_slots, SwapCandidate& s) const {
  const std::array<int, 4> edges = {s.e_bc, s.e_db, s.e_ca, s.e_ad};
  const std::array<const Vec3*, 4> inner = {&s.t1.normal, &s.t1.normal, &s.t2.normal, &s.t2.normal};
  std::array<DihedralSides, 5> sides;  // the quad edges (their new β), then the diagonal
  std::array<double, 5> length{};
  double before = term_[s.e], bound = 0.0;
  for (int i = 0; i < 4; ++i) {
    before += term_[edges[i]];
    if (const int o = m_.opp[quad_slots[i]]; o >= 0) {  // 0 on the boundary
      sides[i] = dihedral_sides(*inner[i], normal_[o / 3]);
      length[i] = length_[edges[i]];
    }
  }
  sides[4] = dihedral_sides(s.t1.normal, s.t2.normal);
  length[4] = s.diagonal_length;
  for (int i = 0; i < 5; ++i) bound += length[i] * sides[i].lower_bound();
  s.scale = 0.5 * before;
  s.gain = 0.5 * (before - bound);  // at least the gain: the new β bounded from below
  if (s.gain <= 0.5 * kRelativeTolerance * s.scale) return true;  // not worth_it either way
  std::array<double, 5> term{};
  for (int i = 0; i < 5; ++i) term[i] = length[i] * sides[i].angle();
  s.q_bc = term[0], s.q_db = term[1], s.q_ca = term[2], s.q_ad = term[3];
  s.diagonal_term = term[4];
  const double dbc = s.q_bc - term_[s.e_bc], ddb = s.q_db - term_[s.e_db];
  const double dca = s.q_ca - term_[s.e_ca], dad = s.q_ad - term_[s.e_ad];
  s.gain = 0.5 * (term_[s.e] - s.diagonal_term - dbc - ddb - dca - dad);
  return true;
}

void SwapOptimizer::apply(const SwapCandidate& s) {
  const int e = s.e;
  swap_edge(m_, e);
  const int h = m_.edge_half[e], g = m_.opp[h];
  normal_[h / 3] = s.t1.normal;
  normal_[g / 3] = s.t2.normal;
  const int t1[3] = {h, next_half(h), prev_half(h)}, t2[3] = {g, next_half(g), prev_half(g)};
  for (int k = 0; per_vertex_ && k < 3; ++k) {
    angle_[t1[k]] = s.t1.angle[k], voronoi_[t1[k]] = s.t1.voronoi[k];
    angle_[t2[k]] = s.t2.angle[k], voronoi_[t2[k]] = s.t2.voronoi[k];
  }
  length_[e] = s.diagonal_length;
  term_[e] = s.diagonal_term;
  term_[s.e_bc] = s.q_bc, term_[s.e_db] = s.q_db, term_[s.e_ca] = s.q_ca, term_[s.e_ad] = s.q_ad;
  const std::array<int, 4> v = {s.a, s.b, s.c, s.d};
  for (int i = 0; i < 4; ++i) {
    mean_[v[i]] += s.d_mean[i];
    gauss_[v[i]] += s.d_gauss[i];
    area_[v[i]] += s.d_area[i];
  }
  --valence_[s.a], --valence_[s.b], ++valence_[s.c], ++valence_[s.d];
}

void SwapOptimizer::add_face_edges(int f, std::vector<int>& out) const {
  for (int k = 0; k < 3; ++k) out.push_back(m_.edge_of[3 * f + k]);
}

void SwapOptimizer::changed_edges(const SwapCandidate& s, std::vector<int>& out) const {
  const int h = m_.edge_half[s.e], g = m_.opp[h];            // after apply: h = c->d, g = d->c
  const int around[4] = {prev_half(g), prev_half(h), h, g};  // outgoing from a, b, c, d
  if (per_vertex_) {  // F1, F3: the 2-neighbourhood, every triangle at a, b, c, d
    for (int start : around)
      for_each_outgoing(start, [&](int slot) { add_face_edges(slot / 3, out); });
    return;
  }
  // F2: the butterfly, the two new triangles and the four beside them.
  for (int t : {h, g}) {
    add_face_edges(t / 3, out);
    for (int slot : {next_half(t), prev_half(t)})
      if (m_.opp[slot] >= 0) add_face_edges(m_.opp[slot] / 3, out);
  }
  // An edge (x, y) between triangles (a, x, y) and (y, x, b) was blocked by the edge (a, b),
  // which is gone now.
  auto unblocked = [&](int start, int other) {
    for_each_outgoing(start, [&](int slot) {
      const int link = next_half(slot), o = m_.opp[link];
      if (o >= 0 && m_.tri[prev_half(o)] == other) out.push_back(m_.edge_of[link]);
    });
  };
  unblocked(around[0], s.b);
  unblocked(around[1], s.a);
}

}  // namespace

double smoothness_functional(const DiscreteCurvatures& c, SmoothnessFunctional f) {
  double sum = 0.0;
  for (std::size_t v = 0; v < c.mean_abs.size(); ++v)
    sum += vertex_term(f, c.mean_abs[v], c.gauss[v], c.voronoi_area[v], c.on_boundary[v] != 0);
  return sum;
}

double smoothness_functional(const SurfaceMesh& mesh, SmoothnessFunctional f) {
  return smoothness_functional(discrete_curvatures(mesh), f);
}

namespace {

//! An edge of positive swap value and its quad's corners (a, b, c, d), as evaluate found them.
//! A swap changes the quads of its own edge and the four quad edges only, and those are
//! evaluated again (changed_edges), so a candidate's corners stay current.
struct Candidate {
  int e = -1;
  std::array<int, 4> quad{};
};

//! Swap value of each listed edge on the current triangles (0: forbidden or no gain), in
//! parallel on long lists (the evaluations only read); the edges of positive value are appended
//! to `out` with their quads, in the list's order.
void evaluate_edges(const SwapOptimizer& opt, std::span<const int> edges, std::vector<double>& gain,
                    std::vector<Candidate>& out) {
  std::vector<std::array<int, 4>> quads(edges.size());
  for_each_chunk(edges.size(), [&](std::size_t begin, std::size_t end) {
    SwapCandidate s;
    for (std::size_t i = begin; i < end; ++i) {
      const bool positive = opt.evaluate(edges[i], s) && opt.worth_it(s);
      gain[edges[i]] = positive ? s.gain : 0.0;
      if (positive) quads[i] = {s.a, s.b, s.c, s.d};
    }
  });
  for (std::size_t i = 0; i < edges.size(); ++i)
    if (gain[edges[i]] > 0.0) out.push_back({edges[i], quads[i]});
}

//! The candidates (in any order) whose value is the largest at each of the four corners of their
//! quad, ties to the smallest edge id: the swaps of one round. Any two of them have no corner in
//! common, and the largest value of all is among them.
std::vector<int> round_of_swaps(std::span<const Candidate> candidates,
                                const std::vector<double>& gain, std::vector<std::uint64_t>& best,
                                std::vector<int>& owner) {
  const std::size_t count = candidates.size();
  auto each = [count](const auto& body) { for_each_index(count, body); };
  // positive doubles order as their bit patterns
  auto bits = [&](std::size_t i) { return std::bit_cast<std::uint64_t>(gain[candidates[i].e]); };
  each([&](std::size_t i) {
    for (const int v : candidates[i].quad) {
      std::atomic_ref<std::uint64_t> b(best[v]);
      for (std::uint64_t seen = b.load(std::memory_order_relaxed);
           bits(i) > seen && !b.compare_exchange_weak(seen, bits(i), std::memory_order_relaxed);) {
      }
    }
  });
  each([&](std::size_t i) {
    const int e = candidates[i].e;
    for (const int v : candidates[i].quad)
      if (std::atomic_ref<std::uint64_t>(best[v]).load(std::memory_order_relaxed) == bits(i)) {
        std::atomic_ref<int> o(owner[v]);
        for (int seen = o.load(std::memory_order_relaxed);
             e < seen && !o.compare_exchange_weak(seen, e, std::memory_order_relaxed);) {
        }
      }
  });
  std::vector<std::uint8_t> chosen(count, 0);
  each([&](std::size_t i) {
    const auto& q = candidates[i].quad;
    chosen[i] = std::all_of(q.begin(), q.end(), [&](int v) {
      return std::atomic_ref<int>(owner[v]).load(std::memory_order_relaxed) == candidates[i].e;
    });
  });
  each([&](std::size_t i) {  // reset for the next round (the same values from any thread)
    for (const int v : candidates[i].quad) {
      std::atomic_ref<std::uint64_t>(best[v]).store(0, std::memory_order_relaxed);
      std::atomic_ref<int>(owner[v]).store(std::numeric_limits<int>::max(),
                                           std::memory_order_relaxed);
    }
  });
  std::vector<int> round;
  for (std::size_t i = 0; i < count; ++i)
    if (chosen[i]) round.push_back(candidates[i].e);
  tbb::parallel_sort(round.begin(), round.end());  // the candidates' order is the schedule's
  return round;
}

//! The swapped edges in order, round after round, and where each round ends in that list.
struct SwapSchedule {
  std::vector<int> edges;
  std::vector<std::size_t> round_end;
};

//! The greedy swaps of thesis 2.3.2 in rounds: each round applies the swaps of round_of_swaps at
//! once. Swaps without a common corner change none of each other's values, forbidden-swap tests
//! or data (the butterfly and the 2-neighbourhood of Fig. 2.18 lie in the triangles at the quad's
//! corners), so a round is the same as its swaps done one after another in any order: the
//! functional falls by the sum of their values, and the swaps do not depend on the threads.
SwapSchedule swap_in_rounds(SwapOptimizer& opt, int num_vertices, int edges,
                            const EdgeSwapOptions& options, EdgeSwapResult& result) {
  std::vector<int> changed(edges);
  std::iota(changed.begin(), changed.end(), 0);
  std::vector<double> gain(edges, 0.0);
  std::vector<Candidate> candidates, merged;
  evaluate_edges(opt, changed, gain, candidates);
  result.evaluations = static_cast<std::size_t>(edges);
  const double initial = std::max<double>(1.0, static_cast<double>(candidates.size()));
  std::vector<std::uint64_t> best(num_vertices, 0);
  std::vector<int> owner(num_vertices, std::numeric_limits<int>::max());
  SwapSchedule schedule;
  std::vector<int>& swapped = schedule.edges;
  std::vector<int> listed(edges, -1);  // per edge: the last round that re-evaluated it
  std::vector<SwapCandidate> swaps;
  struct Changed {
    std::vector<int> edges, scratch;
  };
  tbb::enumerable_thread_specific<Changed> changed_by_thread;
  double reported = 0.0;
  for (int round_id = 0;
       !candidates.empty() && (options.max_swaps == 0 || swapped.size() < options.max_swaps);
       ++round_id) {
    std::vector<int> round = round_of_swaps(candidates, gain, best, owner);
    // re-checked: a valence or an edge elsewhere may have changed since the value was found
    swaps.resize(round.size());
    std::vector<std::uint8_t> valid(round.size(), 0);
    for_each_index(round.size(), [&](std::size_t i) {
      valid[i] = opt.evaluate(round[i], swaps[i]) && opt.worth_it(swaps[i]) &&
                 opt.creates_new_edge(swaps[i]);
    });
    result.evaluations += round.size();
    std::size_t keep = 0;
    for (std::size_t i = 0; i < round.size(); ++i) {
      if (!valid[i]) {
        gain[round[i]] = 0.0;  // leaves the candidates
      } else if (options.max_swaps == 0 || swapped.size() < options.max_swaps) {
        swapped.push_back(round[i]);
        swaps[keep++] = swaps[i];
      }
    }
    swaps.resize(keep);
    schedule.round_end.push_back(swapped.size());
    for_each_index(swaps.size(), [&](std::size_t i) { opt.apply(swaps[i]); });
    for (auto& c : changed_by_thread) c.edges.clear();
    for_each_chunk(swaps.size(), [&](std::size_t begin, std::size_t end) {
      Changed& c = changed_by_thread.local();
      for (std::size_t i = begin; i < end; ++i) {
        c.scratch.clear();
        opt.changed_edges(swaps[i], c.scratch);
        for (const int e : c.scratch)  // each edge once, whichever thread lists it first
          if (std::atomic_ref<int>(listed[e]).exchange(round_id, std::memory_order_relaxed) !=
              round_id)
            c.edges.push_back(e);
      }
    });
    changed.clear();
    for (const auto& c : changed_by_thread)
      changed.insert(changed.end(), c.edges.begin(), c.edges.end());
    merged.clear();  // the candidates left as they were, then the re-evaluated ones
    for (const Candidate& c : candidates)
      if (gain[c.e] > 0.0 && listed[c.e] != round_id) merged.push_back(c);
    evaluate_edges(opt, changed, gain, merged);
    result.evaluations += changed.size();
    candidates.swap(merged);
    if (options.progress) {
      reported = std::max(reported, 1.0 - static_cast<double>(candidates.size()) / initial);
      options.progress(reported);
    }
  }
  if (options.max_swaps != 0 && swapped.size() >= options.max_swaps && !candidates.empty())
    result.warnings.push_back("stopped at max_swaps = " + std::to_string(options.max_swaps) +
                              " with swaps left that lower the functional");
  return schedule;
}

//! The functional of m's triangles from scratch (F1, F3: F2 reads the optimizer's edge terms).
double functional_of(const HalfedgeArrays& m, SmoothnessFunctional f) {
  return smoothness_functional(curvatures_of(m, f == SmoothnessFunctional::mean_curvature_l1), f);
}

}  // namespace

EdgeSwapResult optimize_edge_swaps(SurfaceMesh& mesh, const EdgeSwapOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  // In the mesh's order (a cloud's vertices, CGAL's reused face slots) the swaps' reads of the
  // triangles, edges and vertices around an edge jump through memory; in Z-order they are near
  // each other.
  SpatialHalfedges spatial = spatial_halfedges_from_mesh(mesh);
  HalfedgeArrays& m = spatial.arrays;
  const std::vector<int>& mesh_edge = spatial.mesh_edge;
  EdgeSwapResult result;
  SwapOptimizer opt(m, options.functional);
  // F2 from the optimizer's edge terms: no second pass of normals and dihedral angles
  const bool f2 = options.functional == SmoothnessFunctional::mean_curvature_l1;
  result.functional_before = f2 ? opt.mean_curvature_l1() : functional_of(m, options.functional);
  const SwapSchedule schedule = swap_in_rounds(opt, m.num_vertices, m.num_edges(), options, result);
  if (const int pinched = opt.pinched_vertices())
    result.warnings.push_back(std::to_string(pinched) +
                              " non-manifold vertices (two fans meet): their edges were not "
                              "swapped; split them into manifold vertices to optimize there");
  // Write back: the same swaps on the mesh's edges, round after round. A round's swaps share no
  // vertex and CGAL's flip of an edge touches only its two faces, their six halfedges and the
  // edge's two vertices, so a round's flips run in parallel.
  std::size_t begin = 0;
  for (const std::size_t end : schedule.round_end) {
    for_each_index(end - begin, [&](std::size_t i) {
      const auto e = static_cast<SurfaceMesh::size_type>(mesh_edge[schedule.edges[begin + i]]);
      CGAL::Euler::flip_edge(mesh.halfedge(Edge(e)), mesh);
    });
    begin = end;
  }
  result.swaps = schedule.edges.size();
  result.functional_after = f2 ? opt.mean_curvature_l1() : functional_of(m, options.functional);
  if (options.progress) options.progress(1.0);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace mercator
