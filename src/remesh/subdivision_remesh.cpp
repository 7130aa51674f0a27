// Remeshing with subdivision connectivity (thesis 3.2): planar base mesh S0 (Fig. 3.7, 3.8),
// one-to-four splits (Fig. 3.5), boundary vertices half way along the boundary, interior vertices
// by (3.1) with uniform or area weights (3.2), lifting with phi; other topologies through the
// atlas's base mesh and patch maps (thesis 1.4, Fig. 3.2).
#include <mercator/atlas/atlas.hpp>
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>
#include <mercator/remesh/subdivision_remesh.hpp>

#include "core/stopwatch.hpp"
#include "remesh/detail/disc.hpp"
#include "remesh/detail/locator.hpp"
#include "remesh/detail/split.hpp"
#include "remesh/detail/surface_relax.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>

namespace mercator {

using namespace remesh_detail;

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kNoT = -1.0;  // boundary parameter of an interior vertex

//! S0 and everything refined from it: uv, triangles, boundary parameter t (kNoT inside).
struct PlanarMesh {
  std::vector<Vec2> uv;
  std::vector<double> t;
  std::vector<int> triangles;
  std::vector<int> input_vertex;            // base vertices only
  std::vector<std::array<int, 2>> parents;  // per vertex: the edge it splits ({-1, -1} in S0)
  std::vector<int> face_hint;               // per vertex: the triangle of S it was last found in
};

void report(const SubdivisionRemeshOptions& o, const std::string& stage, double f) {
  if (o.progress) o.progress(stage, f);
}

int add_boundary_vertex(PlanarMesh& s, const BoundaryCurve& c, double t) {
  s.uv.push_back(c.at(t));
  s.t.push_back(t);
  s.input_vertex.push_back(-1);
  return static_cast<int>(s.uv.size()) - 1;
}

// Fig. 3.7 d: six triangles around the centre, boundary vertices evenly spaced in t.
PlanarMesh hexagon_base(const BoundaryCurve& c) {
  PlanarMesh s;
  Vec2 centre = Vec2::Zero();
  for (int i = 0; i < 6; ++i) centre += c.at(c.length * i / 6.0) / 6.0;
  s.uv.push_back(centre);
  s.t.push_back(kNoT);
  s.input_vertex.push_back(-1);
  for (int i = 0; i < 6; ++i) add_boundary_vertex(s, c, c.length * i / 6.0);
  for (int i = 0; i < 6; ++i) s.triangles.insert(s.triangles.end(), {0, 1 + i, 1 + (i + 1) % 6});
  return s;
}

// Fig. 3.7 a: one triangle.
PlanarMesh triangle_base(const BoundaryCurve& c) {
  PlanarMesh s;
  for (int i = 0; i < 3; ++i) add_boundary_vertex(s, c, c.length * i / 3.0);
  s.triangles = {0, 1, 2};
  return s;
}

// Boundary of S0: the k sharpest corners plus evenly spaced vertices between them (Fig. 3.8).
std::vector<double> base_boundary_parameters(const DiscParam& disc, const BoundaryCurve& c,
                                             const SubdivisionRemeshOptions& o,
                                             std::vector<int>& corner_of) {
  const std::vector<int> corners =
      sharpest_corners(boundary_angles(disc, o.space), c, std::max(1, o.corners));
  const double h = c.length / std::max(3, o.base_boundary_vertices);
  std::vector<double> ts;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const double t0 = c.t[corners[i]];
    double arc = c.t[corners[(i + 1) % corners.size()]] - t0;
    if (arc <= 0.0) arc += c.length;
    const int segments =
        std::max(corners.size() < 3 ? 2 : 1, static_cast<int>(std::lround(arc / h)));
    for (int j = 0; j < segments; ++j) {
      ts.push_back(std::fmod(t0 + arc * j / segments, c.length));
      corner_of.push_back(j == 0 ? disc.loop[corners[i]] : -1);
    }
  }
  return ts;
}

using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
using Fb = CGAL::Delaunay_mesh_face_base_2<Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::Exact_predicates_tag>;
using Criteria = CGAL::Delaunay_mesh_size_criteria_2<Cdt>;

// Fig. 3.8: the base boundary triangulated by Ruppert's Delaunay refinement (CGAL's 2D mesher,
// minimum angle bound 20.7 degrees, edge length bound the boundary spacing). Steiner points on
// the boundary are moved onto dS at their interpolated parameter.
PlanarMesh delaunay_base(const DiscParam& disc, const BoundaryCurve& c,
                         const SubdivisionRemeshOptions& o) {
  std::vector<int> corner_of;
  const std::vector<double> ts = base_boundary_parameters(disc, c, o, corner_of);
  const std::size_t nb = ts.size();
  Cdt cdt;
  std::vector<Cdt::Vertex_handle> handles(nb);
  for (std::size_t i = 0; i < nb; ++i) {
    const Vec2 p = c.at(ts[i]);
    handles[i] = cdt.insert(Kernel::Point_2(p.x(), p.y()));
  }
  for (std::size_t i = 0; i < nb; ++i) cdt.insert_constraint(handles[i], handles[(i + 1) % nb]);
  double spacing = 0.0;
  for (std::size_t i = 0; i < nb; ++i)
    spacing = std::max(spacing, (c.at(ts[i]) - c.at(ts[(i + 1) % nb])).norm());
  CGAL::refine_Delaunay_mesh_2(cdt, Criteria(0.125, 1.2 * spacing));
  // info: the index in S0 once known; the mesher's Steiner points start unnumbered.
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) v->info() = -1;
  for (std::size_t i = 0; i < nb; ++i) handles[i]->info() = static_cast<int>(i);

  PlanarMesh s;
  for (std::size_t i = 0; i < nb; ++i) {
    s.uv.push_back(c.at(ts[i]));
    s.t.push_back(ts[i]);
    s.input_vertex.push_back(corner_of[i]);
  }
  auto index_of = [&](Cdt::Vertex_handle v) {
    if (v->info() >= 0) return v->info();
    const Vec2 p(v->point().x(), v->point().y());
    double t = kNoT;
    // On a constraint: the vertex splits the boundary chord i (nearest chord, parameter s).
    bool on_constraint = false;
    auto e = cdt.incident_edges(v), end = e;
    do {
      if (!cdt.is_infinite(*e) && cdt.is_constrained(*e)) on_constraint = true;
    } while (++e != end);
    if (on_constraint) {
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < nb; ++i) {
        const Vec2 a = c.at(ts[i]), b = c.at(ts[(i + 1) % nb]);
        const double len2 = (b - a).squaredNorm();
        const double f = len2 > 0.0 ? std::clamp((p - a).dot(b - a) / len2, 0.0, 1.0) : 0.0;
        const double d = (a + f * (b - a) - p).norm();
        if (d < best) {
          best = d;
          double arc = ts[(i + 1) % nb] - ts[i];
          if (arc <= 0.0) arc += c.length;
          t = std::fmod(ts[i] + f * arc, c.length);
        }
      }
    }
    v->info() = static_cast<int>(s.uv.size());
    s.uv.push_back(t == kNoT ? p : c.at(t));
    s.t.push_back(t);
    s.input_vertex.push_back(-1);
    return v->info();
  };
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->is_in_domain()) continue;
    for (int k = 0; k < 3; ++k) s.triangles.push_back(index_of(f->vertex(k)));
  }
  return s;
}

void check_memory(double base_faces, int levels, double limit) {
  const double faces = base_faces * std::pow(4.0, levels);
  const double bytes = remesh_memory_estimate(faces);
  if (bytes > limit)
    throw InputError("--levels " + std::to_string(levels) + " gives " +
                     std::to_string(static_cast<long long>(faces)) + " faces, about " +
                     std::to_string(static_cast<long long>(bytes / 1e9 + 0.5)) +
                     " GB, more than the " + std::to_string(static_cast<long long>(limit / 1e9)) +
                     " GB allowed; use fewer levels");
}

// J with |T0| 4^J nearest to the target on a log scale, or the given levels.
int choose_levels(const SubdivisionRemeshOptions& o, std::size_t base_faces) {
  if (o.target_faces <= 0) return o.levels;
  const double j = std::log(double(o.target_faces) / double(base_faces)) / std::log(4.0);
  return std::clamp(static_cast<int>(std::lround(j)), 0, 12);
}

void check_levels(int levels) {
  if (levels < 0 || levels > 12)
    throw InputError("levels must be in 0..12, got " + std::to_string(levels));
}

// J one-to-four splits; new boundary vertices half way along the boundary in t (thesis 3.2.1),
// new interior vertices at the edge midpoints (the start of the solve).
void refine(PlanarMesh& s, const BoundaryCurve& c, int levels, SubdivisionRemesh& r) {
  s.parents.assign(s.uv.size(), {-1, -1});
  r.level_vertices.push_back(static_cast<int>(s.uv.size()));
  r.level_triangles.push_back(s.triangles);
  for (int j = 0; j < levels; ++j) {
    Split split = split_one_to_four(static_cast<int>(s.uv.size()), s.triangles);
    for (std::size_t i = 0; i < split.parents.size(); ++i) {
      const auto [a, b] = split.parents[i];
      s.parents.push_back(split.parents[i]);
      if (split.on_boundary[i]) {
        const double t = wrap_mid(s.t[a], s.t[b], c.length);
        s.uv.push_back(c.at(t));
        s.t.push_back(t);
      } else {
        s.uv.push_back(0.5 * (s.uv[a] + s.uv[b]));
        s.t.push_back(kNoT);
      }
    }
    s.triangles = std::move(split.triangles);
    r.level_vertices.push_back(static_cast<int>(s.uv.size()));
    r.level_triangles.push_back(s.triangles);
  }
}

// phi at every vertex of S^J, walking from the triangle each was last found in (face_hint).
std::vector<Vec3> lift_all(const TriangleLocator& loc, const DiscParam& disc, const PlanarMesh& s) {
  std::vector<Vec3> p(s.uv.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, s.uv.size(), 4096), [&](const auto& range) {
    for (std::size_t i = range.begin(); i < range.end(); ++i) {
      const int hint = i < s.face_hint.size() ? s.face_hint[i] : -1;
      p[i] = interpolate(loc.locate(s.uv[i], hint), disc.flat.triangles, disc.positions);
    }
  });
  return p;
}

// The first nv vertices of S^J with the triangles of one level T^k (nested numbering).
struct Level {
  int nv = 0;
  const std::vector<int>* triangles = nullptr;
};

// a_w of eq. 3.2 at the level's current positions: lifted (spatial) or planar.
std::vector<double> level_areas(PlanarMesh& s, const Level& l, const DiscParam& disc,
                                const TriangleLocator& loc, const SubdivisionRemeshOptions& o,
                                SubdivisionRemesh& r) {
  const std::span<const Vec2> uv(s.uv.data(), l.nv);
  std::vector<Vec3> p(l.nv);
  std::vector<double> density;  // curvature_adaptation: per vertex of the level
  if (o.space == RemeshSpace::planar) {
    for (int v = 0; v < l.nv; ++v) p[v] = Vec3(uv[v].x(), uv[v].y(), 0.0);
  } else {
    const auto t0 = Clock::now();
    std::vector<int>& hint = s.face_hint;
    hint.resize(s.uv.size(), -1);
    if (!disc.density.empty()) density.resize(l.nv);
    // New vertices of a level start their walk where their edge's first end was found.
    for (int v = 0; v < l.nv; ++v)
      if (hint[v] < 0 && s.parents[v][0] >= 0) hint[v] = hint[s.parents[v][0]];
    tbb::parallel_for(tbb::blocked_range<int>(0, l.nv, 4096), [&](const auto& range) {
      for (int v = range.begin(); v < range.end(); ++v) {
        const Location at = loc.locate(uv[v], hint[v]);
        hint[v] = at.face;
        p[v] = interpolate(at, disc.flat.triangles, disc.positions);
        if (density.empty()) continue;
        for (int k = 0; k < 3; ++k)
          density[v] += at.bary[k] * disc.density[disc.flat.triangles[3 * at.face + k]];
      }
    });
    r.seconds_lift += seconds_since(t0);
  }
  std::vector<std::uint8_t> on_boundary(l.nv);
  for (int v = 0; v < l.nv; ++v) on_boundary[v] = s.t[v] != kNoT;
  std::vector<double> a = fan_areas(p, *l.triangles, on_boundary);
  for (std::size_t v = 0; v < density.size(); ++v) a[v] *= density[v];
  return a;
}

// Area weights on a coarse level: exact solves of (3.1) alternated with the weights (3.2),
// each step relaxed (AreaIterationOptions), until no vertex moves by more than tol.
bool iterate_area_exact(PlanarMesh& s, const Level& l, const DiscParam& disc,
                        const TriangleLocator& loc, const SubdivisionRemeshOptions& o, double tol,
                        bool start_uniform, SubdivisionRemesh& r) {
  std::vector<int> off, adj;
  triangle_adjacency(l.nv, *l.triangles, off, adj);
  std::vector<std::uint8_t> fixed(l.nv);
  for (int v = 0; v < l.nv; ++v) fixed[v] = s.t[v] != kNoT;
  std::vector<Vec2> uv(s.uv.begin(), s.uv.begin() + l.nv);
  if (start_uniform) {
    solve_interior(off, adj, std::vector<double>(adj.size(), 1.0), true, fixed, uv);
    ++r.iterations;
  }
  bool converged = false;
  Settling settling{tol};
  for (int it = 0; it < o.area_iteration.max_iterations && !converged; ++it) {
    report(o, "area weights", 0.4 + 0.3 * it / o.area_iteration.max_iterations);
    std::copy(uv.begin(), uv.end(), s.uv.begin());
    const std::vector<double> a = level_areas(s, l, disc, loc, o, r);
    const auto t0 = Clock::now();
    const double moved = relaxed_area_solve(off, adj, a, fixed, o.area_iteration.relaxation, uv);
    ++r.iterations;
    r.seconds_solve += seconds_since(t0);
    converged = settling.done(moved);
  }
  std::copy(uv.begin(), uv.end(), s.uv.begin());
  return converged;
}

// Area weights on a finer level, started from the coarser one: Gauss-Seidel sweeps of (3.1),
// the weights (3.2) recomputed before each sweep, until no vertex moves by more than tol. The
// coarse level has fixed the smooth part of the positions, which sweeps reduce slowly; what is
// left at a new level is local, which they reduce fast.
bool sweep_area(PlanarMesh& s, const Level& l, const DiscParam& disc, const TriangleLocator& loc,
                const SubdivisionRemeshOptions& o, double tol, SubdivisionRemesh& r) {
  std::vector<int> off, adj;
  triangle_adjacency(l.nv, *l.triangles, off, adj);
  std::vector<std::uint8_t> fixed(l.nv);
  for (int v = 0; v < l.nv; ++v) fixed[v] = s.t[v] != kNoT;
  Settling settling{tol};
  for (int sweep = 0; sweep < o.area_iteration.max_iterations; ++sweep) {
    const std::vector<double> a = level_areas(s, l, disc, loc, o, r);
    const auto t0 = Clock::now();
    const double moved = area_sweep(off, adj, a, fixed, 1.0, std::span<Vec2>(s.uv.data(), l.nv));
    ++r.iterations;
    r.seconds_solve += seconds_since(t0);
    if (settling.done(moved)) return true;
  }
  return false;
}

// (3.1) with uniform weights: one solve on S^J. With area weights (3.2): nested iteration from
// the coarsest level up: the levels with at most exact_vertices vertices converged by exact
// solves, then each finer level started from the midpoints of the coarser one and converged by
// sweeps. The fixed point is the same, (3.1) with the weights (3.2) on S^J.
std::vector<Vec3> place_interior(PlanarMesh& s, const DiscParam& disc, const TriangleLocator& loc,
                                 const SubdivisionRemeshOptions& o, SubdivisionRemesh& r) {
  const int nv = static_cast<int>(s.uv.size());
  if (o.weights == RemeshWeights::uniform) {
    std::vector<int> off, adj;
    triangle_adjacency(nv, s.triangles, off, adj);
    std::vector<std::uint8_t> fixed(nv);
    for (int v = 0; v < nv; ++v) fixed[v] = s.t[v] != kNoT;
    const auto t_solve = Clock::now();
    solve_interior(off, adj, std::vector<double>(adj.size(), 1.0), true, fixed, s.uv);
    r.iterations = 1;
    r.seconds_solve += seconds_since(t_solve);
  } else {
    if (!(o.area_iteration.relaxation > 0.0 && o.area_iteration.relaxation <= 1.0))
      throw InputError("the area-weight relaxation must be in (0, 1]");
    const double tol = o.area_iteration.tolerance * diameter(s.uv);
    const int levels = static_cast<int>(r.level_vertices.size());
    r.iterations = 0;
    for (int k = 0; k < levels; ++k) {
      report(o, "area weights", 0.4 + 0.5 * k / levels);
      if (k > 0)
        for (int v = r.level_vertices[k - 1]; v < r.level_vertices[k]; ++v)
          if (s.t[v] == kNoT) s.uv[v] = 0.5 * (s.uv[s.parents[v][0]] + s.uv[s.parents[v][1]]);
      const Level level{r.level_vertices[k], &r.level_triangles[k]};
      const bool ok = k == 0 || level.nv <= o.area_iteration.exact_vertices
                          ? iterate_area_exact(s, level, disc, loc, o, tol, k == 0, r)
                          : sweep_area(s, level, disc, loc, o, tol, r);
      r.converged = k == 0 ? ok : r.converged && ok;
    }
    if (!r.converged)
      r.warnings.push_back("the area weights still moved the vertices after " +
                           std::to_string(o.area_iteration.max_iterations) +
                           " iterations on some level; the last positions are used");
  }
  const auto t_lift = Clock::now();
  std::vector<Vec3> p = lift_all(loc, disc, s);
  r.seconds_lift += seconds_since(t_lift);
  return p;
}

// Moving vertex v of S^J to q keeps every triangle of its fan counter-clockwise with at least
// kKeptArea of its area.
constexpr double kKeptArea = 0.25;
bool keeps_planar_fan(const PlanarMesh& s, const std::vector<int>& fan_off,
                      const std::vector<int>& fan, int v, const Vec2& q) {
  const auto area = [](const Vec2& a, const Vec2& b, const Vec2& c) {
    return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
  };
  for (int k = fan_off[v]; k < fan_off[v + 1]; ++k) {
    const int* t = &s.triangles[3 * fan[k]];
    const auto at = [&](int i) { return t[i] == v ? q : s.uv[t[i]]; };
    if (!(area(at(0), at(1), at(2)) >= kKeptArea * area(s.uv[t[0]], s.uv[t[1]], s.uv[t[2]])))
      return false;
  }
  return true;
}

// Input vertices farther than this times the remesh's mean edge length from the remesh triangle
// at their parameter point get a remesh vertex (snap_to_input).
constexpr double kDiscSnapDistance = 0.25;
constexpr int kSnapPasses = 3;

// The remesh of a disc cuts across tips and ridges of the input that fall between its vertices
// (lion-head's mane: vertices of degree 3 and 4 standing 0.3-0.6% of the diagonal off their
// ring). Each input vertex u whose point phi^-1(u) lifts, through the remesh triangle that
// contains it in S^J, farther than kDiscSnapDistance mean edges from u (farthest first) gets
// the nearest interior corner of that triangle moved onto phi^-1(u) in S, where the move keeps
// its planar fan counter-clockwise (keeps_planar_fan), so that the vertex sits on u exactly.
int snap_to_input(PlanarMesh& s, const DiscParam& disc, std::vector<Vec3>& points) {
  // Targets: the interior input vertices and the midpoints of the input edges with an interior
  // end (phi is linear on an edge, so its midpoint's parameter point is the uv midpoint).
  std::vector<Vec2> target_uv;
  std::vector<Vec3> target;
  const FlatMesh& in = disc.flat;
  for (int u = 0; u < in.num_vertices; ++u) {
    if (!in.on_boundary[u]) {
      target_uv.push_back(disc.uv[u]);
      target.push_back(disc.positions[u]);
    }
    for (int k = in.adjacency_offsets[u]; k < in.adjacency_offsets[u + 1]; ++k) {
      const int w = in.adjacency[k];
      if (w < u || (in.on_boundary[u] && in.on_boundary[w])) continue;
      target_uv.push_back(0.5 * (disc.uv[u] + disc.uv[w]));
      target.push_back(0.5 * (disc.positions[u] + disc.positions[w]));
    }
  }
  const TriangleLocator in_remesh(s.uv, s.triangles);
  const int nu = static_cast<int>(target.size());
  std::vector<double> off_by(nu, 0.0);
  std::vector<int> face(nu, -1);
  const auto distance = [&](int u, int hint) {
    const Location at = in_remesh.locate(target_uv[u], hint);
    face[u] = at.face;
    return (interpolate(at, s.triangles, points) - target[u]).norm();
  };
  const double threshold = kDiscSnapDistance * mean_edge_length(points, s.triangles);
  const int nv = static_cast<int>(s.uv.size());
  std::vector<int> fan_off, fan;
  vertex_fans(nv, s.triangles, fan_off, fan);
  std::vector<std::uint8_t> snapped(nv, 0);
  int moved = 0;
  // A snapped vertex leaves its old place, which can take the remesh away from other targets:
  // the next pass measures again.
  const auto measure = [&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, nu, 4096), [&](const auto& range) {
      for (int u = range.begin(); u < range.end(); ++u) off_by[u] = distance(u, face[u]);
    });
    return nu ? *std::max_element(off_by.begin(), off_by.end()) : 0.0;
  };
  const std::vector<Vec2> uv_before = s.uv;
  const std::vector<Vec3> points_before = points;
  const double worst_before = measure();
  for (int pass = 0; pass < kSnapPasses; ++pass) {
    if (pass > 0) measure();
    std::vector<int> far;
    for (int u = 0; u < nu; ++u)
      if (off_by[u] > threshold) far.push_back(u);
    std::sort(far.begin(), far.end(), [&](int a, int b) { return off_by[a] > off_by[b]; });
    const int before = moved;
    for (int u : far) {
      if (distance(u, face[u]) <= threshold) continue;  // an earlier snap came close enough
      const Vec2& q = target_uv[u];
      int best = -1;
      double best_d = std::numeric_limits<double>::infinity();
      const auto consider = [&](int v) {
        const double d = (s.uv[v] - q).squaredNorm();
        if (s.t[v] == kNoT && !snapped[v] && d < best_d &&
            keeps_planar_fan(s, fan_off, fan, v, q)) {
          best = v;
          best_d = d;
        }
      };
      for (int k = 0; k < 3; ++k) consider(s.triangles[3 * face[u] + k]);
      for (int k = 0; k < 3 && best < 0; ++k) {  // else the corners of the triangles around them
        const int c = s.triangles[3 * face[u] + k];
        for (int f = fan_off[c]; f < fan_off[c + 1]; ++f)
          for (int i = 0; i < 3; ++i) consider(s.triangles[3 * fan[f] + i]);
      }
      if (best < 0) continue;
      s.uv[best] = q;
      points[best] = target[u];
      snapped[best] = 1;
      ++moved;
    }
    if (moved == before) break;
  }
  // Where the remesh is too coarse for the surface, snapping only moves the gaps around.
  if (moved > 0 && measure() >= worst_before) {
    s.uv = uv_before;
    points = points_before;
    return 0;
  }
  return moved;
}

SurfaceMesh build_mesh(const std::vector<Vec3>& points, const std::vector<int>& tris) {
  SurfaceMesh m;
  m.reserve(points.size(), points.size() + tris.size() / 3, tris.size() / 3);
  std::vector<Vertex> v(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    v[i] = m.add_vertex(Point3(points[i].x(), points[i].y(), points[i].z()));
  for (std::size_t f = 0; f * 3 < tris.size(); ++f)
    if (m.add_face(v[tris[3 * f]], v[tris[3 * f + 1]], v[tris[3 * f + 2]]) ==
        SurfaceMesh::null_face())
      throw SolverError("the remesh is not manifold at triangle " + std::to_string(f) +
                        "; the base mesh is invalid (try another --base)");
  return m;
}

SubdivisionRemesh remesh_disc(const SurfaceMesh& mesh, const SubdivisionRemeshOptions& o) {
  const auto start = Clock::now();
  SubdivisionRemesh r;
  report(o, "parameterize", 0.0);
  BoundaryOptions bo;
  bo.map = o.boundary;
  DiscParam disc = parameterize_disc(mesh, o.param, bo);
  if (o.curvature_adaptation < 0.0)
    throw InputError("the curvature adaptation must be >= 0, got " +
                     std::to_string(o.curvature_adaptation));
  if (o.curvature_adaptation > 0.0 && o.weights == RemeshWeights::area)
    disc.density = curvature_density(disc.flat, disc.positions, o.curvature_adaptation);
  r.seconds_param = disc.seconds;
  r.warnings = disc.warnings;
  const auto t_base = Clock::now();
  const BoundaryCurve curve = boundary_curve(disc, o.space);
  RemeshBase base = o.base;
  if (base == RemeshBase::automatic)
    base = (o.boundary == BoundaryMap::circle || o.boundary == BoundaryMap::circle_uniform) &&
                   !o.param.mips
               ? RemeshBase::hexagon
               : RemeshBase::delaunay;
  r.base = base;
  report(o, "base mesh", 0.1);
  PlanarMesh s = base == RemeshBase::hexagon    ? hexagon_base(curve)
                 : base == RemeshBase::triangle ? triangle_base(curve)
                                                : delaunay_base(disc, curve, o);
  r.base_input_vertex = s.input_vertex;
  r.seconds_base = seconds_since(t_base);
  r.levels = choose_levels(o, s.triangles.size() / 3);
  check_memory(double(s.triangles.size() / 3), r.levels, o.max_memory_bytes);
  report(o, "refine", 0.2);
  const auto t_refine = Clock::now();
  refine(s, curve, r.levels, r);
  r.seconds_refine = seconds_since(t_refine);
  report(o, "solve", 0.4);
  const auto t_loc = Clock::now();
  const TriangleLocator locator(disc.uv, disc.flat.triangles);
  r.seconds_lift += seconds_since(t_loc);
  std::vector<Vec3> points = place_interior(s, disc, locator, o, r);
  const auto t_snap = Clock::now();
  if (o.snap && o.weights == RemeshWeights::area) r.snapped = snap_to_input(s, disc, points);
  r.seconds_lift += seconds_since(t_snap);
  report(o, "mesh", 0.9);
  r.mesh = build_mesh(points, s.triangles);
  r.uv = std::move(s.uv);
  r.seconds_total = seconds_since(start);
  report(o, "done", 1.0);
  return r;
}

// Per patch: its faces of T' in the coordinates (b1, b2) of the base triangle (affine image of
// the barycentric coordinates), one point per face corner.
struct PatchLocators {
  std::vector<std::vector<Vec2>> uv;
  std::vector<std::vector<Vec3>> positions;
  std::vector<std::vector<int>> triangles;
  std::vector<TriangleLocator> locators;
};

PatchLocators patch_locators(const Atlas& atlas) {
  const std::size_t patches = atlas.base.faces.size();
  PatchLocators pl;
  pl.uv.resize(patches);
  pl.positions.resize(patches);
  pl.triangles.resize(patches);
  const SurfaceMesh& refined = atlas.paths.refined;
  std::size_t f = 0;
  for (Face face : refined.faces()) {
    const int p = atlas.paths.face_patch[f];
    // corner_barycentric is in FlatMesh order: source(halfedge(f)) first (vertices_around_face
    // would start at its target and pair each position with the next corner's coordinates).
    const Halfedge h = refined.halfedge(face);
    const Vertex corners[3] = {refined.source(h), refined.target(h),
                               refined.target(refined.next(h))};
    for (int k = 0; k < 3; ++k) {
      const Vec3& b = atlas.corner_barycentric[f][k];
      pl.triangles[p].push_back(static_cast<int>(pl.uv[p].size()));
      pl.uv[p].emplace_back(b[1], b[2]);
      const Point3& q = refined.point(corners[k]);
      pl.positions[p].emplace_back(q.x(), q.y(), q.z());
    }
    ++f;
  }
  pl.locators.reserve(patches);
  for (std::size_t p = 0; p < patches; ++p) pl.locators.emplace_back(pl.uv[p], pl.triangles[p]);
  return pl;
}

// Per base triangle of the atlas path: its points of T^J placed by (3.1) with the area weights
// (3.2) in the patch map's coordinates (b1, b2) (nested iteration as for discs, place_interior),
// the vertices on the base edges kept at the uniform split, which both patches beside an edge
// name identically (no cracks), and lifted through the patch map. Where a patch map squeezes a
// protrusion into a corner of its base triangle, the area weights spread the points over it.
void area_weights_in_patches(const PatchLocators& pl, const std::vector<int>& tris,
                             const std::vector<int>& tri_base,
                             const std::vector<std::array<Vec3, 3>>& tri_bary,
                             const SubdivisionRemeshOptions& o, std::vector<Vec3>& points,
                             SubdivisionRemesh& r) {
  const int n = 1 << r.levels;
  const std::size_t patches = pl.locators.size();
  const auto grid_index = [n](const Vec2& b) {
    return static_cast<int>(std::lround(b.x() * n)) * (n + 1) +
           static_cast<int>(std::lround(b.y() * n));
  };
  // Per patch: the global vertex at each grid point (i, j) of the base triangle.
  std::vector<std::vector<int>> grid(patches);
  for (std::size_t t = 0; t < tri_base.size(); ++t) {
    std::vector<int>& g = grid[tri_base[t]];
    if (g.empty()) g.assign(std::size_t(n + 1) * (n + 1), -1);
    for (int k = 0; k < 3; ++k)
      g[grid_index(Vec2(tri_bary[t][k][1], tri_bary[t][k][2]))] = tris[3 * t + k];
  }
  const double r2 = std::sqrt(2.0);
  BoundaryCurve curve;
  curve.uv = {Vec2(0, 0), Vec2(1, 0), Vec2(0, 1)};
  curve.t = {0.0, 1.0, 1.0 + r2, 2.0 + r2};
  curve.length = 2.0 + r2;
  SubdivisionRemeshOptions local = o;
  local.progress = nullptr;
  std::vector<int> iterations(patches, 0);
  std::vector<std::uint8_t> converged(patches, 1);
  report(o, "area weights", 0.8);
  // Patches are independent and write disjoint vertices (their interiors).
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, patches, 16), [&](const auto& range) {
    for (std::size_t p = range.begin(); p < range.end(); ++p) {
      PlanarMesh s;
      s.uv = curve.uv;
      s.t = {0.0, 1.0, 1.0 + r2};
      s.triangles = {0, 1, 2};
      SubdivisionRemesh rp;
      refine(s, curve, r.levels, rp);
      std::vector<int> global(s.uv.size());
      for (std::size_t v = 0; v < s.uv.size(); ++v) global[v] = grid[p][grid_index(s.uv[v])];
      DiscParam disc;
      disc.flat.triangles = pl.triangles[p];
      disc.positions = pl.positions[p];
      const std::vector<Vec3> lifted = place_interior(s, disc, pl.locators[p], local, rp);
      for (std::size_t v = 0; v < s.uv.size(); ++v)
        if (s.t[v] == kNoT) points[global[v]] = lifted[v];
      iterations[p] = rp.iterations;
      converged[p] = rp.converged;
    }
  });
  for (std::size_t p = 0; p < patches; ++p) r.iterations += iterations[p];
  r.converged = std::all_of(converged.begin(), converged.end(), [](std::uint8_t c) { return c; });
  if (!r.converged)
    r.warnings.push_back(
        "the area weights still moved the vertices after the iteration limit in some patch; "
        "the last positions are used");
}

// The base size of the atlas path: given, or target / 4^3 within [100, input faces / 3].
int atlas_base_target(const SurfaceMesh& mesh, const SubdivisionRemeshOptions& o) {
  if (o.atlas_base_faces > 0) return o.atlas_base_faces;
  if (o.target_faces <= 0) return 100;
  const long long cap = std::max<long long>(100, mesh.number_of_faces() / 3);
  return static_cast<int>(std::clamp<long long>(o.target_faces / 64, 100, cap));
}

// Input vertices farther from the remesh than this times its mean edge length get a remesh
// vertex snapped onto them (SurfaceRelaxer::snap; camel 100k faces: 0.25 leaves the tail's tip
// uncovered, 1.0 snaps too few; 0.5 measured best).
constexpr double kSnapDistance = 0.5;
// After the relaxation (snap): input vertices and edge midpoints farther than this times the mean
// edge (the disc snap's quarter edge). Camel 100k faces: Hausdorff input -> remesh 0.29% -> 0.20%
// (the ears' and feet's ridges), elephant 0.20% -> 0.11%; the midpoints snapped before the
// relaxation leave vertices fixed where the relaxation needs them (camel 0.28%).
constexpr double kFinalSnapDistance = 0.25;
// The snaps before and between the relaxations may turn a triangle of the moved vertex's fan by
// up to this (the final snap: SurfaceSnap's 60 degrees). Camel, Hausdorff remesh to input /
// input to remesh, min angle, 60 -> 70 degrees: 100k faces 0.17% / 0.20% -> 0.17% / 0.18%,
// 3.6 degrees both; 50k faces 0.49% / 0.82%, 1.3 degrees -> 0.34% / 0.82%, 1.0 degrees; 200k
// and elephant at 50k, 100k, 200k unchanged. The limit is sensitive: 65 and 75 leave camel at
// 100k with a minimum angle below 1 degree (slivers the relaxation does not undo).
constexpr double kRelaxSnapTurnDegrees = 70.0;
//! The final snap's limit (SurfaceSnap's default).
constexpr double kFinalSnapTurnDegrees = 60.0;

// The lifted vertices relaxed on the input surface (SurfaceRelaxer): the patch maps squeeze the
// surface near their base paths and inside protrusions, where the uniform split's triangles get
// thin (camel, elephant: minimum angles below 0.1 degree) and cut across tips. First the input
// vertices the remesh misses are snapped to, then relaxation, snapping and a shorter relaxation
// again. Base vertices move too (only the boundary stays); the connectivity is unchanged.
void relax_atlas_remesh(const SurfaceMesh& input, const std::vector<int>& tris,
                        const SubdivisionRemeshOptions& o, SubdivisionRemesh& r) {
  if (o.surface_relaxation <= 0) return;
  const auto t0 = Clock::now();
  report(o, "relax", 0.9);
  std::vector<Vec3> points(r.mesh.number_of_vertices());
  std::vector<std::uint8_t> fixed(points.size(), 0);
  for (Vertex v : r.mesh.vertices()) {
    const Point3& q = r.mesh.point(v);
    points[v.idx()] = Vec3(q.x(), q.y(), q.z());
    fixed[v.idx()] = r.mesh.is_border(v);
  }
  SurfaceRelaxer relaxer(input, tris, static_cast<int>(points.size()),
                         o.weights == RemeshWeights::area ? o.relaxation_curvature : 0.0);
  const auto snap = [&](double distance, bool edge_midpoints, double max_turn_degrees) {
    SurfaceSnap s;
    s.threshold = distance * mean_edge_length(points, tris);
    s.edge_midpoints = edge_midpoints;
    s.max_turn_degrees = max_turn_degrees;
    r.snapped += relaxer.snap(s, fixed, points);
  };
  SurfaceRelaxation relax;
  relax.iterations = o.surface_relaxation;
  snap(kSnapDistance, false, kRelaxSnapTurnDegrees);
  (void)relaxer.relax(relax, fixed, points);
  snap(kSnapDistance, false, kRelaxSnapTurnDegrees);
  relax.iterations = (o.surface_relaxation + 1) / 2;
  (void)relaxer.relax(relax, fixed, points);
  if (o.snap) snap(kFinalSnapDistance, true, kFinalSnapTurnDegrees);
  for (Vertex v : r.mesh.vertices())
    r.mesh.point(v) = Point3(points[v.idx()].x(), points[v.idx()].y(), points[v.idx()].z());
  // Base vertices moved off the input vertices they started on.
  for (std::size_t i = 0; i < r.base_input_vertex.size(); ++i)
    if (r.base_input_vertex[i] >= 0 &&
        r.mesh.point(Vertex(static_cast<int>(i))) != input.point(Vertex(r.base_input_vertex[i])))
      r.base_input_vertex[i] = -1;
  r.seconds_relax = seconds_since(t0);
}

// Fig. 3.2: every base triangle split J times in barycentric coordinates and lifted through its
// patch map; vertices on base edges are shared, so the remesh has no cracks.
// `given`: the user's base mesh instead of the simplification's.
SubdivisionRemesh remesh_atlas(const SurfaceMesh& mesh, const SubdivisionRemeshOptions& o,
                               const BaseMesh* given = nullptr) {
  const auto start = Clock::now();
  SubdivisionRemesh r;
  r.base = RemeshBase::atlas;
  r.atlas_base_target =
      given != nullptr ? static_cast<int>(given->faces.size()) : atlas_base_target(mesh, o);
  r.levels = choose_levels(o, static_cast<std::size_t>(r.atlas_base_target));
  check_memory(double(r.atlas_base_target), r.levels, o.max_memory_bytes);
  AtlasOptions ao;
  ao.base.target_faces = r.atlas_base_target;
  ao.base.seed = o.seed;
  ao.paths.seed = o.seed;
  ao.pack = false;  // the remesh reads the patch maps (corner_barycentric) alone
  if (o.progress)
    ao.progress = [&](const std::string& stage, double f) {
      o.progress("atlas: " + stage, 0.6 * f);
    };
  const Atlas atlas = given != nullptr ? build_atlas(mesh, *given, ao) : build_atlas(mesh, ao);
  r.seconds_param = atlas.seconds_total;
  r.warnings = atlas.warnings;
  const std::size_t nb = atlas.base.vertices.size();
  r.levels = choose_levels(o, atlas.base.faces.size());
  check_memory(double(atlas.base.faces.size()), r.levels, o.max_memory_bytes);
  const auto t_refine = Clock::now();
  report(o, "refine", 0.6);
  std::vector<int> tris;
  for (const auto& f : atlas.base.faces) tris.insert(tris.end(), f.begin(), f.end());
  std::vector<int> tri_base(atlas.base.faces.size());
  std::vector<std::array<Vec3, 3>> tri_bary(atlas.base.faces.size());
  for (std::size_t f = 0; f < tri_base.size(); ++f) {
    tri_base[f] = static_cast<int>(f);
    tri_bary[f] = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  }
  int nv = static_cast<int>(nb);
  r.level_vertices.push_back(nv);
  r.level_triangles.push_back(tris);
  for (int j = 0; j < r.levels; ++j) {
    Split split = split_one_to_four(nv, tris);
    nv += static_cast<int>(split.parents.size());
    std::vector<int> child_base(4 * tri_base.size());
    std::vector<std::array<Vec3, 3>> child_bary(4 * tri_base.size());
    for (std::size_t t = 0; t < tri_base.size(); ++t)
      for (int c = 0; c < 4; ++c) {
        child_base[4 * t + c] = tri_base[t];
        const auto corners = child_corners(c);
        for (int k = 0; k < 3; ++k) {
          const auto& w = corners[k];
          child_bary[4 * t + c][k] =
              w[0] * tri_bary[t][0] + w[1] * tri_bary[t][1] + w[2] * tri_bary[t][2];
        }
      }
    tris = std::move(split.triangles);
    tri_base = std::move(child_base);
    tri_bary = std::move(child_bary);
    r.level_vertices.push_back(nv);
    r.level_triangles.push_back(tris);
  }
  r.seconds_refine = seconds_since(t_refine);
  report(o, "lift", 0.8);
  const auto t_lift = Clock::now();
  const PatchLocators pl = patch_locators(atlas);
  std::vector<Vec3> points(nv);
  std::vector<std::uint8_t> placed(nv, 0);
  for (std::size_t i = 0; i < nb; ++i) {
    const Point3& q = atlas.paths.refined.point(Vertex(atlas.base.vertices[i]));
    points[i] = Vec3(q.x(), q.y(), q.z());
    placed[i] = 1;
  }
  // With area weights the patches place their interior vertices themselves
  // (area_weights_in_patches): only the vertices on base edges are lifted here.
  const bool patches_place_interiors = o.weights == RemeshWeights::area && r.levels > 1;
  for (std::size_t t = 0; t < tri_base.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int v = tris[3 * t + k];
      if (placed[v]) continue;
      const int p = tri_base[t];
      const Vec3& b = tri_bary[t][k];
      if (patches_place_interiors && b.minCoeff() > 0.0) continue;
      points[v] =
          interpolate(pl.locators[p].locate(Vec2(b[1], b[2])), pl.triangles[p], pl.positions[p]);
      placed[v] = 1;
    }
  r.seconds_lift = seconds_since(t_lift);
  if (patches_place_interiors) {
    const auto t_solve = Clock::now();
    area_weights_in_patches(pl, tris, tri_base, tri_bary, o, points, r);
    r.seconds_solve = seconds_since(t_solve);
  }
  r.base_input_vertex = atlas.base.vertices;
  r.mesh = build_mesh(points, tris);
  relax_atlas_remesh(mesh, tris, o, r);
  r.seconds_total = seconds_since(start);
  report(o, "done", 1.0);
  return r;
}

}  // namespace

std::string to_string(RemeshBase b) {
  switch (b) {
    case RemeshBase::automatic:
      return "auto";
    case RemeshBase::hexagon:
      return "hexagon";
    case RemeshBase::triangle:
      return "triangle";
    case RemeshBase::delaunay:
      return "delaunay";
    case RemeshBase::atlas:
      return "atlas";
  }
  return "auto";
}

RemeshBase remesh_base_from_string(const std::string& name) {
  for (RemeshBase b : {RemeshBase::automatic, RemeshBase::hexagon, RemeshBase::triangle,
                       RemeshBase::delaunay, RemeshBase::atlas})
    if (to_string(b) == name) return b;
  throw InputError("unknown base '" + name + "'; use auto, hexagon, triangle, delaunay or atlas");
}

double remesh_memory_estimate(double faces) {
  // Per face: the levels' triangle lists (16 B), the SurfaceMesh (~100 B), per vertex (faces / 2)
  // uv, t, positions, adjacency, the Cholesky factor and the atlas's per-triangle coordinates.
  return 600.0 * faces + 64e6;
}

SurfaceMesh SubdivisionRemesh::level_mesh(int k) const {
  if (k < 0 || k >= static_cast<int>(level_vertices.size()))
    throw InputError("level " + std::to_string(k) + " is not in 0.." +
                     std::to_string(level_vertices.size() - 1));
  std::vector<Vec3> points(level_vertices[k]);
  for (int i = 0; i < level_vertices[k]; ++i) {
    const Point3& q = mesh.point(Vertex(i));
    points[i] = Vec3(q.x(), q.y(), q.z());
  }
  return build_mesh(points, level_triangles[k]);
}

SubdivisionRemesh remesh_subdivision(const SurfaceMesh& mesh,
                                     const SubdivisionRemeshOptions& options) {
  check_levels(options.levels);
  if (mesh.number_of_faces() == 0) throw InputError("the mesh has no faces");
  const bool disc = is_disc(mesh);
  if (options.base == RemeshBase::atlas || (!disc && options.base == RemeshBase::automatic))
    return remesh_atlas(mesh, options);
  if (!disc)
    throw InputError("--base " + to_string(options.base) + " needs a disc; this mesh has " +
                     std::to_string(boundary_loops(mesh).size()) + " boundary loops and genus " +
                     std::to_string(genus(mesh)) + ": use --base auto (the atlas)");
  return remesh_disc(mesh, options);
}

SubdivisionRemesh remesh_subdivision_over_base(const SurfaceMesh& mesh, const BaseMesh& base,
                                               const SubdivisionRemeshOptions& options) {
  check_levels(options.levels);
  return remesh_atlas(mesh, options, &base);
}

}  // namespace mercator
