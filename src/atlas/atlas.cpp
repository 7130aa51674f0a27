// Patch maps and the texture atlas (thesis 1.4, third step): chord-length parameterization of the
// surface edges over the base edges (1.2.1), the shape-preserving map of each surface triangle's
// interior over its base triangle (1.2.4, eq. 1.17; bijective by Cor. 1.3), and the charts packed
// into the unit square.
#include "core/stopwatch.hpp"

#include <mercator/atlas/atlas.hpp>
#include <mercator/core/flat_mesh.hpp>
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>
#include <mercator/metrics/distortion.hpp>
#include <mercator/param/linear.hpp>
#include <mercator/param/weights.hpp>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

namespace mercator {
namespace {

using Clock = std::chrono::steady_clock;

double cross2(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

//! Calls the optional progress callback; serialized, so it may be called from TBB workers.
class Progress {
 public:
  explicit Progress(const AtlasOptions& options) : callback_(options.progress) {}
  void operator()(const std::string& stage, double fraction) {
    if (!callback_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    callback_(stage, fraction);
  }

 private:
  const std::function<void(const std::string&, double)>& callback_;
  std::mutex mutex_;
};

// ---------------------------------------------------------------------------------------------
// Input checks and the path parameters

//! Where a vertex of T' lies on the base mesh's edge graph.
struct PathIndex {
  std::vector<int> base_vertex;  //!< per vertex of T': the base vertex it is, or -1
  std::vector<int> path;         //!< per vertex of T': the path it is interior to, or -1
  std::vector<int> position;     //!< its index in that path
  //! per path: chord-length parameter t of each of its vertices, 0 at base_edges[e][0] and 1 at
  //! base_edges[e][1] exactly (thesis 1.2.1: t_k = sum of the first k segment lengths / total)
  std::vector<std::vector<double>> t;
  std::map<std::pair<int, int>, int> edge_of;  //!< (a, b), a < b -> base edge index
};

PathIndex index_paths(const BaseMesh& base, const SurfacePaths& sp, const FlatMesh& flat) {
  const int nv = flat.num_vertices;
  const int nb = static_cast<int>(base.vertices.size());
  PathIndex ix;
  ix.base_vertex.assign(nv, -1);
  ix.path.assign(nv, -1);
  ix.position.assign(nv, -1);
  for (int b = 0; b < nb; ++b) {
    const int v = base.vertices[b];
    if (v < 0 || v >= nv)
      throw InputError("base vertex " + std::to_string(b) + " is mesh vertex " + std::to_string(v) +
                       ", which the refined mesh (" + std::to_string(nv) +
                       " vertices) does not have");
    if (ix.base_vertex[v] >= 0)
      throw InputError("base vertices " + std::to_string(ix.base_vertex[v]) + " and " +
                       std::to_string(b) + " are the same mesh vertex " + std::to_string(v));
    ix.base_vertex[v] = b;
  }
  if (sp.paths.size() != sp.base_edges.size())
    throw InputError(std::to_string(sp.paths.size()) + " paths for " +
                     std::to_string(sp.base_edges.size()) + " base edges; give one per edge");
  ix.t.resize(sp.paths.size());
  for (std::size_t e = 0; e < sp.paths.size(); ++e) {
    const auto [a, b] = sp.base_edges[e];
    const std::string name = "path " + std::to_string(e) + " (base edge " + std::to_string(a) +
                             "-" + std::to_string(b) + ")";
    if (a < 0 || b >= nb || a >= b)
      throw InputError(name + ": base edges must be {a, b} with 0 <= a < b < " +
                       std::to_string(nb));
    if (!ix.edge_of.emplace(std::make_pair(a, b), static_cast<int>(e)).second)
      throw InputError(name + ": the base edge is listed twice");
    const std::vector<int>& path = sp.paths[e];
    if (path.size() < 2 || path.front() != base.vertices[a] || path.back() != base.vertices[b])
      throw InputError(name + " must run from mesh vertex " + std::to_string(base.vertices[a]) +
                       " to " + std::to_string(base.vertices[b]));
    std::vector<double>& t = ix.t[e];
    t.assign(path.size(), 0.0);
    for (std::size_t k = 1; k < path.size(); ++k) {
      const int v = path[k];
      if (v < 0 || v >= nv)
        throw InputError(name + ": vertex " + std::to_string(v) + " is out of range");
      t[k] = t[k - 1] + (flat.position(v) - flat.position(path[k - 1])).norm();
      if (k + 1 == path.size()) break;
      if (ix.base_vertex[v] >= 0)
        throw InputError(name + " passes through base vertex " + std::to_string(ix.base_vertex[v]) +
                         " (mesh vertex " + std::to_string(v) + ")");
      if (ix.path[v] >= 0)
        throw InputError(name + " and path " + std::to_string(ix.path[v]) + " share mesh vertex " +
                         std::to_string(v) + "; surface edges may meet only at base vertices");
      ix.path[v] = static_cast<int>(e);
      ix.position[v] = static_cast<int>(k);
    }
    const double length = t.back();
    if (!(length > 0.0) || !std::isfinite(length))
      throw InputError(name + " has zero or non-finite length");
    for (std::size_t k = 1; k + 1 < t.size(); ++k) t[k] /= length;
    t.back() = 1.0;
  }
  return ix;
}

// ---------------------------------------------------------------------------------------------
// One patch map

//! The base triangle laid out isometrically: A at the origin, B on the positive x axis, C above.
std::array<Vec2, 3> layout_triangle(const Vec3& a, const Vec3& b, const Vec3& c, bool& degenerate) {
  const double ab = (b - a).norm(), ac = (c - a).norm();
  const Vec3 n = (b - a).cross(c - a);
  const double twice_area = n.norm();
  const double longest = std::max({ab, ac, (c - b).norm()});
  degenerate = !(twice_area > 1e-12 * longest * longest);
  if (degenerate) {  // an equilateral triangle of the same perimeter
    const double side = std::max((ab + ac + (c - b).norm()) / 3.0, 1e-300);
    return {Vec2(0, 0), Vec2(side, 0), Vec2(0.5 * side, 0.5 * std::sqrt(3.0) * side)};
  }
  const double x = (b - a).dot(c - a) / ab;
  return {Vec2(0, 0), Vec2(ab, 0), Vec2(x, twice_area / ab)};
}

struct PatchResult {
  std::vector<int> vertices;  //!< local -> vertex of T', increasing
  std::vector<Vec3> bary;     //!< per local vertex, w.r.t. the base face's corners
  std::array<Vec2, 3> layout;
  double surface_area = 0.0;
  int flipped = 0;
  double mips = 0.0;
  std::vector<double> face_mips;  //!< per face of the patch (order of the patch's face list)
  int degenerate_faces = 0;       //!< zero area or a zero-length edge (compute_weights)
  int fallback_vertices = 0;      //!< interior vertices whose weights fell back to uniform
  std::vector<std::string> warnings;
};

PatchResult map_patch(int patch, const BaseMesh& base, const FlatMesh& flat, const PathIndex& ix,
                      const std::vector<int>& faces) {
  PatchResult r;
  const std::string name = "patch " + std::to_string(patch);
  const std::array<int, 3> corners = base.faces[patch];
  if (faces.empty())
    throw SolverError(name + " (base face " + std::to_string(patch) +
                      ") has no faces; the surface paths do not cut the mesh into one disc per "
                      "base face (try a larger base mesh)");
  // The three base edges of the face, as path ids and direction.
  std::array<int, 3> edge{};
  for (int k = 0; k < 3; ++k) {
    const int a = corners[k], b = corners[(k + 1) % 3];
    const auto it = ix.edge_of.find({std::min(a, b), std::max(a, b)});
    if (it == ix.edge_of.end())
      throw InputError("base face " + std::to_string(patch) + ": its edge " + std::to_string(a) +
                       "-" + std::to_string(b) + " has no path");
    edge[k] = it->second;
  }

  // Local vertices: the sorted distinct corners of the patch's faces.
  r.vertices.reserve(faces.size() / 2 + 3);
  for (int f : faces)
    for (int k = 0; k < 3; ++k) r.vertices.push_back(flat.triangles[3 * f + k]);
  std::sort(r.vertices.begin(), r.vertices.end());
  r.vertices.erase(std::unique(r.vertices.begin(), r.vertices.end()), r.vertices.end());
  const auto local = [&](int v) {
    return static_cast<int>(std::lower_bound(r.vertices.begin(), r.vertices.end(), v) -
                            r.vertices.begin());
  };
  SurfaceMesh mesh;
  mesh.reserve(static_cast<SurfaceMesh::size_type>(r.vertices.size()),
               static_cast<SurfaceMesh::size_type>(faces.size() * 3 / 2 + 3),
               static_cast<SurfaceMesh::size_type>(faces.size()));
  for (int v : r.vertices) {
    const Vec3 p = flat.position(v);
    mesh.add_vertex(Point3(p.x(), p.y(), p.z()));
  }
  std::vector<int> local_triangles(3 * faces.size());
  for (std::size_t i = 0; i < faces.size(); ++i) {
    for (int k = 0; k < 3; ++k)
      local_triangles[3 * i + k] = local(flat.triangles[3 * faces[i] + k]);
    if (mesh.add_face(Vertex(local_triangles[3 * i]), Vertex(local_triangles[3 * i + 1]),
                      Vertex(local_triangles[3 * i + 2])) == mesh.null_face())
      throw SolverError(name + " is not a manifold disc (face " + std::to_string(faces[i]) +
                        " of the refined mesh does not fit); the surface paths are invalid");
  }
  if (!is_disc(mesh))
    throw SolverError(name + " is not a disc (" + std::to_string(boundary_loops(mesh).size()) +
                      " boundary loops, genus " + std::to_string(genus(mesh)) +
                      "); the surface paths do not cut the mesh into one disc per base face");
  const FlatMesh pflat = flatten(mesh);

  // Boundary: chord-length parameters along the three paths (thesis 1.2.1, 1.4). The barycentric
  // coordinates of a path vertex are built from the path's own t (and 1 - t) so that both patches
  // beside the path name exactly the same point of the base edge.
  const int n = pflat.num_vertices;
  r.bary.assign(n, Vec3::Zero());
  std::vector<int> fixed;
  std::vector<char> is_fixed(n, 0);
  for (int i = 0; i < n; ++i) {
    const int v = r.vertices[i];
    if (ix.base_vertex[v] >= 0) {
      const int b = ix.base_vertex[v];
      const int k = b == corners[0] ? 0 : b == corners[1] ? 1 : b == corners[2] ? 2 : -1;
      if (k < 0)
        throw SolverError(name + " contains base vertex " + std::to_string(b) +
                          ", which is no corner of its base face; the surface paths are invalid");
      r.bary[i][k] = 1.0;
    } else if (ix.path[v] >= 0) {
      const int e = ix.path[v];
      const int k = e == edge[0] ? 0 : e == edge[1] ? 1 : e == edge[2] ? 2 : -1;
      if (k < 0)
        throw SolverError(name + " contains mesh vertex " + std::to_string(v) + " of path " +
                          std::to_string(e) +
                          ", which bounds other patches only; the surface paths are invalid");
      const double t = ix.t[e][ix.position[v]];
      const int a = corners[k], b = corners[(k + 1) % 3];
      // t runs from the smaller base vertex to the larger one
      r.bary[i][k] = a < b ? 1.0 - t : t;
      r.bary[i][(k + 1) % 3] = a < b ? t : 1.0 - t;
    } else {
      continue;
    }
    is_fixed[i] = 1;
    fixed.push_back(i);
  }
  std::size_t boundary_count = 0;
  for (int i = 0; i < n; ++i) {
    boundary_count += pflat.on_boundary[i];
    if (pflat.on_boundary[i] != is_fixed[i])
      throw SolverError(name + ": mesh vertex " + std::to_string(r.vertices[i]) +
                        (is_fixed[i] ? " lies on one of its paths but inside the patch"
                                     : " lies on the patch's boundary but on none of its paths") +
                        "; the surface paths are invalid");
  }
  std::size_t path_vertices = 0;
  for (int e : edge) path_vertices += ix.t[e].size() - 1;
  if (boundary_count != path_vertices)
    throw SolverError(name + " is bounded by " + std::to_string(boundary_count) +
                      " vertices, but its three paths have " + std::to_string(path_vertices) +
                      "; the surface paths are invalid");

  // Interior: shape-preserving weights (eq. 1.17), boundary fixed on the base triangle.
  bool degenerate = false;
  r.layout = layout_triangle(flat.position(base.vertices[corners[0]]),
                             flat.position(base.vertices[corners[1]]),
                             flat.position(base.vertices[corners[2]]), degenerate);
  if (degenerate)
    r.warnings.push_back("base face " + std::to_string(patch) +
                         " is degenerate (collinear corners); its patch was mapped over an "
                         "equilateral triangle of the same perimeter");
  const auto to_plane = [&](const Vec3& b) {
    return Vec2(b[0] * r.layout[0] + b[1] * r.layout[1] + b[2] * r.layout[2]);
  };
  std::vector<Vec2> uv(n);
  std::vector<Vec2> fixed_uv(fixed.size());
  for (std::size_t j = 0; j < fixed.size(); ++j)
    fixed_uv[j] = uv[fixed[j]] = to_plane(r.bary[fixed[j]]);
  if (fixed.size() < static_cast<std::size_t>(n)) {
    const WeightRows weights = compute_weights(pflat, Weights::shape_preserving);
    r.degenerate_faces = static_cast<int>(weights.degenerate_faces.size());
    r.fallback_vertices = static_cast<int>(weights.fallback_vertices.size());
    Parameterization map = solve_linear_map(pflat, weights, fixed, fixed_uv);
    if (!map.stats.converged)
      throw SolverError(name + ": the linear solve did not converge (residual " +
                        std::to_string(map.stats.residual) + ")");
    // Barycentric coordinates of the interior vertices in the laid-out base triangle.
    const Vec2 e1 = r.layout[1] - r.layout[0], e2 = r.layout[2] - r.layout[0];
    const double det = cross2(e1, e2);
    for (int i = 0; i < n; ++i) {
      if (is_fixed[i]) continue;
      uv[i] = map.uv[i];
      const Vec2 d = uv[i] - r.layout[0];
      const double b1 = cross2(d, e2) / det, b2 = cross2(e1, d) / det;
      r.bary[i] = Vec3(1.0 - b1 - b2, b1, b2);
    }
  }

  // Flips and E_M of the patch map (eq. 1.23), measured in the laid-out base triangle.
  DistortionOptions dopt;
  dopt.check_boundary = false;
  const DistortionMetrics m = measure_distortion(mesh, uv, dopt);
  r.flipped = static_cast<int>(m.flipped_triangles);
  r.mips = m.mips_energy;
  r.face_mips = m.per_face_mips;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const Vec3 p0 = flat.position(flat.triangles[3 * faces[i]]);
    const Vec3 p1 = flat.position(flat.triangles[3 * faces[i] + 1]);
    const Vec3 p2 = flat.position(flat.triangles[3 * faces[i] + 2]);
    r.surface_area += 0.5 * (p1 - p0).cross(p2 - p0).norm();
  }
  // measure_distortion's faces are the patch mesh's faces, added in the order of `faces`.
  return r;
}

// ---------------------------------------------------------------------------------------------
// Packing the charts into the unit square

using Polygon = std::vector<Vec2>;

//! Convex hull (counter-clockwise, Andrew's monotone chain) of a few points.
Polygon convex_hull(Polygon p) {
  std::sort(p.begin(), p.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p;
  Polygon h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross2(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross2(h[k - 1] - h[k - 2], p[i - 1] - h[k - 2]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

//! Smallest and largest x of a convex polygon on the line at height y (false if it misses it).
bool extent_at(const Polygon& p, double y, double& lo, double& hi) {
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2& a = p[i];
    const Vec2& b = p[(i + 1) % p.size()];
    if (y < std::min(a.y(), b.y()) || y > std::max(a.y(), b.y())) continue;
    if (a.y() == b.y()) {
      lo = std::min({lo, a.x(), b.x()});
      hi = std::max({hi, a.x(), b.x()});
    } else {
      const double x = a.x() + (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y());
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  }
  return lo <= hi;
}

//! The least shift dx such that p + (dx, 0) and q have disjoint interiors (-inf when their
//! y ranges do not overlap). right_q(y) - left_p(y) is concave on the common y range, so its
//! maximum is at a vertex height of either polygon or an end of the range.
double shift_to_clear(const Polygon& q, const Polygon& p) {
  double qlo = std::numeric_limits<double>::infinity(), qhi = -qlo, plo = qlo, phi = -qlo;
  for (const Vec2& v : q) qlo = std::min(qlo, v.y()), qhi = std::max(qhi, v.y());
  for (const Vec2& v : p) plo = std::min(plo, v.y()), phi = std::max(phi, v.y());
  const double lo = std::max(qlo, plo), hi = std::min(qhi, phi);
  if (!(lo < hi)) return -std::numeric_limits<double>::infinity();
  double shift = -std::numeric_limits<double>::infinity();
  const auto probe = [&](double y) {
    if (y < lo || y > hi) return;
    double ql, qh, pl, ph;
    if (extent_at(q, y, ql, qh) && extent_at(p, y, pl, ph)) shift = std::max(shift, qh - pl);
  };
  probe(lo);
  probe(hi);
  for (const Vec2& v : q) probe(v.y());
  for (const Vec2& v : p) probe(v.y());
  return shift;
}

//! A chart triangle rotated so that its longest edge is horizontal: "up" with the edge at the
//! bottom, "down" (rotated by 180 degrees) with it at the top. Rotations keep the orientation.
struct ShelfTriangle {
  int chart = -1;
  double length = 0.0, height = 0.0;
  std::array<Vec2, 3> up;    //!< corners (chart order) in [0, length] x [0, height]
  std::array<Vec2, 3> down;  //!< the same rotated by 180 degrees into the same box
};

ShelfTriangle shelf_triangle(int chart, const std::array<Vec2, 3>& t) {
  int m = 0;
  double best = -1.0;
  for (int k = 0; k < 3; ++k) {
    const double l = (t[(k + 1) % 3] - t[k]).norm();
    if (l > best) best = l, m = k;
  }
  const Vec2 dir = (t[(m + 1) % 3] - t[m]) / best;
  ShelfTriangle s;
  s.chart = chart;
  s.length = best;
  for (int k = 0; k < 3; ++k) {
    const Vec2 d = t[k] - t[m];
    s.up[k] = Vec2(d.dot(dir), cross2(dir, d));  // rotation taking dir to +x
  }
  s.up[m] = Vec2(0, 0);
  s.up[(m + 1) % 3] = Vec2(best, 0);
  s.height = s.up[(m + 2) % 3].y();
  for (int k = 0; k < 3; ++k) s.down[k] = Vec2(s.length - s.up[k].x(), s.height - s.up[k].y());
  return s;
}

struct Packing {
  std::vector<std::array<Vec2, 3>> corners;  //!< per chart, world units
  double width = 0.0, height = 0.0;
};

//! Shelf packing (tallest first) with shelves of width `shelf_width`; on a shelf each triangle is
//! placed "up" or "down", whichever ends further left, slid left until it is `pad` away from
//! the triangles already there (Minkowski sum with a square of half-side pad, which contains the
//! disc of radius pad). Up and down triangles interlock like the halves of parallelograms.
Packing shelf_pack(const std::vector<ShelfTriangle>& order, double shelf_width, double pad,
                   std::size_t charts) {
  Packing out;
  out.corners.resize(charts);
  std::vector<Polygon> shelf;       // padded hulls of the triangles on the current shelf
  std::vector<double> shelf_right;  // their largest x
  double y0 = 0.0, shelf_height = 0.0;
  const std::array<Vec2, 4> square = {Vec2(-pad, -pad), Vec2(pad, -pad), Vec2(pad, pad),
                                      Vec2(-pad, pad)};
  const auto place = [&](const std::array<Vec2, 3>& tri, double dy, double& dx) {
    Polygon p(tri.begin(), tri.end());
    for (Vec2& v : p) v.y() += dy;
    dx = 0.0;
    // Newest first: a hull that ends left of the shift found so far cannot push p further.
    for (std::size_t i = shelf.size(); i-- > 0;)
      if (shelf_right[i] > dx) dx = std::max(dx, shift_to_clear(shelf[i], p));
    return p;
  };
  for (const ShelfTriangle& s : order) {
    if (shelf.empty()) shelf_height = s.height;
    double dx_up = 0, dx_down = 0;
    Polygon up = place(s.up, y0, dx_up);
    Polygon down = place(s.down, y0 + shelf_height - s.height, dx_down);
    bool use_down = dx_down < dx_up;
    double dx = use_down ? dx_down : dx_up;
    if (!shelf.empty() && dx + s.length > shelf_width) {  // next shelf
      y0 += shelf_height + pad;
      shelf.clear();
      shelf_right.clear();
      shelf_height = s.height;
      up = place(s.up, y0, dx_up);
      use_down = false;
      dx = 0.0;
    }
    Polygon& p = use_down ? down : up;
    for (Vec2& v : p) v.x() += dx;
    const std::array<Vec2, 3>& local = use_down ? s.down : s.up;
    const double dy = use_down ? y0 + shelf_height - s.height : y0;
    for (int k = 0; k < 3; ++k) out.corners[s.chart][k] = local[k] + Vec2(dx, dy);
    out.width = std::max(out.width, dx + s.length);
    out.height = std::max(out.height, y0 + shelf_height);
    Polygon padded;
    for (const Vec2& v : p)
      for (const Vec2& d : square) padded.push_back(v + d);
    shelf.push_back(convex_hull(std::move(padded)));
    double right = -std::numeric_limits<double>::infinity();
    for (const Vec2& v : shelf.back()) right = std::max(right, v.x());
    shelf_right.push_back(right);
  }
  return out;
}

//! The best of a few shelf widths (squarest extent).
Packing pack_world(const std::vector<ShelfTriangle>& order, double pad, std::size_t charts) {
  double area = 0.0, longest = 0.0;
  for (const ShelfTriangle& s : order) {
    area += (s.length + pad) * (s.height + pad);
    longest = std::max(longest, s.length);
  }
  Packing best;
  double best_extent = std::numeric_limits<double>::infinity();
  for (double f : {0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 1.0, 1.1, 1.2, 1.35, 1.5}) {
    const double w = std::max(longest, f * std::sqrt(area));
    Packing p = shelf_pack(order, w, pad, charts);
    const double extent = std::max(p.width, p.height);
    if (extent < best_extent) best_extent = extent, best = std::move(p);
  }
  return best;
}

//! Charts of the given shapes (world units) packed into [padding, 1 - padding]^2 with gaps of at
//! least `padding` between them, uniformly scaled. The gap in world units, g, depends on the final
//! scale room / E(g) (E: the packing's extent), so g is iterated to the fixed point
//! g = padding E(g) / room from below, 1% over-relaxed so that it ends in a few packings.
std::vector<std::array<Vec2, 3>> pack_charts(const std::vector<std::array<Vec2, 3>>& shapes,
                                             double padding, std::vector<std::string>& warnings) {
  if (!(padding >= 0.0) || padding >= 0.25)
    throw InputError("chart_padding " + std::to_string(padding) + " must be in [0, 0.25)");
  std::vector<ShelfTriangle> order;
  order.reserve(shapes.size());
  for (std::size_t i = 0; i < shapes.size(); ++i)
    order.push_back(shelf_triangle(static_cast<int>(i), shapes[i]));
  std::stable_sort(order.begin(), order.end(), [](const ShelfTriangle& a, const ShelfTriangle& b) {
    return a.height > b.height;
  });
  const double room = 1.0 - 2.0 * padding;
  const auto extent = [](const Packing& p) { return std::max(p.width, p.height); };
  Packing p = pack_world(order, 0.0, shapes.size());
  double gap = padding * extent(p) / room;
  bool ok = padding == 0.0;
  for (int it = 0; it < 100 && !ok; ++it) {
    p = pack_world(order, gap, shapes.size());
    const double needed = padding * extent(p) / room;
    if (gap >= needed) {
      ok = true;
    } else {
      gap = 1.01 * needed;
    }
  }
  if (!ok) {  // the gaps alone need more than the square (about sqrt(charts) * padding >= 1)
    warnings.push_back("chart_padding " + std::to_string(padding) + " leaves no room for " +
                       std::to_string(shapes.size()) +
                       " charts; they were packed without gaps (use a smaller padding)");
    p = pack_world(order, 0.0, shapes.size());
  }
  const double scale = room / extent(p);
  std::vector<std::array<Vec2, 3>> out(shapes.size());
  for (std::size_t i = 0; i < shapes.size(); ++i)
    for (int k = 0; k < 3; ++k) out[i][k] = Vec2(padding, padding) + scale * p.corners[i][k];
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

Atlas build_atlas_from_paths(BaseMesh base, SurfacePaths paths, const AtlasOptions& options) {
  const auto start = Clock::now();
  Progress progress(options);
  const SurfaceMesh& refined = paths.refined;
  if (refined.has_garbage())
    throw InputError("the refined mesh has removed elements; call collect_garbage() first");
  const FlatMesh flat = flatten(refined);
  const int nf = flat.num_faces, nv = flat.num_vertices;
  const int np = static_cast<int>(base.faces.size());
  if (np == 0) throw InputError("the base mesh has no faces");
  if (paths.face_patch.size() != static_cast<std::size_t>(nf))
    throw InputError(std::to_string(paths.face_patch.size()) + " face_patch entries for " +
                     std::to_string(nf) + " faces of the refined mesh; give one per face");
  for (std::size_t i = 0; i < base.faces.size(); ++i)
    for (int c : base.faces[i])
      if (c < 0 || c >= static_cast<int>(base.vertices.size()))
        throw InputError("base face " + std::to_string(i) + " refers to base vertex " +
                         std::to_string(c) + ", which does not exist");
  const PathIndex ix = index_paths(base, paths, flat);

  // Faces per patch (counting sort, increasing face ids).
  std::vector<int> offsets(np + 1, 0), patch_faces(nf);
  for (int f = 0; f < nf; ++f) {
    const int p = paths.face_patch[f];
    if (p < 0 || p >= np)
      throw InputError("face " + std::to_string(f) + " of the refined mesh is in patch " +
                       std::to_string(p) + "; there are " + std::to_string(np) + " base faces");
    ++offsets[p + 1];
  }
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  {
    std::vector<int> fill(offsets.begin(), offsets.end() - 1);
    for (int f = 0; f < nf; ++f) patch_faces[fill[paths.face_patch[f]]++] = f;
  }

  // Patch maps, in parallel (each patch is an independent problem).
  progress("patch maps", 0.0);
  std::vector<PatchResult> results(np);
  std::atomic<int> done{0};
  tbb::parallel_for(tbb::blocked_range<int>(0, np, 1), [&](const tbb::blocked_range<int>& range) {
    for (int i = range.begin(); i < range.end(); ++i) {
      const std::vector<int> faces(patch_faces.begin() + offsets[i],
                                   patch_faces.begin() + offsets[i + 1]);
      results[i] = map_patch(i, base, flat, ix, faces);
      progress("patch maps", double(++done) / np);
    }
  });

  Atlas atlas;
  atlas.corner_barycentric.resize(nf);
  atlas.face_mips.resize(nf);
  atlas.vertex_base_face.assign(nv, -1);
  atlas.vertex_barycentric.assign(nv, Vec3::Zero());
  atlas.charts.resize(np);
  for (int i = 0; i < np; ++i) {
    const PatchResult& r = results[i];
    for (int j = offsets[i]; j < offsets[i + 1]; ++j) {
      const int f = patch_faces[j];
      for (int k = 0; k < 3; ++k) {
        const int v = flat.triangles[3 * f + k];
        const auto it = std::lower_bound(r.vertices.begin(), r.vertices.end(), v);
        atlas.corner_barycentric[f][k] = r.bary[it - r.vertices.begin()];
      }
      atlas.face_mips[f] = r.face_mips[j - offsets[i]];
    }
    for (std::size_t l = 0; l < r.vertices.size(); ++l) {
      const int v = r.vertices[l];
      if (atlas.vertex_base_face[v] < 0) {
        atlas.vertex_base_face[v] = i;
        atlas.vertex_barycentric[v] = r.bary[l];
      }
    }
    AtlasChart& c = atlas.charts[i];
    c.base_face = i;
    c.surface_area = r.surface_area;
    c.vertices = static_cast<int>(r.vertices.size());
    c.faces = offsets[i + 1] - offsets[i];
    c.flipped_triangles = r.flipped;
    c.mips_energy = r.mips;
    atlas.flipped_triangles += r.flipped;
    for (const std::string& w : r.warnings) atlas.warnings.push_back(w);
  }
  // Degenerate faces of T' (slivers of the path embedding), summed over the patches.
  {
    int faces = 0, vertices = 0, patches = 0;
    std::string first;
    for (int i = 0; i < np; ++i) {
      if (results[i].degenerate_faces == 0 && results[i].fallback_vertices == 0) continue;
      faces += results[i].degenerate_faces;
      vertices += results[i].fallback_vertices;
      if (++patches <= 5) first += (first.empty() ? "" : ", ") + std::to_string(i);
    }
    if (patches > 0)
      atlas.warnings.push_back(
          std::to_string(faces) + " degenerate faces (zero area or a zero-length edge) in " +
          std::to_string(patches) + " patches (" + first + (patches > 5 ? ", ..." : "") + "); " +
          std::to_string(vertices) +
          " interior vertices with a degenerate one-ring use uniform weights there");
  }
  for (int v = 0; v < nv; ++v)
    if (atlas.vertex_base_face[v] < 0)
      throw InputError("vertex " + std::to_string(v) +
                       " of the refined mesh lies in no face; remove isolated vertices first");
  atlas.seconds_patch_maps = seconds_since(start);

  // Charts (options.pack): the base triangle's shape, scaled so that its area is the patch's
  // surface area.
  if (options.pack) {
    const auto pack_start = Clock::now();
    progress("packing", 0.0);
    double total_area = 0.0;
    for (const PatchResult& r : results) total_area += r.surface_area;
    std::vector<std::array<Vec2, 3>> shapes(np);
    for (int i = 0; i < np; ++i) {
      const std::array<Vec2, 3>& t = results[i].layout;
      const double area = 0.5 * cross2(t[1] - t[0], t[2] - t[0]);
      double target = results[i].surface_area;
      if (!(target > 1e-12 * total_area)) {
        target = 1e-12 * total_area > 0 ? 1e-12 * total_area : 1.0;
        atlas.warnings.push_back("patch " + std::to_string(i) +
                                 " has zero surface area; its chart was given a tiny one");
      }
      const double s = std::sqrt(target / area);
      for (int k = 0; k < 3; ++k) shapes[i][k] = s * t[k];
    }
    const std::vector<std::array<Vec2, 3>> placed =
        pack_charts(shapes, options.chart_padding, atlas.warnings);
    for (int i = 0; i < np; ++i) atlas.charts[i].corners = placed[i];
    atlas.corner_uv.resize(nf);
    for (int f = 0; f < nf; ++f) {
      const std::array<Vec2, 3>& c = placed[paths.face_patch[f]];
      for (int k = 0; k < 3; ++k) {
        const Vec3& b = atlas.corner_barycentric[f][k];
        atlas.corner_uv[f][k] = b[0] * c[0] + b[1] * c[1] + b[2] * c[2];
      }
    }
    atlas.seconds_packing = seconds_since(pack_start);
    progress("packing", 1.0);
  }

  for (const std::string& w : paths.warnings) atlas.warnings.push_back(w);
  atlas.base = std::move(base);
  atlas.paths = std::move(paths);
  atlas.seconds_total = seconds_since(start);
  return atlas;
}

Atlas build_atlas(const SurfaceMesh& mesh, const BaseMesh& base, const AtlasOptions& options) {
  const auto start = Clock::now();
  Progress progress(options);
  if (base.vertices.empty() || base.faces.empty())
    throw InputError("the base mesh is empty; simplify the mesh or give a base mesh with faces");
  for (std::size_t i = 0; i < base.vertices.size(); ++i)
    if (base.vertices[i] < 0 || base.vertices[i] >= static_cast<int>(mesh.number_of_vertices()))
      throw InputError("base vertex " + std::to_string(i) + " names mesh vertex " +
                       std::to_string(base.vertices[i]) + ", but the mesh has " +
                       std::to_string(mesh.number_of_vertices()) + " vertices");
  progress("paths", 0.0);
  SurfacePaths paths = trace_surface_paths(mesh, base, options.paths);
  progress("paths", 1.0);
  const double seconds_paths = seconds_since(start);
  Atlas atlas = build_atlas_from_paths(base, std::move(paths), options);
  atlas.seconds_paths = seconds_paths;
  atlas.seconds_simplify = base.seconds;
  atlas.seconds_total = seconds_since(start);
  atlas.warnings.insert(atlas.warnings.begin(), atlas.base.warnings.begin(),
                        atlas.base.warnings.end());
  return atlas;
}

Atlas build_atlas(const SurfaceMesh& mesh, const AtlasOptions& options) {
  const auto start = Clock::now();
  if (options.progress) options.progress("simplify", 0.0);
  const BaseMesh base = simplify_to_base_mesh(mesh, options.base);
  const double seconds_simplify = seconds_since(start);
  if (options.progress) options.progress("simplify", 1.0);
  Atlas atlas = build_atlas(mesh, base, options);
  atlas.seconds_simplify = seconds_simplify;
  atlas.seconds_total = seconds_since(start);
  return atlas;
}

}  // namespace mercator
