// Base mesh of the atlas (thesis 1.4): the input simplified by half-edge collapses only
// (Fig. 1.33), so that V0 is a subset of V and T0 has the input's genus and boundary loops, in an
// order that keeps the base triangles compact and well spread; or a user-given base matched to
// the mesh's vertices.
#include "core/collapsible_faces.hpp"
#include "core/stopwatch.hpp"

#include <mercator/atlas/atlas.hpp>
#include <mercator/core/flat_mesh.hpp>
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>

#include "param/mips_detail.hpp"  // Rng (SplitMix64)

#include <Eigen/Geometry>
#include <nanoflann.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>
#include <sstream>
#include <string>
#include <vector>

namespace mercator {
namespace {

using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------------------------------------
// Collapse rules and cost (docs/ALGORITHMS.md "Base mesh")

//! Triangle quality 4 sqrt(3) A / (l0^2 + l1^2 + l2^2): 1 for an equilateral triangle, about
//! sqrt(3) times the smallest angle (radians) for a thin one.
constexpr double kQualityScale = 2.0 * std::numbers::sqrt3;  // times |cross| = 2 A
//! A collapse that creates a triangle of lower quality (smallest angle below ~1.7 degrees) is
//! refused: such a face has almost no area and the path tracer cannot cut through it.
constexpr double kMinQuality = 0.05;
//! New triangles of quality below this make the collapse more expensive (eq. in shape_factor).
constexpr double kGoodQuality = 0.6;
constexpr double kShapeWeight = 3.0;
//! Weight of the quadric error (mean squared distance to the planes of the faces a vertex
//! stands for) against the squared edge length.
constexpr double kQuadricWeight = 1.0;
//! Boundary edges add a plane through the edge perpendicular to their face, weighted by this
//! times the squared edge length, so that the boundary's corners are kept.
constexpr double kBoundaryPlaneWeight = 1.0;
//! A face may turn by at most 75 degrees in one collapse (against its current normal; squared
//! cosine here) and by less than 90 degrees in total (against the normal of the input face it
//! descends from).
constexpr double kCos2MaxTurnStep = 0.0669872981077807;  // cos^2(75 degrees)

//! Garland-Heckbert quadric sum_i w_i (n_i . x + d_i)^2 as a symmetric 4x4 matrix.
struct Quadric {
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0, x = 0, y = 0, z = 0, c = 0;

  void add_plane(const Vec3& n, double d, double w) {
    xx += w * n.x() * n.x();
    xy += w * n.x() * n.y();
    xz += w * n.x() * n.z();
    yy += w * n.y() * n.y();
    yz += w * n.y() * n.z();
    zz += w * n.z() * n.z();
    x += w * n.x() * d;
    y += w * n.y() * d;
    z += w * n.z() * d;
    c += w * d * d;
  }
  Quadric& operator+=(const Quadric& o) {
    xx += o.xx, xy += o.xy, xz += o.xz, yy += o.yy, yz += o.yz, zz += o.zz;
    x += o.x, y += o.y, z += o.z, c += o.c;
    return *this;
  }
  [[nodiscard]] double operator()(const Vec3& p) const {
    const double px = p.x(), py = p.y(), pz = p.z();
    const double e = xx * px * px + yy * py * py + zz * pz * pz +
                     2.0 * (xy * px * py + xz * px * pz + yz * py * pz) +
                     2.0 * (x * px + y * py + z * pz) + c;
    return std::max(e, 0.0);
  }
};

//! Cost factor for the worst new triangle: 1 down to quality kGoodQuality, then growing like
//! kGoodQuality / q.
double shape_factor(double q) {
  return q >= kGoodQuality ? 1.0 : 1.0 + kShapeWeight * (kGoodQuality / q - 1.0);
}

//! Why a candidate collapse was refused (counted for the warning when the target is missed).
enum class Rule { link, boundary, valence, degenerate, fold, turned, count };
constexpr const char* kRuleNames[] = {"link condition", "boundary rules",
                                      "valence",        "degenerate face",
                                      "folded face",    "face turned from the input"};

struct Candidate {
  double cost;
  std::uint64_t key;  //!< seeded tie-break
  int v;              //!< removed vertex
  int w;              //!< kept vertex
  std::uint32_t stamp;
};
struct LaterFirst {
  bool operator()(const Candidate& a, const Candidate& b) const {
    return a.cost > b.cost || (a.cost == b.cost && a.key > b.key);
  }
};

//! Half-edge collapses on flat arrays: faces keep their index (and so their orientation and the
//! input face they descend from), a collapse of v into w renames v to w in v's faces and removes
//! the one or two faces that contain both.
class BaseSimplifier {
 public:
  BaseSimplifier(const FlatMesh& flat, const std::vector<int>& loop_of, int loop_count,
                 std::uint64_t seed)
      : n_(flat.num_vertices),
        pos_(flat.positions),
        faces_(flat.num_vertices, flat.triangles),
        boundary_(flat.on_boundary),
        loop_of_(loop_of),
        seed_(seed) {
    alive_.assign(n_, 1);
    parent_.assign(n_, -1);
    stamp_.assign(n_, 0);
    mark_.assign(n_, 0);
    valence_.resize(n_);
    for (int v = 0; v < n_; ++v) valence_[v] = flat.degree(v);
    loop_size_.assign(loop_count, 0);
    for (int v = 0; v < n_; ++v)
      if (loop_of_[v] >= 0) ++loop_size_[loop_of_[v]];
    init_quadrics(flat);
  }

  //! Collapses until at most `target` faces are left or no collapse is allowed.
  void run(int target) {
    for (int v = 0; v < n_; ++v) push_best(v);
    while (faces_.live > target) {
      if (heap_.empty()) {
        // A refusal can depend on the two-ring (the link condition of a neighbour's edge), which
        // is not re-evaluated after every collapse: look at every vertex once more.
        refusals_.fill(0);
        for (int v = 0; v < n_; ++v)
          if (alive_[v]) push_best(v);
        if (heap_.empty()) break;
      }
      const Candidate c = heap_.top();
      heap_.pop();
      if (!alive_[c.v] || c.stamp != stamp_[c.v]) continue;
      gather(c.v);
      if (!(cost(c.v, c.w) == c.cost) || !link_condition(c.v, c.w)) {
        push_best(c.v);  // something around it changed since it was queued
        continue;
      }
      collapse(c.v, c.w);
    }
  }

  [[nodiscard]] int live_faces() const { return faces_.live; }
  [[nodiscard]] int collapses() const { return collapses_; }
  [[nodiscard]] int rejected() const { return rejected_; }
  //! Refusals per rule in the last look at every vertex (all of them when the target was missed).
  [[nodiscard]] std::string refusal_summary() const {
    std::string out;
    for (int r = 0; r < static_cast<int>(Rule::count); ++r) {
      if (refusals_[r] == 0) continue;
      if (!out.empty()) out += ", ";
      out += std::string(kRuleNames[r]) + " " + std::to_string(refusals_[r]);
    }
    return out;
  }
  [[nodiscard]] bool alive(int v) const { return alive_[v] != 0; }
  [[nodiscard]] bool face_alive(int f) const { return faces_.alive[f] != 0; }
  [[nodiscard]] const std::vector<int>& triangles() const { return faces_.tris; }

  //! The surviving vertex each vertex was collapsed into, transitively (itself if it survived).
  [[nodiscard]] int root(int v) {
    int r = v;
    while (parent_[r] >= 0) r = parent_[r];
    while (parent_[v] >= 0) {  // path compression
      const int next = parent_[v];
      parent_[v] = r;
      v = next;
    }
    return r;
  }

 private:
  struct FanEntry {
    int a, b, f;  //!< face f = (v, a, b) counter-clockwise
  };

  [[nodiscard]] Vec3 pos(int v) const { return {pos_[3 * v], pos_[3 * v + 1], pos_[3 * v + 2]}; }

  double refuse(Rule rule) {
    last_refusal_ = rule;
    return std::numeric_limits<double>::infinity();
  }

  void init_quadrics(const FlatMesh& flat) {
    const int nf = flat.num_faces;
    quadric_.assign(n_, Quadric{});
    area_.assign(n_, 0.0);
    input_normal_.resize(nf);
    for (int f = 0; f < nf; ++f) {
      const int* t = faces_.corners(f);
      const Vec3 p0 = pos(t[0]), p1 = pos(t[1]), p2 = pos(t[2]);
      const Vec3 cr = (p1 - p0).cross(p2 - p0);
      const double len = cr.norm();
      const Vec3 n = len > 0.0 ? Vec3(cr / len) : Vec3::Zero();
      input_normal_[f] = n;
      const double area = 0.5 * len;
      for (int k = 0; k < 3; ++k) {
        quadric_[t[k]].add_plane(n, -n.dot(p0), area / 3.0);
        area_[t[k]] += area / 3.0;
      }
      // Boundary edges (a, b) have no face on their other side: a plane through them,
      // perpendicular to the face, keeps boundary vertices on the boundary curve.
      for (int k = 0; k < 3; ++k) {
        const int a = t[k], b = t[(k + 1) % 3];
        if (!flat.on_boundary[a] || !flat.on_boundary[b] || !is_boundary_edge_initial(a, b))
          continue;
        const Vec3 e = pos(b) - pos(a);
        Vec3 m = e.cross(n);
        const double ml = m.norm();
        if (!(ml > 0.0)) continue;
        m /= ml;
        const double w = kBoundaryPlaneWeight * e.squaredNorm();
        quadric_[a].add_plane(m, -m.dot(pos(a)), w);
        quadric_[b].add_plane(m, -m.dot(pos(a)), w);
      }
    }
  }

  //! (a, b) is an edge of exactly one face (checked on the initial fan of a).
  [[nodiscard]] bool is_boundary_edge_initial(int a, int b) const {
    int count = 0;
    for (int f : faces_.vertex_faces[a]) {
      const int* t = faces_.corners(f);
      count += (t[0] == b || t[1] == b || t[2] == b) ? 1 : 0;
    }
    return count == 1;
  }

  //! Fills fan_ with the faces of v and marks v's neighbours (mark_ == epoch_), listed in nbrs_.
  void gather(int v) {
    fan_.clear();
    fan_normal_.clear();
    nbrs_.clear();
    ++epoch_;
    for (int f : faces_.vertex_faces[v]) {
      const int* t = faces_.corners(f);
      const int k = t[0] == v ? 0 : (t[1] == v ? 1 : 2);
      const FanEntry e{t[(k + 1) % 3], t[(k + 2) % 3], f};
      fan_.push_back(e);
      fan_normal_.push_back((pos(e.a) - pos(v)).cross(pos(e.b) - pos(v)));
      for (int x : {e.a, e.b})
        if (mark_[x] != epoch_) {
          mark_[x] = epoch_;
          nbrs_.push_back(x);
        }
    }
  }

  //! The third vertices of the faces of v's fan on the edge (v, w); returns their count (1 for
  //! a boundary edge, 2 for an interior one, else not a manifold edge).
  int edge_opposites(int w, int (&opp)[2]) const {
    int shared = 0;
    opp[0] = opp[1] = -1;
    for (const FanEntry& e : fan_)
      if (e.a == w || e.b == w) {
        if (shared == 2) return 3;
        opp[shared++] = e.a == w ? e.b : e.a;
      }
    return shared;
  }

  //! Link condition (gather(v) done): the only common neighbours of v and w are the vertices
  //! opposite the edge (for a boundary edge the virtual vertex behind the boundary is common
  //! too and allowed).
  [[nodiscard]] bool link_condition(int v, int w) const {
    int opp[2];
    edge_opposites(w, opp);
    for (int f : faces_.vertex_faces[w]) {
      const int* t = faces_.corners(f);
      for (int k = 0; k < 3; ++k) {
        const int x = t[k];
        if (x == v || x == w || x == opp[0] || x == opp[1]) continue;
        if (mark_[x] == epoch_) return false;
      }
    }
    return true;
  }

  //! The part of the cost of collapsing v into its neighbour w that needs no new triangle
  //! (gather(v) done): quadric error plus squared edge length, a lower bound of cost();
  //! +inf if a boundary or valence rule refuses the collapse.
  double base_cost(int v, int w) {
    int opp[2];
    const int shared = edge_opposites(w, opp);
    if (shared == 0 || shared > 2) return refuse(Rule::boundary);
    const bool boundary_edge = shared == 1;
    // Boundary rules: a boundary vertex moves only along its boundary edge into its boundary
    // neighbour, and its loop keeps at least three vertices; an interior edge between two
    // boundary vertices would pinch the surface.
    if (boundary_[v]) {
      if (!boundary_edge || !boundary_[w] || loop_size_[loop_of_[v]] <= 3)
        return refuse(Rule::boundary);
    } else if (boundary_edge) {
      return refuse(Rule::boundary);
    }
    // Valence: the vertices opposite the edge lose one neighbour each.
    for (int i = 0; i < shared; ++i)
      if (valence_[opp[i]] <= 3) return refuse(Rule::valence);
    const Vec3 pw = pos(w);
    const double geometric = quadric_[v](pw) / std::max(area_[v], 1e-300);
    return kQuadricWeight * geometric + (pw - pos(v)).squaredNorm();
  }

  //! base times the shape factor of the worst new triangle (w, a, b) replacing a face (v, a, b);
  //! +inf if one of them is degenerate or turns too far. Squared comparisons, no roots.
  double shaped_cost(int w, double base) {
    const Vec3 pw = pos(w);
    double worst_q2 = 1.0;  // squared quality
    for (std::size_t i = 0; i < fan_.size(); ++i) {
      const FanEntry& e = fan_[i];
      if (e.a == w || e.b == w) continue;
      const Vec3 da = pos(e.a) - pw, db = pos(e.b) - pw;
      const Vec3 n_new = da.cross(db);
      const double len2_new = n_new.squaredNorm();
      const double l2 = da.squaredNorm() + db.squaredNorm() + (db - da).squaredNorm();
      const double q2 = kQualityScale * kQualityScale * len2_new / (l2 * l2);
      if (!(q2 >= kMinQuality * kMinQuality)) return refuse(Rule::degenerate);
      const Vec3& n_old = fan_normal_[i];
      const double dot = n_new.dot(n_old);
      if (!(dot > 0.0 && dot * dot > kCos2MaxTurnStep * len2_new * n_old.squaredNorm()))
        return refuse(Rule::fold);
      if (!(n_new.dot(input_normal_[e.f]) > 0.0)) return refuse(Rule::turned);  // 90 degrees
      worst_q2 = std::min(worst_q2, q2);
    }
    return base * shape_factor(std::sqrt(worst_q2));
  }

  //! Full cost of collapsing v into w (gather(v) done), +inf if a rule other than the link
  //! condition refuses it.
  double cost(int v, int w) {
    const double base = base_cost(v, w);
    return std::isfinite(base) ? shaped_cost(w, base) : base;
  }

  [[nodiscard]] std::uint64_t tie_key(int v, int w) const {
    mips_detail::Rng rng(seed_ ^ (static_cast<std::uint64_t>(v) << 32) ^
                         static_cast<std::uint64_t>(w));
    return rng.next();
  }

  //! Queues the cheapest allowed collapse of v (a new stamp makes older entries stale).
  void push_best(int v) {
    ++stamp_[v];
    if (!alive_[v]) return;
    gather(v);
    options_.clear();
    for (int w : nbrs_) {
      const double base = base_cost(v, w);
      if (std::isfinite(base)) {
        options_.push_back({base, tie_key(v, w), v, w, stamp_[v]});
      } else {
        count_refusal(last_refusal_);
      }
    }
    // In the order of the lower bound; the shape and the link condition are checked only while
    // a candidate can still beat the best one found.
    std::sort(options_.begin(), options_.end(),
              [](const Candidate& a, const Candidate& b) { return LaterFirst{}(b, a); });
    Candidate best{};
    bool found = false;
    for (const Candidate& c : options_) {
      if (found && c.cost > best.cost) break;
      Candidate full = c;
      full.cost = shaped_cost(c.w, c.cost);
      if (!std::isfinite(full.cost)) {
        count_refusal(last_refusal_);
        continue;
      }
      if (found && !LaterFirst{}(best, full)) continue;
      if (!link_condition(v, c.w)) {
        count_refusal(Rule::link);
        continue;
      }
      best = full;
      found = true;
    }
    if (found) heap_.push(best);
  }

  void count_refusal(Rule rule) {
    ++rejected_;
    ++refusals_[static_cast<int>(rule)];
  }

  //! Collapses v into w; gather(v) done (nbrs_ are v's neighbours).
  void collapse(int v, int w) {
    ring_ = nbrs_;
    faces_.collapse(v, w, [&](int x) {
      if (x != w) --valence_[x];
    });
    // v's neighbours other than w and the common ones become w's (link condition).
    const int common = boundary_[v] ? 1 : 2;  // boundary vertices collapse along boundary edges
    valence_[w] += valence_[v] - 2 - common;
    if (boundary_[v]) --loop_size_[loop_of_[v]];
    alive_[v] = 0;
    parent_[v] = w;
    quadric_[w] += quadric_[v];
    area_[w] += area_[v];
    ++collapses_;
    // Whose fan, valence or quadric changed: w and v's old neighbours. The other neighbours of
    // w keep their fans and costs; their best collapse can only have become invalid (w has more
    // neighbours now, so the link condition is harder), which the check at the pop finds.
    push_best(w);
    for (int x : ring_)
      if (x != w) push_best(x);
  }

  int n_;
  const std::vector<double>& pos_;
  core_detail::CollapsibleFaces faces_;
  const std::vector<std::uint8_t>& boundary_;
  const std::vector<int>& loop_of_;
  std::uint64_t seed_;
  std::vector<std::uint8_t> alive_;
  std::vector<int> parent_, valence_, loop_size_;
  std::vector<std::uint32_t> stamp_, mark_;
  std::uint32_t epoch_ = 0;
  std::vector<Quadric> quadric_;
  std::vector<double> area_;
  std::vector<Vec3> input_normal_;
  std::vector<FanEntry> fan_;
  std::vector<Vec3> fan_normal_;  //!< cross product of each fan face, |.| = 2 area
  std::vector<int> nbrs_;
  std::vector<Candidate> options_;
  std::vector<int> ring_;
  std::priority_queue<Candidate, std::vector<Candidate>, LaterFirst> heap_;
  Rule last_refusal_ = Rule::link;
  std::array<int, static_cast<int>(Rule::count)> refusals_{};
  int collapses_ = 0;
  int rejected_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Preconditions

void require_finite(const SurfaceMesh& mesh, const char* what) {
  for (Vertex v : mesh.vertices()) {
    const Point3& p = mesh.point(v);
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()))
      throw InputError(std::string(what) + " vertex " + std::to_string(v.idx()) +
                       " has a non-finite coordinate; remove or repair it first");
  }
}

//! A vertex where several fans of faces meet has fewer faces than its one-ring walk suggests.
void require_manifold_vertices(const FlatMesh& flat, const char* what) {
  std::vector<int> faces(flat.num_vertices, 0);
  for (int c : flat.triangles) ++faces[c];
  for (int v = 0; v < flat.num_vertices; ++v) {
    const int fan = flat.degree(v) - (flat.on_boundary[v] ? 1 : 0);
    if (faces[v] != fan)
      throw TopologyError(std::string(what) + " vertex " + std::to_string(v) +
                          " is non-manifold: several fans of faces meet there; repair the mesh "
                          "(split the vertex) first");
  }
}

//! Smallest number of faces of a triangulated surface of genus g with b boundary loops
//! (a lower bound: Heawood's minimal vertex count for closed surfaces; with boundary, Euler's
//! formula F = 2 V_interior + V_boundary - 2 chi with V_boundary >= 3 b).
int minimum_faces(int g, int b) {
  if (b == 0) {
    int v_min = g == 0 ? 4 : static_cast<int>(std::ceil((7.0 + std::sqrt(1.0 + 48.0 * g)) / 2.0));
    if (g == 2) v_min = 10;  // the exception to Heawood's bound (Jungerman-Ringel)
    return 2 * (v_min - 2 + 2 * g);
  }
  return std::max(1, 3 * b - 2 * (2 - 2 * g - b));
}

}  // namespace

BaseMesh simplify_to_base_mesh(const SurfaceMesh& mesh, const BaseMeshOptions& options) {
  const auto t0 = Clock::now();
  if (mesh.number_of_faces() == 0) throw InputError("simplify_to_base_mesh: the mesh has no faces");
  require_finite(mesh, "simplify_to_base_mesh: mesh");
  const int components = connected_components(mesh);
  if (components != 1)
    throw TopologyError("simplify_to_base_mesh: the mesh has " + std::to_string(components) +
                        " components; split it (e.g. with CGAL::Polygon_mesh_processing::"
                        "split_connected_components) and run atlas per component");
  const FlatMesh flat = flatten(mesh);
  require_manifold_vertices(flat, "simplify_to_base_mesh: mesh");

  BaseMesh base;
  base.genus = genus(mesh);
  const std::vector<BoundaryLoop> loops = boundary_loops(mesh);
  base.boundary_loops = static_cast<int>(loops.size());
  const int min_faces = minimum_faces(base.genus, base.boundary_loops);
  if (options.target_faces < min_faces)
    throw InputError("simplify_to_base_mesh: target_faces " + std::to_string(options.target_faces) +
                     " is below " + std::to_string(min_faces) +
                     ", the fewest faces a surface of genus " + std::to_string(base.genus) +
                     " with " + std::to_string(base.boundary_loops) +
                     " boundary loops can have; ask for at least " + std::to_string(min_faces));

  std::vector<int> loop_of(flat.num_vertices, -1);
  for (std::size_t l = 0; l < loops.size(); ++l)
    for (Vertex v : loops[l].vertices) loop_of[v.idx()] = static_cast<int>(l);

  BaseSimplifier simplifier(flat, loop_of, base.boundary_loops, options.seed);
  simplifier.run(options.target_faces);

  std::vector<int> base_index(flat.num_vertices, -1);
  for (int v = 0; v < flat.num_vertices; ++v)
    if (simplifier.alive(v)) {
      base_index[v] = static_cast<int>(base.vertices.size());
      base.vertices.push_back(v);
    }
  const std::vector<int>& tris = simplifier.triangles();
  for (int f = 0; f < flat.num_faces; ++f)
    if (simplifier.face_alive(f))
      base.faces.push_back(
          {base_index[tris[3 * f]], base_index[tris[3 * f + 1]], base_index[tris[3 * f + 2]]});
  base.region.resize(flat.num_vertices);
  for (int v = 0; v < flat.num_vertices; ++v) base.region[v] = base_index[simplifier.root(v)];
  base.collapses = simplifier.collapses();
  base.rejected_collapses = simplifier.rejected();
  if (simplifier.live_faces() > options.target_faces)
    base.warnings.push_back("the base mesh has " + std::to_string(simplifier.live_faces()) +
                            " faces, more than the target " + std::to_string(options.target_faces) +
                            ": every further collapse would change the topology or fold or "
                            "degenerate a face (refused by " +
                            simplifier.refusal_summary() + "); ask for more faces");
  base.seconds = seconds_since(t0);
  return base;
}

// ---------------------------------------------------------------------------------------------
// User-given base

namespace {

struct PointCloud {
  const std::vector<double>& xyz;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return xyz.size() / 3; }
  [[nodiscard]] double kdtree_get_pt(std::size_t i, std::size_t d) const { return xyz[3 * i + d]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointCloud>,
                                                   PointCloud, 3, std::uint32_t>;

std::string point_text(const Vec3& p) {
  std::ostringstream s;
  s.precision(17);
  s << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return s.str();
}

}  // namespace

BaseMesh base_mesh_from_mesh(const SurfaceMesh& mesh, const SurfaceMesh& base_mesh) {
  const auto t0 = Clock::now();
  if (mesh.number_of_faces() == 0) throw InputError("base_mesh_from_mesh: the mesh has no faces");
  if (base_mesh.number_of_faces() == 0)
    throw InputError("base_mesh_from_mesh: the base mesh has no faces");
  require_finite(mesh, "base_mesh_from_mesh: mesh");
  require_finite(base_mesh, "base_mesh_from_mesh: base mesh");
  const FlatMesh flat = flatten(mesh);
  const FlatMesh flat_base = flatten(base_mesh);
  require_manifold_vertices(flat_base, "base_mesh_from_mesh: base mesh");

  BaseMesh base;
  base.genus = genus(mesh);
  base.boundary_loops = static_cast<int>(boundary_loops(mesh).size());
  const int components = connected_components(mesh);
  const int base_genus = genus(base_mesh);
  const int base_loops = static_cast<int>(boundary_loops(base_mesh).size());
  const int base_components = connected_components(base_mesh);
  if (base_genus != base.genus || base_loops != base.boundary_loops ||
      base_components != components)
    throw TopologyError(
        "base_mesh_from_mesh: the base mesh has genus " + std::to_string(base_genus) + ", " +
        std::to_string(base_loops) + " boundary loops and " + std::to_string(base_components) +
        " components, the mesh genus " + std::to_string(base.genus) + ", " +
        std::to_string(base.boundary_loops) + " boundary loops and " + std::to_string(components) +
        " components; the base must have the mesh's topology");

  // Each base vertex is the mesh vertex at its position (thesis 1.4: phi(V0) in V).
  const PointCloud cloud{flat.positions};
  const KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  const double tolerance = 1e-9 * bounding_box(mesh).diagonal();
  std::vector<int> used_by(flat.num_vertices, -1);
  for (int i = 0; i < flat_base.num_vertices; ++i) {
    const Vec3 p = flat_base.position(i);
    std::uint32_t nearest = 0;
    double d2 = 0.0;
    tree.knnSearch(p.data(), 1, &nearest, &d2);
    if (!(std::sqrt(d2) <= tolerance))
      throw InputError("base_mesh_from_mesh: base vertex " + std::to_string(i) + " at " +
                       point_text(p) + " is no vertex of the mesh (the nearest, vertex " +
                       std::to_string(nearest) + ", is " + std::to_string(std::sqrt(d2)) +
                       " away); place every base vertex exactly on a mesh vertex, or refine the "
                       "mesh there (thesis Fig. 1.38)");
    if (used_by[nearest] >= 0)
      throw InputError("base_mesh_from_mesh: base vertices " + std::to_string(used_by[nearest]) +
                       " and " + std::to_string(i) + " are both mesh vertex " +
                       std::to_string(nearest) + "; every base vertex must be a different one");
    used_by[nearest] = i;
    base.vertices.push_back(static_cast<int>(nearest));
  }
  base.faces.resize(flat_base.num_faces);
  for (int f = 0; f < flat_base.num_faces; ++f)
    for (int k = 0; k < 3; ++k) base.faces[f][k] = flat_base.triangles[3 * f + k];

  // Orientation: compare the base's vertex normals with the mesh's at the same vertices.
  std::vector<Vec3> mesh_normal(flat.num_vertices, Vec3::Zero());
  for (int f = 0; f < flat.num_faces; ++f) {
    const int* t = &flat.triangles[3 * f];
    const Vec3 p0 = flat.position(t[0]);
    const Vec3 n = (flat.position(t[1]) - p0).cross(flat.position(t[2]) - p0);
    for (int k = 0; k < 3; ++k)
      if (used_by[t[k]] >= 0) mesh_normal[t[k]] += n;
  }
  std::vector<Vec3> base_normal(flat_base.num_vertices, Vec3::Zero());
  for (int f = 0; f < flat_base.num_faces; ++f) {
    const int* t = &flat_base.triangles[3 * f];
    const Vec3 p0 = flat_base.position(t[0]);
    const Vec3 n = (flat_base.position(t[1]) - p0).cross(flat_base.position(t[2]) - p0);
    for (int k = 0; k < 3; ++k) base_normal[t[k]] += n;
  }
  double agreement = 0.0;
  for (int i = 0; i < flat_base.num_vertices; ++i) {
    const Vec3& a = base_normal[i];
    const Vec3& b = mesh_normal[base.vertices[i]];
    if (a.norm() > 0.0 && b.norm() > 0.0) agreement += a.normalized().dot(b.normalized());
  }
  if (agreement < 0.0) {
    for (auto& f : base.faces) std::swap(f[1], f[2]);
    base.warnings.emplace_back(
        "the base mesh was oriented opposite to the mesh; its faces were flipped");
  }
  base.region.assign(flat.num_vertices, -1);
  base.seconds = seconds_since(t0);
  return base;
}

}  // namespace mercator
