// The collapse hierarchy of thesis 1.3.3: random independent sets of half-edge collapses
// (Fig. 1.33), parametric coordinates of each removed vertex from the exponential map of its
// one-ring (Fig. 1.34), and their reinsertion into the parameter domain (Fig. 1.35).
#include "param/mips_detail.hpp"

#include "core/collapsible_faces.hpp"

#include <mercator/error.hpp>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace mercator::mips_detail {
namespace {

// Signed area threshold relative to the squared edge lengths: a new triangle thinner than this
// (in 3D or in the initial map) is not created.
constexpr double kThin = 1e-10;
//! A collapse creates no 3D triangle of mean ratio below this, unless the fan it replaces has
//! one as poor: a sliver's MIPS-optimal parameter triangle is a sliver too, and reinserting the
//! vertex into a fan with a flat parameter triangle can find no kernel (three_peaks.off, whose
//! grid rows are straight lines, made such slivers of collinear vertices).
constexpr double kMinMeanRatio = 0.05;

//! Mean ratio 4 sqrt(3) area / (sum of squared edge lengths): 1 for an equilateral triangle,
//! 0 for a degenerate one.
double mean_ratio(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double len2 = (b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm();
  return len2 > 0.0 ? 2.0 * std::sqrt(3.0) * (b - a).cross(c - a).norm() / len2 : 0.0;
}

class Collapser {
 public:
  Collapser(int nv, const std::vector<int>& tris, const std::vector<double>& positions,
            const std::vector<std::uint8_t>& on_boundary, const std::vector<Vec2>& uv)
      : faces_(nv, tris), positions_(positions), boundary_(on_boundary), uv_(uv) {
    alive_.assign(nv, 0);
    for (int v = 0; v < nv; ++v) alive_[v] = faces_.vertex_faces[v].empty() ? 0 : 1;
    for (int v = 0; v < nv; ++v)
      if (alive_[v] && boundary_[v]) ++boundary_count_;
  }

  [[nodiscard]] std::size_t live_faces() const { return static_cast<std::size_t>(faces_.live); }
  [[nodiscard]] bool alive(int v) const { return alive_[v] != 0; }
  [[nodiscard]] const std::vector<int>& ring() const { return ring_; }

  [[nodiscard]] std::vector<int> live_triangles() const { return faces_.live_triangles(); }

  //! Tries the half-edge collapses of v into its neighbours, starting at a random one; performs
  //! the first valid one and fills `record`. The ring of v is left in ring().
  bool try_collapse(int v, Rng& rng, CollapseRecord& record) {
    if (!build_ring(v)) return false;
    const bool border = boundary_[v] != 0;
    if (border && boundary_count_ < 4) return false;
    const int n = static_cast<int>(ring_.size());
    std::vector<int> candidates;
    if (border) {
      candidates = {0, n - 1};
    } else {
      for (int j = 0; j < n; ++j) candidates.push_back(j);
    }
    const std::size_t offset = rng.below(candidates.size());
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      const int j0 = candidates[(c + offset) % candidates.size()];
      if (collapse_valid(v, j0, border, record)) {
        perform(v, ring_[j0]);
        if (border) --boundary_count_;
        return true;
      }
    }
    return false;
  }

 private:
  [[nodiscard]] Vec3 pos(int v) const {
    return {positions_[3 * v], positions_[3 * v + 1], positions_[3 * v + 2]};
  }

  // The neighbours of v counter-clockwise; for a boundary vertex a chain from the boundary
  // neighbour after the gap to the one before it (faces [v, ring[i], ring[i+1]]).
  bool build_ring(int v) {
    ring_.clear();
    pairs_.clear();
    for (int f : faces_.vertex_faces[v]) {
      const int* t = faces_.corners(f);
      const int k = t[0] == v ? 0 : (t[1] == v ? 1 : 2);
      pairs_.push_back({t[(k + 1) % 3], t[(k + 2) % 3]});
    }
    const int nf = static_cast<int>(pairs_.size());
    if (nf == 0) return false;
    int start = pairs_[0].first;
    if (boundary_[v]) {
      start = -1;
      for (const auto& [a, b] : pairs_) {
        bool is_target = false;
        for (const auto& q : pairs_) is_target = is_target || q.second == a;
        if (!is_target) {
          if (start != -1) return false;  // two gaps: non-manifold vertex
          start = a;
        }
      }
      if (start == -1) return false;
    }
    int cur = start;
    for (int i = 0; i < nf; ++i) {
      ring_.push_back(cur);
      int next = -1;
      for (const auto& [a, b] : pairs_)
        if (a == cur) {
          next = b;
          break;
        }
      if (next == -1) return false;
      cur = next;
    }
    if (boundary_[v]) {
      ring_.push_back(cur);
    } else if (cur != start) {
      return false;
    }
    return true;
  }

  bool collapse_valid(int v, int j0, bool border, CollapseRecord& record) {
    const int n = static_cast<int>(ring_.size());
    const int w1 = ring_[j0];
    // Link condition: the only common neighbours of v and w1 are the vertices opposite the edge.
    int opp0 = -1, opp1 = -1;
    if (border) {
      opp0 = j0 == 0 ? ring_[1] : ring_[n - 2];
    } else {
      opp0 = ring_[(j0 + n - 1) % n];
      opp1 = ring_[(j0 + 1) % n];
    }
    if (!border && boundary_[w1] && n <= 3) return false;
    for (int f : faces_.vertex_faces[w1]) {
      for (int k = 0; k < 3; ++k) {
        const int x = faces_.corners(f)[k];
        if (x == w1 || x == v || x == opp0 || x == opp1) continue;
        if (std::find(ring_.begin(), ring_.end(), x) != ring_.end()) return false;
      }
    }
    // An interior vertex whose two boundary neighbours are joined through it only: collapsing
    // an interior edge between two boundary vertices would pinch the disc.
    if (!border && boundary_[w1]) {
      for (int x : ring_)
        if (x != w1 && x != opp0 && x != opp1 && boundary_[x]) {
          // (w1, x) becomes an interior edge between two boundary vertices: allowed only if not
          // creating an edge whose both ends are boundary while it is interior (pinch).
          return false;
        }
    }
    // New triangles [w1, ring[i], ring[i+1]]: thick in 3D (kMinMeanRatio), same side as the
    // old ones, and counter-clockwise in the initial map.
    const int faces = border ? n - 1 : n;
    const Vec3 pv = pos(v), pw1 = pos(w1);
    const Vec2 uw1 = uv_[w1];
    double min_ratio = kMinMeanRatio;
    for (int i = 0; i < faces; ++i)
      min_ratio = std::min(min_ratio, mean_ratio(pv, pos(ring_[i]), pos(ring_[(i + 1) % n])));
    for (int i = 0; i < faces; ++i) {
      const int a = ring_[i], b = ring_[(i + 1) % n];
      if (a == w1 || b == w1) continue;
      const Vec3 pa = pos(a), pb = pos(b);
      const Vec3 n_new = (pa - pw1).cross(pb - pw1);
      const Vec3 n_old = (pa - pv).cross(pb - pv);
      const double len2 =
          (pa - pw1).squaredNorm() + (pb - pa).squaredNorm() + (pw1 - pb).squaredNorm();
      if (!(n_new.norm() > kThin * len2) || !(n_new.dot(n_old) > 0.0)) return false;
      if (mean_ratio(pw1, pa, pb) < min_ratio) return false;
      const Vec2 ua = uv_[a], ub = uv_[b];
      const double ulen2 =
          (ua - uw1).squaredNorm() + (ub - ua).squaredNorm() + (uw1 - ub).squaredNorm();
      if (!(cross2(ua - uw1, ub - uw1) > kThin * ulen2)) return false;
    }
    // Exponential map of the one-ring (thesis 1.2.4, Fig. 1.34): lengths kept, angles scaled to
    // 2 pi (interior) or to at most pi (boundary); p = psi(v) at the origin.
    q_.resize(n);
    double total = 0.0;
    angles_.resize(faces);
    for (int i = 0; i < faces; ++i) {
      const Vec3 e1 = pos(ring_[i]) - pv, e2 = pos(ring_[(i + 1) % n]) - pv;
      angles_[i] = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
      total += angles_[i];
    }
    if (!(total > 0.0)) return false;
    const double scale = border ? (total > std::numbers::pi ? std::numbers::pi / total : 1.0)
                                : 2.0 * std::numbers::pi / total;
    double phi = 0.0;
    for (int i = 0; i < n; ++i) {
      const double len = (pos(ring_[i]) - pv).norm();
      q_[i] = Vec2(len * std::cos(phi), len * std::sin(phi));
      if (i < faces) phi += scale * angles_[i];
    }
    // Locate p in the planar fan around q[j0] (barycentric coordinates; the most interior
    // triangle when p lies outside, e.g. at a convex boundary corner).
    double best = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < faces; ++i) {
      const int a = (i + 1) % n;
      if (i == j0 || a == j0) continue;
      const Vec2 q0 = q_[j0], q1 = q_[i], q2 = q_[a];
      const double area = cross2(q1 - q0, q2 - q0);
      const double len2 =
          (q1 - q0).squaredNorm() + (q2 - q1).squaredNorm() + (q0 - q2).squaredNorm();
      if (!(area > kThin * len2)) return false;  // the planar collapse would fold
      const Vec2 p = Vec2::Zero();
      const double t1 = cross2(p - q0, q2 - q0) / area;
      const double t2 = cross2(q1 - q0, p - q0) / area;
      const double t0 = 1.0 - t1 - t2;
      const double worst = std::min({t0, t1, t2});
      if (worst > best) {
        best = worst;
        record.v = v;
        record.corners[0] = w1;
        record.corners[1] = ring_[i];
        record.corners[2] = ring_[a];
        record.tau[0] = t0;
        record.tau[1] = t1;
        record.tau[2] = t2;
      }
    }
    return best > -std::numeric_limits<double>::infinity();
  }

  void perform(int v, int w1) {
    faces_.collapse(v, w1, [](int) {});
    alive_[v] = 0;
  }

  core_detail::CollapsibleFaces faces_;
  const std::vector<double>& positions_;
  const std::vector<std::uint8_t>& boundary_;
  const std::vector<Vec2>& uv_;
  std::vector<std::uint8_t> alive_;
  int boundary_count_ = 0;
  std::vector<int> ring_;
  std::vector<std::pair<int, int>> pairs_;
  std::vector<Vec2> q_;
  std::vector<double> angles_;
};

}  // namespace

Hierarchy build_hierarchy(int num_vertices, const std::vector<int>& tris,
                          const std::vector<double>& positions,
                          const std::vector<std::uint8_t>& on_boundary,
                          const std::vector<Vec2>& initial_uv, std::size_t coarsest_faces,
                          int max_levels, Rng& rng) {
  Collapser collapser(num_vertices, tris, positions, on_boundary, initial_uv);
  std::vector<std::vector<int>> fine_first{tris};
  std::vector<std::vector<CollapseRecord>> fine_records;  // [k]: from level k to k + 1 (coarser)
  std::size_t rejected = 0;
  std::vector<std::uint8_t> selectable(num_vertices);
  std::vector<int> order;
  while (collapser.live_faces() > coarsest_faces &&
         static_cast<int>(fine_first.size()) < max_levels) {
    order.clear();
    for (int v = 0; v < num_vertices; ++v) {
      selectable[v] = collapser.alive(v) ? 1 : 0;
      if (selectable[v]) order.push_back(v);
    }
    rng.shuffle(order);
    const std::size_t before = collapser.live_faces();
    std::vector<CollapseRecord> records;
    for (int v : order) {
      if (!selectable[v]) continue;
      selectable[v] = 0;
      CollapseRecord record;
      if (collapser.try_collapse(v, rng, record)) {
        for (int x : collapser.ring()) selectable[x] = 0;
        records.push_back(record);
      } else {
        ++rejected;
      }
      if (collapser.live_faces() <= coarsest_faces / 2) break;
    }
    if (records.empty()) break;
    fine_first.push_back(collapser.live_triangles());
    fine_records.push_back(std::move(records));
    if (collapser.live_faces() > 0.97 * static_cast<double>(before)) break;  // stalled
  }
  Hierarchy h;
  h.rejected = rejected;
  const std::size_t levels = fine_first.size();
  h.level_tris.resize(levels);
  h.records.resize(levels);
  for (std::size_t i = 0; i < levels; ++i) h.level_tris[i] = std::move(fine_first[levels - 1 - i]);
  for (std::size_t i = 1; i < levels; ++i) h.records[i] = std::move(fine_records[levels - 1 - i]);
  return h;
}

std::size_t reinsert(const LevelMesh& fine, const std::vector<CollapseRecord>& records,
                     std::vector<Vec2>& uv) {
  std::size_t fallbacks = 0;
  auto in_kernel = [&](int v, const Vec2& p) {
    for (int k = fine.corner_offsets[v]; k < fine.corner_offsets[v + 1]; ++k) {
      const int c = fine.corners[k];
      const int f = c / 3, j = c % 3;
      const Vec2 a = uv[fine.tris[3 * f + (j + 1) % 3]] - p;
      const Vec2 b = uv[fine.tris[3 * f + (j + 2) % 3]] - p;
      if (!(cross2(a, b) > kThin * (a.squaredNorm() + b.squaredNorm()))) return false;
    }
    return true;
  };
  for (const CollapseRecord& r : records) {
    const int v = r.v;
    const Vec2 p =
        r.tau[0] * uv[r.corners[0]] + r.tau[1] * uv[r.corners[1]] + r.tau[2] * uv[r.corners[2]];
    if (p.allFinite() && in_kernel(v, p)) {
      uv[v] = p;
      continue;
    }
    ++fallbacks;
    // A kernel point next to w1: the coarse fan around w1 is counter-clockwise, so w1 lies
    // strictly left of every ring edge not incident to it, and the wedge between its two ring
    // edges opens into the kernel.
    const int w1 = r.corners[0];
    const Vec2 c = uv[w1];
    Vec2 dir = Vec2::Zero();
    double shortest = std::numeric_limits<double>::infinity();
    for (int k = fine.corner_offsets[v]; k < fine.corner_offsets[v + 1]; ++k) {
      const int cc = fine.corners[k];
      const int f = cc / 3, j = cc % 3;
      const int a = fine.tris[3 * f + (j + 1) % 3], b = fine.tris[3 * f + (j + 2) % 3];
      if (a != w1 && b != w1) continue;
      const Vec2 e = uv[b] - uv[a];
      dir += Vec2(-e.y(), e.x()) / e.norm();
      shortest = std::min(shortest, e.norm());
    }
    Vec2 q = c;
    bool found = false;
    if (dir.norm() > 0.0 && std::isfinite(shortest)) {
      dir.normalize();
      double eps = 0.25 * shortest;
      for (int it = 0; it < 80 && !found; ++it, eps *= 0.5) {
        q = c + eps * dir;
        found = in_kernel(v, q);
      }
    }
    if (!found)
      throw SolverError("hierarchical MIPS: vertex " + std::to_string(v) +
                        " could not be reinserted without flipping a triangle (degenerate "
                        "parameter triangles around vertex " +
                        std::to_string(w1) + "); use the local or global optimizer");
    // Move from q towards the parametric position as far as half the way to the kernel border.
    double t_max = 1.0;
    if (p.allFinite()) {
      const Vec2 d = p - q;
      for (int k = fine.corner_offsets[v]; k < fine.corner_offsets[v + 1]; ++k) {
        const int cc = fine.corners[k];
        const int f = cc / 3, j = cc % 3;
        const Vec2 a = uv[fine.tris[3 * f + (j + 1) % 3]] - q;
        const Vec2 b = uv[fine.tris[3 * f + (j + 2) % 3]] - q;
        const double rate = cross2(a - b, d);
        if (rate > 0.0) t_max = std::min(t_max, cross2(a, b) / rate);
      }
      const Vec2 candidate = q + 0.5 * t_max * d;
      if (in_kernel(v, candidate)) q = candidate;
    }
    uv[v] = q;
  }
  return fallbacks;
}

}  // namespace mercator::mips_detail
