// The meshless parameterization of one disc-like patch (thesis 2.2.2): boundary map, the sparse
// system (1.15) over the (Delaunay) neighbourhoods, 2D Delaunay of the parameter points, lifted.
#include <mercator/error.hpp>
#include <mercator/param/boundary.hpp>
#include <mercator/param/linear.hpp>

#include "core/parallel.hpp"
#include "core/stopwatch.hpp"
#include "points/detail/delaunay_ring.hpp"
#include "points/detail/disc_patch.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <Eigen/Geometry>

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Spatial_sort_traits_adapter_2.h>
#include <CGAL/Spatial_sort_traits_adapter_3.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/hilbert_sort.h>
#include <CGAL/property_map.h>
#include <CGAL/spatial_sort.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <optional>
#include <string>
#include <unordered_set>

namespace mercator::points_detail {
namespace {

using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
using Fb0 = CGAL::Constrained_triangulation_face_base_2<Kernel>;
using Fb = CGAL::Triangulation_face_base_with_info_2<int, Kernel, Fb0>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Cdt =
    CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::No_constraint_intersection_tag>;
using Point2 = Kernel::Point_2;

// The patch as a flat mesh over local ids 0..n-1 (positions only; rows filled by the caller).
struct LocalPatch {
  std::vector<int> global;    // local -> global id
  std::vector<int> local_of;  // global -> local id, -1 outside the patch
  std::vector<std::uint8_t> fixed;
  FlatMesh mesh;
};

LocalPatch make_local(std::span<const Vec3> points, std::span<const int> patch,
                      std::span<const int> boundary) {
  LocalPatch p;
  const int n = static_cast<int>(patch.size());
  p.global.assign(patch.begin(), patch.end());
  p.local_of.assign(points.size(), -1);
  for (int i = 0; i < n; ++i) {
    const int g = patch[i];
    if (g < 0 || g >= static_cast<int>(points.size()))
      throw InputError("patch point id " + std::to_string(g) + " is out of range");
    if (p.local_of[g] >= 0)
      throw InputError("point " + std::to_string(g) + " appears twice in the patch");
    p.local_of[g] = i;
  }
  p.fixed.assign(n, 0);
  for (const int g : boundary) {
    if (g < 0 || g >= static_cast<int>(points.size()) || p.local_of[g] < 0)
      throw InputError("boundary point " + std::to_string(g) + " is not a point of the patch");
    if (p.fixed[p.local_of[g]])
      throw InputError("boundary point " + std::to_string(g) + " appears twice in the loop");
    p.fixed[p.local_of[g]] = 1;
  }
  if (boundary.size() < 3)
    throw InputError("a patch boundary needs at least 3 points, got " +
                     std::to_string(boundary.size()));
  p.mesh.num_vertices = n;
  p.mesh.positions.resize(3 * static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) p.mesh.positions[3 * i + c] = points[patch[i]][c];
  p.mesh.on_boundary.assign(n, 0);
  return p;
}

// The positions in `patch` in Hilbert order of their points. A cloud's order is often random
// (the lion-head samples are shuffled subsets); local ids in this order keep the per-point work
// (rings, weights, the matrix) on neighbouring points and their data in the cache.
std::vector<std::size_t> hilbert_order(std::span<const Vec3> points, std::span<const int> patch) {
  std::vector<Point3> pts(patch.size());
  for (std::size_t i = 0; i < patch.size(); ++i) {
    const int g = patch[i];
    if (g < 0 || g >= static_cast<int>(points.size()))
      throw InputError("patch point id " + std::to_string(g) + " is out of range");
    pts[i] = Point3(points[g].x(), points[g].y(), points[g].z());
  }
  std::vector<std::size_t> order(patch.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  using PointMap = CGAL::Pointer_property_map<Point3>::type;
  CGAL::hilbert_sort(
      order.begin(), order.end(),
      CGAL::Spatial_sort_traits_adapter_3<Kernel, PointMap>(CGAL::make_property_map(pts)),
      CGAL::Hilbert_sort_middle_policy());
  return order;
}

// The triangles by their smallest local id (a counting sort): in the local ids' Hilbert order,
// so that the mesh built from them has its faces and edges in space order too.
std::vector<std::array<int, 3>> by_smallest_corner(const std::vector<std::array<int, 3>>& faces,
                                                   int n) {
  std::vector<int> start(n + 1, 0);
  for (const auto& t : faces) ++start[std::min({t[0], t[1], t[2]}) + 1];
  for (int v = 0; v < n; ++v) start[v + 1] += start[v];
  std::vector<std::array<int, 3>> sorted(faces.size());
  for (const auto& t : faces) sorted[start[std::min({t[0], t[1], t[2]})]++] = t;
  return sorted;
}

// Rows of E restricted to the patch, as local ids (flat: one allocation, not one per point).
// Each row is written once, at its place among E's whole rows (the patch's id lookups are the
// cost: random accesses), then the rows are packed unless none lost an entry (a disc of the
// whole cloud).
Neighbourhoods restricted_rows(const Neighbourhoods& graph, const LocalPatch& p) {
  const int n = static_cast<int>(p.global.size());
  std::vector<int> whole(n + 1, 0);  // offsets of E's rows of the patch points, end to end
  for (int i = 0; i < n; ++i)
    whole[i + 1] = whole[i] + static_cast<int>(graph.of(p.global[i]).size());
  Neighbourhoods rows;
  rows.ids.resize(whole[n]);
  rows.offsets.assign(n + 1, 0);
  core_detail::for_range(n, [&](const tbb::blocked_range<int>& range) {
    for (int i = range.begin(); i < range.end(); ++i) {
      int k = whole[i];
      for (const int w : graph.of(p.global[i]))
        if (const int l = p.local_of[w]; l >= 0) rows.ids[k++] = l;
      rows.offsets[i + 1] = k - whole[i];
    }
  });
  for (int i = 0; i < n; ++i) rows.offsets[i + 1] += rows.offsets[i];
  if (rows.offsets[n] == whole[n]) return rows;
  std::vector<int> packed(rows.offsets[n]);
  core_detail::for_range(n, [&](const tbb::blocked_range<int>& range) {
    for (int i = range.begin(); i < range.end(); ++i)
      std::copy_n(rows.ids.begin() + whole[i], rows.offsets[i + 1] - rows.offsets[i],
                  packed.begin() + rows.offsets[i]);
  });
  rows.ids = std::move(packed);
  return rows;
}

// Makes the adjacency of `mesh` symmetric (solve_linear_map reads w(u, v) from u's row): each
// row u gets the v with u in row v but not v in row u appended, by increasing v, with weight 0.
void symmetric_adjacency(FlatMesh& mesh, std::vector<double>& values) {
  const int n = mesh.num_vertices;
  const std::vector<int>& offsets = mesh.adjacency_offsets;
  const std::vector<int>& ids = mesh.adjacency;
  auto has = [&](int u, int v) {
    return std::find(ids.begin() + offsets[u], ids.begin() + offsets[u + 1], v) !=
           ids.begin() + offsets[u + 1];
  };
  std::vector<std::uint8_t> missing(ids.size());  // entry (v, u) whose u lacks v in its row
  core_detail::for_range(n, [&](const tbb::blocked_range<int>& range) {
    for (int v = range.begin(); v < range.end(); ++v)
      for (int k = offsets[v]; k < offsets[v + 1]; ++k) missing[k] = !has(ids[k], v);
  });
  std::vector<int> extra(n, 0);
  for (std::size_t k = 0; k < ids.size(); ++k) extra[ids[k]] += missing[k];
  std::vector<int> new_offsets(n + 1, 0);
  for (int v = 0; v < n; ++v)
    new_offsets[v + 1] = new_offsets[v] + (offsets[v + 1] - offsets[v]) + extra[v];
  std::vector<int> new_ids(new_offsets[n]);
  std::vector<double> new_values(new_offsets[n], 0.0);
  std::vector<int> fill(n);
  core_detail::for_range(n, [&](const tbb::blocked_range<int>& range) {
    for (int v = range.begin(); v < range.end(); ++v) {
      std::copy(ids.begin() + offsets[v], ids.begin() + offsets[v + 1],
                new_ids.begin() + new_offsets[v]);
      std::copy(values.begin() + offsets[v], values.begin() + offsets[v + 1],
                new_values.begin() + new_offsets[v]);
      fill[v] = new_offsets[v] + (offsets[v + 1] - offsets[v]);
    }
  });
  for (int v = 0; v < n; ++v)
    for (int k = offsets[v]; k < offsets[v + 1]; ++k)
      if (missing[k]) new_ids[fill[ids[k]]++] = v;
  mesh.adjacency_offsets = std::move(new_offsets);
  mesh.adjacency = std::move(new_ids);
  values = std::move(new_values);
}

// Every patch point must reach the boundary in E inside the patch (else (1.15) is singular).
void check_reaches_boundary(const Neighbourhoods& rows, const LocalPatch& p) {
  std::vector<std::uint8_t> seen(p.fixed);
  std::vector<int> stack;
  for (std::size_t i = 0; i < seen.size(); ++i)
    if (seen[i]) stack.push_back(static_cast<int>(i));
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (const int w : rows.of(v))
      if (!seen[w]) {
        seen[w] = 1;
        stack.push_back(w);
      }
  }
  const auto lost = std::count(seen.begin(), seen.end(), 0);
  if (lost > 0) {
    const int first = static_cast<int>(std::find(seen.begin(), seen.end(), 0) - seen.begin());
    throw TopologyError(std::to_string(lost) + " patch points (e.g. point " +
                        std::to_string(p.global[first]) +
                        ") have no path in the connectivity graph to the patch boundary; use "
                        "larger neighbourhoods (larger k or radius)");
  }
}

// Weights over unordered neighbourhoods (uniform, centripetal, chord: eq. 1.7) or over the
// ordered Delaunay neighbourhoods (harmonic, shape-preserving, mean value; thesis 2.2.1). A free
// point whose Delaunay ring is open (v' on its local hull) takes normalized chord weights.
// The rows are returned on `mesh`, its adjacency made symmetric (solve_linear_map reads w(u, v)
// from u's row) by zero-weight entries.
WeightRows patch_weights(std::span<const Vec3> points, LocalPatch& p, const Neighbourhoods& rows,
                         Weights kind, std::vector<std::string>& warnings) {
  FlatMesh& mesh = p.mesh;
  if (is_symmetric(kind) && kind != Weights::harmonic) {
    mesh.adjacency_offsets = rows.offsets;
    mesh.adjacency = rows.ids;
    return compute_weights(mesh, kind);
  }
  const int n = mesh.num_vertices;
  // Ring v is a subset of row v of `rows`: written in place of that row, then compacted.
  std::vector<int> ring_ids(rows.ids.size()), ring_size(n);
  struct Scratch {
    std::vector<int> global_candidates, ring;
    RingScratch ring_scratch;
  };
  tbb::enumerable_thread_specific<Scratch> scratch;
  core_detail::for_range(  // each point's ring on its own (thesis 2.2.1)
      n,
      [&](const tbb::blocked_range<int>& range) {
        Scratch& s = scratch.local();
        for (int v = range.begin(); v < range.end(); ++v) {
          s.global_candidates.clear();
          for (const int w : rows.of(v)) s.global_candidates.push_back(p.global[w]);
          const bool open =
              delaunay_ring(points, p.global[v], s.global_candidates, s.ring, s.ring_scratch);
          ring_size[v] = static_cast<int>(s.ring.size());
          for (int k = 0; k < ring_size[v]; ++k)
            ring_ids[rows.offsets[v] + k] = p.local_of[s.ring[k]];
          mesh.on_boundary[v] = open ? 1 : 0;
        }
      },
      1024);
  mesh.adjacency_offsets.assign(n + 1, 0);
  mesh.adjacency.clear();
  for (int v = 0; v < n; ++v) {
    const auto first = ring_ids.begin() + rows.offsets[v];
    mesh.adjacency.insert(mesh.adjacency.end(), first, first + ring_size[v]);
    mesh.adjacency_offsets[v + 1] = static_cast<int>(mesh.adjacency.size());
  }
  int open_free = 0;
  for (int v = 0; v < n; ++v) open_free += mesh.on_boundary[v] && !p.fixed[v];
  WeightRows w = compute_weights(mesh, kind);
  for (int v = 0; v < n; ++v) {  // open rings of free points: normalized chord weights
    if (p.fixed[v] || !mesh.on_boundary[v]) continue;
    double sum = 0.0;
    const Vec3 pv = mesh.position(v);
    for (int k = mesh.adjacency_offsets[v]; k < mesh.adjacency_offsets[v + 1]; ++k)
      sum += w.values[k] = 1.0 / std::max((mesh.position(mesh.adjacency[k]) - pv).norm(), 1e-300);
    for (int k = mesh.adjacency_offsets[v]; k < mesh.adjacency_offsets[v + 1]; ++k)
      w.values[k] /= sum;
  }
  if (open_free > 0)
    warnings.push_back(std::to_string(open_free) +
                       " interior points lie on the hull of their local Delaunay triangulation "
                       "and use chord-length weights");
  symmetric_adjacency(mesh, w.values);
  w.symmetric = false;
  return w;
}

// Coinciding parameter points (thesis 2.2.2: seen with uniform weights): each later duplicate is
// moved by 1e-9 of the parameter domain towards the mean of its neighbours' parameter points.
int separate_coinciding(std::vector<Vec2>& uv, const FlatMesh& mesh,
                        const std::vector<std::uint8_t>& fixed) {
  const int n = static_cast<int>(uv.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  auto less = [&](int a, int b) {
    return uv[a].x() < uv[b].x() || (uv[a].x() == uv[b].x() && uv[a].y() < uv[b].y());
  };
  std::sort(order.begin(), order.end(), less);
  int moved = 0;
  for (int i = 1; i < n; ++i) {
    const int a = order[i - 1], b = order[i];
    if (uv[a] != uv[b]) continue;
    const int v = fixed[b] ? a : b;
    Vec2 mean = Vec2::Zero();
    int count = 0;
    for (int k = mesh.adjacency_offsets[v]; k < mesh.adjacency_offsets[v + 1]; ++k)
      if (uv[mesh.adjacency[k]] != uv[v]) {
        mean += uv[mesh.adjacency[k]];
        ++count;
      }
    const Vec2 direction = count > 0 ? Vec2(mean / count - uv[v]) : Vec2(1.0, 0.0);
    uv[v] += 1e-9 * direction.normalized();
    ++moved;
  }
  return moved;
}

// Constrained Delaunay triangulation of the parameter points with the boundary loop as
// constraints; the faces inside the loop, counter-clockwise, as local ids.
std::vector<std::array<int, 3>> delaunay_inside(const std::vector<Vec2>& uv,
                                                std::span<const int> loop_local,
                                                std::vector<int>& unused) {
  const int n = static_cast<int>(uv.size());
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::vector<Point2> pts(n);
  for (int i = 0; i < n; ++i) pts[i] = Point2(uv[i].x(), uv[i].y());
  using PointMap = CGAL::Pointer_property_map<Point2>::type;
  CGAL::spatial_sort(
      order.begin(), order.end(),
      CGAL::Spatial_sort_traits_adapter_2<Kernel, PointMap>(CGAL::make_property_map(pts)));
  Cdt cdt;
  std::vector<Cdt::Vertex_handle> handle(n);
  Cdt::Face_handle hint;
  for (const std::size_t i : order) {
    handle[i] = cdt.insert(pts[i], hint);
    hint = handle[i]->face();
  }
  for (int i = 0; i < n; ++i) handle[i]->info() = i;  // a coinciding point keeps the last id
  const int m = static_cast<int>(loop_local.size());
  for (int i = 0; i < m; ++i)
    cdt.insert_constraint(handle[loop_local[i]], handle[loop_local[(i + 1) % m]]);
  // Inside = reached from an infinite face by crossing an odd number of constraints.
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info() = -1;
  std::vector<Cdt::Face_handle> stack{cdt.infinite_face()};
  cdt.infinite_face()->info() = 0;
  std::vector<Cdt::Face_handle> next;
  int depth = 0;
  while (!stack.empty()) {
    while (!stack.empty()) {
      const auto f = stack.back();
      stack.pop_back();
      for (int e = 0; e < 3; ++e) {
        const auto g = f->neighbor(e);
        if (g->info() >= 0) continue;
        if (cdt.is_constrained({f, e})) {
          next.push_back(g);
        } else {
          g->info() = depth;
          stack.push_back(g);
        }
      }
    }
    ++depth;
    for (const auto& g : next)
      if (g->info() < 0) {
        g->info() = depth;
        stack.push_back(g);
      }
    next.clear();
  }
  std::vector<std::array<int, 3>> faces;
  std::vector<std::uint8_t> used(n, 0);
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (f->info() % 2 != 1) continue;
    const std::array<int, 3> t{f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()};
    for (const int v : t) used[v] = 1;
    faces.push_back(t);
  }
  unused.clear();
  for (int v = 0; v < n; ++v)
    if (!used[v]) unused.push_back(v);
  return faces;
}

// Two triangles sharing an edge fold when their normals are more than 120 degrees apart.
bool has_fold(std::span<const Vec3> points, const std::vector<std::array<int, 3>>& faces) {
  std::vector<std::pair<std::uint64_t, Vec3>> sides;  // (directed edge a -> b, face normal)
  sides.reserve(3 * faces.size());
  for (const auto& t : faces) {
    const Vec3 n = (points[t[1]] - points[t[0]]).cross(points[t[2]] - points[t[0]]).normalized();
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      sides.emplace_back((std::uint64_t(std::min(a, b)) << 32) | std::uint32_t(std::max(a, b)), n);
    }
  }
  std::sort(sides.begin(), sides.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });
  for (std::size_t i = 0; i + 1 < sides.size(); ++i)
    if (sides[i].first == sides[i + 1].first && sides[i].second.dot(sides[i + 1].second) < -0.5)
      return true;
  return false;
}

// The system (1.15) solved with `solver`; an iterative solve that fails (AMG's coarsening
// stalls, or it does not converge) is redone with the direct factorization.
Parameterization solve_patch(const FlatMesh& mesh, const WeightRows& weights,
                             const BoundaryParameterization& border, const SolverOptions& solver) {
  if (solver.kind == SolverKind::direct)
    return solve_linear_map(mesh, weights, border.vertices, border.uv, solver);
  std::string why = "did not converge";
  try {
    Parameterization map = solve_linear_map(mesh, weights, border.vertices, border.uv, solver);
    if (map.stats.converged) return map;
  } catch (const SolverError& e) {
    why = e.what();
  }
  Parameterization map = solve_linear_map(mesh, weights, border.vertices, border.uv, {});
  map.warnings.push_back("the " + to_string(solver.kind) + " solve of a patch of " +
                         std::to_string(mesh.num_vertices) + " points " + why +
                         "; solved it directly");
  return map;
}

}  // namespace

SolverOptions patch_solver(int free_points) {
  SolverOptions solver;
  if (free_points >= kIterativeFrom) {
    solver.kind = SolverKind::amg;
    solver.tolerance = 1e-6;
  }
  return solver;
}

PatchTriangulation triangulate_disc_patch(std::span<const Vec3> points, const Neighbourhoods& graph,
                                          std::span<const int> patch, std::span<const int> boundary,
                                          Weights weights) {
  return triangulate_disc_patch(points, graph, patch, boundary, weights, BoundaryOptions{});
}

PatchTriangulation triangulate_disc_patch(std::span<const Vec3> points, const Neighbourhoods& graph,
                                          std::span<const int> patch, std::span<const int> boundary,
                                          Weights weights, const BoundaryOptions& boundary_map) {
  const auto interior = static_cast<int>(patch.size()) - static_cast<int>(boundary.size());
  return triangulate_disc_patch(points, graph, patch, boundary, weights, boundary_map,
                                patch_solver(interior));
}

PatchTriangulation triangulate_disc_patch(std::span<const Vec3> points, const Neighbourhoods& graph,
                                          std::span<const int> patch, std::span<const int> boundary,
                                          Weights weights, const BoundaryOptions& boundary_map,
                                          const SolverOptions& solver) {
  if (graph.size() != static_cast<int>(points.size()))
    throw InputError("triangulate_disc_patch: the graph has " + std::to_string(graph.size()) +
                     " points, the cloud " + std::to_string(points.size()));
  const auto t_start = std::chrono::steady_clock::now();
  PatchTriangulation result;
  const std::vector<std::size_t> order =
      hilbert_order(points, patch);  // local id -> position in patch
  std::vector<int> spatial(patch.size());
  for (std::size_t i = 0; i < order.size(); ++i) spatial[i] = patch[order[i]];
  LocalPatch p = make_local(points, spatial, boundary);
  const auto rows = restricted_rows(graph, p);
  check_reaches_boundary(rows, p);

  std::vector<int> loop(boundary.size());
  for (std::size_t i = 0; i < boundary.size(); ++i) loop[i] = p.local_of[boundary[i]];
  BoundaryOptions bopt = boundary_map;
  if (bopt.map == BoundaryMap::square || bopt.map == BoundaryMap::rectangle)
    bopt.corner_rule = CornerRule::distance;  // no faces: corners by arc length
  std::vector<int> corners_local;
  for (const int c : bopt.corners) {
    if (c < 0 || c >= static_cast<int>(points.size()) || p.local_of[c] < 0)
      throw InputError("corner " + std::to_string(c) + " is not a point of the patch");
    corners_local.push_back(p.local_of[c]);
  }
  bopt.corners = corners_local;
  const BoundaryParameterization border = map_boundary(p.mesh, loop, bopt);

  const WeightRows rows_w = patch_weights(points, p, rows, weights, result.warnings);
  for (const auto& w : rows_w.warnings) result.warnings.push_back(w);
  Parameterization map = solve_patch(p.mesh, rows_w, border, solver);
  for (const auto& w : map.warnings) result.warnings.push_back(w);
  std::vector<Vec2>& uv = map.uv;  // by local id
  if (const int moved = separate_coinciding(uv, p.mesh, p.fixed); moved > 0)
    result.warnings.push_back(std::to_string(moved) +
                              " coinciding parameter points were moved apart by 1e-9");

  result.seconds_parameterize = seconds_since(t_start);
  const auto t_delaunay = std::chrono::steady_clock::now();
  // A point left out of the constrained triangulation (outside the loop, or on another point):
  // moved to the mean of its neighbours' parameter points, 1e-3 of the way to the domain's
  // centre, at most three times; then reported.
  Vec2 centre = Vec2::Zero();
  for (const Vec2& q : border.uv) centre += q / static_cast<double>(border.uv.size());
  std::vector<int> unused;
  auto faces = delaunay_inside(uv, border.vertices, unused);
  int repaired = 0;
  for (int attempt = 0; attempt < 3 && !unused.empty(); ++attempt) {
    for (const int v : unused) {
      Vec2 mean = Vec2::Zero();
      for (const int w : rows.of(v)) mean += uv[w] / static_cast<double>(rows.of(v).size());
      uv[v] = (1.0 - 1e-3) * mean + 1e-3 * centre;
    }
    repaired += static_cast<int>(unused.size());
    faces = delaunay_inside(uv, border.vertices, unused);
  }
  if (!unused.empty())
    throw TopologyError(std::to_string(unused.size()) + " parameter points (e.g. point " +
                        std::to_string(p.global[unused[0]]) +
                        ") fall outside the mapped boundary; use convex weights (chord, "
                        "shape-preserving) and a convex boundary map (circle, square)");
  if (repaired > 0)
    result.warnings.push_back(std::to_string(repaired) +
                              " parameter points outside the boundary or on another point were "
                              "moved to their neighbours' mean");
  result.triangles.reserve(faces.size());
  for (const auto& t : by_smallest_corner(faces, static_cast<int>(uv.size())))
    result.triangles.push_back({p.global[t[0]], p.global[t[1]], p.global[t[2]]});
  result.uv.resize(uv.size());
  for (std::size_t i = 0; i < uv.size(); ++i) result.uv[order[i]] = uv[i];
  result.seconds_delaunay = seconds_since(t_delaunay);
  return result;
}

}  // namespace mercator::points_detail

namespace mercator::points_detail {

namespace {

double cross2(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

std::uint64_t edge_key(int a, int b) {
  return (std::uint64_t(std::min(a, b)) << 32) | std::uint32_t(std::max(a, b));
}

// A loop point b between a and c where the loop turns clockwise (b inside the boundary by more
// than a tenth of |ac|: an interior point near the boundary taken for a boundary point) gets the
// triangle (a, c, b) when [a, c] is an edge of E and not yet of the triangulation; b leaves the
// loop.
void fill_notches(const Neighbourhoods& graph, HeightFieldTriangulation& t) {
  std::unordered_set<std::uint64_t> edges;
  for (const auto& f : t.triangles)
    for (int k = 0; k < 3; ++k) edges.insert(edge_key(f[k], f[(k + 1) % 3]));
  std::vector<int> loop;
  const int m = static_cast<int>(t.loop.size());
  for (int i = 0; i < m; ++i) {
    const int a = loop.empty() ? t.loop[(i + m - 1) % m] : loop.back(), b = t.loop[i],
              c = t.loop[(i + 1) % m];
    const auto row = graph.of(a);
    if (i > 0 && i + 1 < m && loop.size() + (m - i) > 3 &&
        cross2(t.uv[a], t.uv[b], t.uv[c]) < -0.1 * (t.uv[c] - t.uv[a]).squaredNorm() &&
        std::binary_search(row.begin(), row.end(), c) && !edges.count(edge_key(a, c))) {
      t.triangles.push_back({a, c, b});
      edges.insert(edge_key(a, c));
      continue;
    }
    loop.push_back(b);
  }
  t.loop = std::move(loop);
}

}  // namespace

std::optional<HeightFieldTriangulation> triangulate_height_field(std::span<const Vec3> points,
                                                                 const Neighbourhoods& graph,
                                                                 std::span<const int> loop) {
  const int n = static_cast<int>(points.size()), m = static_cast<int>(loop.size());
  if (m < 3) return std::nullopt;
  Vec3 area = Vec3::Zero();  // twice the vector area of the loop: the normal of its plane
  for (int i = 0; i < m; ++i) area += points[loop[i]].cross(points[loop[(i + 1) % m]]);
  if (!(area.norm() > 0.0)) return std::nullopt;
  const Vec3 normal = area.normalized(), u = normal.unitOrthogonal(), v = normal.cross(u);
  HeightFieldTriangulation out;
  out.uv.resize(n);
  for (int i = 0; i < n; ++i) out.uv[i] = Vec2(points[i].dot(u), points[i].dot(v));
  // the loop by angle around its centroid (a star-shaped boundary), each step an edge of E
  Vec2 centre = Vec2::Zero();
  for (const int b : loop) centre += out.uv[b] / static_cast<double>(m);
  std::vector<std::pair<double, int>> by_angle;
  for (const int b : loop) {
    const Vec2 d = out.uv[b] - centre;
    by_angle.emplace_back(std::atan2(d.y(), d.x()), b);
  }
  std::sort(by_angle.begin(), by_angle.end());
  for (int i = 0; i < m; ++i) {
    const int a = by_angle[i].second, b = by_angle[(i + 1) % m].second;
    const auto row = graph.of(a);
    if (by_angle[i].first == by_angle[(i + 1) % m].first ||
        !std::binary_search(row.begin(), row.end(), b))
      return std::nullopt;
    out.loop.push_back(a);
  }
  std::vector<int> unused;
  try {
    out.triangles = delaunay_inside(out.uv, out.loop, unused);
  } catch (const std::exception&) {  // CGAL: the loop intersects itself
    return std::nullopt;
  }
  if (!unused.empty()) return std::nullopt;
  fill_notches(graph, out);
  if (has_fold(points, out.triangles)) return std::nullopt;
  return out;
}

}  // namespace mercator::points_detail
