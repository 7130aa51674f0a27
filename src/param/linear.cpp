// Linear parameterizations (thesis 1.2): the sparse system of eq. 1.5 / 1.15 assembled directly
// in CSC form from the CSR one-rings, fixed (boundary) columns moved to the right-hand side.
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>
#include <mercator/param/linear.hpp>

#include "core/parallel.hpp"
#include "core/stopwatch.hpp"

#include <CGAL/boost/graph/Euler_operations.h>

#include <array>
#include <chrono>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

namespace mercator {
namespace {

using Clock = std::chrono::steady_clock;

bool is_iterative(SolverKind k) {
  return k != SolverKind::direct;
}

// Starting guess of the iterative solvers (thesis 1.2.6): the orthogonal projection into the
// least-squares plane of the fixed vertices, mapped by the least-squares similarity (rotation,
// uniform scale, translation, possibly a reflection) that takes the fixed vertices' projections
// to their given positions.
Eigen::MatrixXd initial_guess(const FlatMesh& mesh, std::span<const int> fixed,
                              std::span<const Vec2> fixed_uv, const std::vector<int>& free_ids) {
  std::vector<Vec3> points(fixed.size());
  for (std::size_t i = 0; i < fixed.size(); ++i) points[i] = mesh.position(fixed[i]);
  const LeastSquaresPlane plane = fit_plane(points);
  using C = std::complex<double>;
  const std::size_t m = fixed.size();
  std::vector<C> s(m), t(m);
  C sc = 0, tc = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const Vec2 p = plane.project(points[i]);
    s[i] = C(p.x(), p.y());
    t[i] = C(fixed_uv[i].x(), fixed_uv[i].y());
    sc += s[i];
    tc += t[i];
  }
  sc /= static_cast<double>(m);
  tc /= static_cast<double>(m);
  // t ~ a s + b (direct) or t ~ a conj(s) + b (reflected); keep the better fit.
  auto fit = [&](bool reflect, C& a) {
    C num = 0;
    double den = 0, res = 0;
    for (std::size_t i = 0; i < m; ++i) {
      const C x = reflect ? std::conj(s[i] - sc) : s[i] - sc;
      num += std::conj(x) * (t[i] - tc);
      den += std::norm(x);
    }
    a = den > 0 ? num / den : C(1.0);
    for (std::size_t i = 0; i < m; ++i) {
      const C x = reflect ? std::conj(s[i] - sc) : s[i] - sc;
      res += std::norm(a * x - (t[i] - tc));
    }
    return res;
  };
  C a_direct, a_reflect;
  const double r_direct = fit(false, a_direct), r_reflect = fit(true, a_reflect);
  const bool reflect = r_reflect < r_direct;
  const C a = reflect ? a_reflect : a_direct;
  Eigen::MatrixXd x0(free_ids.size(), 2);
  for (std::size_t i = 0; i < free_ids.size(); ++i) {
    const Vec2 p = plane.project(mesh.position(free_ids[i]));
    C x = C(p.x(), p.y()) - sc;
    if (reflect) x = std::conj(x);
    const C y = a * x + tc;
    x0(static_cast<Eigen::Index>(i), 0) = y.real();
    x0(static_cast<Eigen::Index>(i), 1) = y.imag();
  }
  return x0;
}

}  // namespace

Parameterization solve_linear_map(const FlatMesh& mesh, const WeightRows& weights,
                                  std::span<const int> fixed, std::span<const Vec2> fixed_uv,
                                  const SolverOptions& solver, bool trace_error) {
  const int nv = mesh.num_vertices;
  if (weights.values.size() != mesh.adjacency.size())
    throw InputError("solve_linear_map: " + std::to_string(weights.values.size()) +
                     " weights for " + std::to_string(mesh.adjacency.size()) +
                     " directed edges; compute them on the same mesh");
  if (fixed.size() != fixed_uv.size())
    throw InputError("solve_linear_map: " + std::to_string(fixed.size()) + " fixed vertices but " +
                     std::to_string(fixed_uv.size()) + " positions");
  if (fixed.empty())
    throw InputError(
        "solve_linear_map: no fixed vertex; the system is singular without boundary conditions "
        "(thesis 1.2.5)");
  if ((solver.kind == SolverKind::cg || solver.kind == SolverKind::pcg) && !weights.symmetric)
    throw InputError("solver " + to_string(solver.kind) +
                     " needs symmetric weights (uniform, centripetal, chord, harmonic); use "
                     "bicgstab, bicg or direct for shape-preserving or mean-value weights");

  Parameterization result;
  const auto t_start = Clock::now();
  // free_index[v]: the unknown's index, or -1 for a fixed vertex; fixed_of[v]: index in fixed.
  std::vector<int> free_index(nv, 0), fixed_of(nv, -1);
  for (std::size_t i = 0; i < fixed.size(); ++i) {
    const int v = fixed[i];
    if (v < 0 || v >= nv)
      throw InputError("fixed vertex id " + std::to_string(v) + " is out of range");
    if (fixed_of[v] >= 0) throw InputError("vertex " + std::to_string(v) + " is fixed twice");
    if (!std::isfinite(fixed_uv[i].x()) || !std::isfinite(fixed_uv[i].y()))
      throw InputError("the position of fixed vertex " + std::to_string(v) + " is not finite");
    fixed_of[v] = static_cast<int>(i);
  }
  std::vector<int> free_ids;
  free_ids.reserve(nv - fixed.size());
  for (int v = 0; v < nv; ++v) {
    free_index[v] = fixed_of[v] >= 0 ? -1 : static_cast<int>(free_ids.size());
    if (fixed_of[v] < 0) free_ids.push_back(v);
  }
  const int n = static_cast<int>(free_ids.size());

  result.uv.assign(nv, Vec2::Zero());
  for (std::size_t i = 0; i < fixed.size(); ++i) result.uv[fixed[i]] = fixed_uv[i];
  if (n == 0) {
    result.stats.method = "none";
    result.stats.converged = true;
    result.seconds_total = seconds_since(t_start);
    return result;
  }

  const int* off = mesh.adjacency_offsets.data();
  const int* adj = mesh.adjacency.data();
  const double* val = weights.values.data();
  const bool symmetric = weights.symmetric;

  // Column c (free vertex w) holds row w (diagonal: the row sum of w, eq. 1.6) and rows v for the
  // free neighbours v of w with value -weight(v, w) taken from v's row; so the matrix is exactly
  // the row-defined one of eq. 1.4 / 1.14, symmetric when the weights are.
  std::vector<int> outer(n + 1, 0);
  for (int c = 0; c < n; ++c) {
    const int w = free_ids[c];
    int count = 1;
    for (int k = off[w]; k < off[w + 1]; ++k) count += free_index[adj[k]] >= 0;
    outer[c + 1] = count;
  }
  for (int c = 0; c < n; ++c) outer[c + 1] += outer[c];
  const int nnz = outer[n];

  SparseMatrix A(n, n);
  A.resizeNonZeros(nnz);
  std::copy(outer.begin(), outer.end(), A.outerIndexPtr());
  int* inner = A.innerIndexPtr();
  double* values = A.valuePtr();
  Eigen::MatrixXd rhs(n, 2);
  std::vector<std::uint8_t> bad_row(n, 0);

  core_detail::for_range(n, [&](const tbb::blocked_range<int>& range) {
    for (int c = range.begin(); c < range.end(); ++c) {
      const int w = free_ids[c];
      int pos = outer[c];
      double diag = 0.0, bu = 0.0, bv = 0.0;
      for (int k = off[w]; k < off[w + 1]; ++k) {
        const int u = adj[k];
        diag += val[k];
        if (const int fu = fixed_of[u]; fu >= 0) {  // eq. 1.4: fixed neighbours to the rhs
          bu += val[k] * fixed_uv[fu].x();
          bv += val[k] * fixed_uv[fu].y();
          continue;
        }
        // weight(u, w) from u's row; symmetric weights are equal in both rows (bit for bit,
        // see compute_weights), so w's own entry is used without searching u's row.
        double wuw = val[k];
        if (!symmetric) {
          wuw = 0.0;
          for (int l = off[u]; l < off[u + 1]; ++l)
            if (adj[l] == w) {
              wuw = val[l];
              break;
            }
        }
        inner[pos] = free_index[u];
        values[pos] = -wuw;
        ++pos;
      }
      inner[pos] = c;
      values[pos] = diag;
      ++pos;
      // insertion sort of the column by row index (a handful of entries)
      for (int i = outer[c] + 1; i < pos; ++i) {
        const int r = inner[i];
        const double x = values[i];
        int j = i - 1;
        while (j >= outer[c] && inner[j] > r) {
          inner[j + 1] = inner[j];
          values[j + 1] = values[j];
          --j;
        }
        inner[j + 1] = r;
        values[j + 1] = x;
      }
      rhs(c, 0) = bu;
      rhs(c, 1) = bv;
      if (!(diag != 0.0) || !std::isfinite(diag) || !std::isfinite(bu) || !std::isfinite(bv))
        bad_row[c] = 1;
    }
  });
  for (int c = 0; c < n; ++c)
    if (bad_row[c])
      throw InputError("vertex " + std::to_string(free_ids[c]) +
                       " is free but its weights sum to zero or are not finite; fix it or give "
                       "it positive weights");
  result.seconds_assembly = seconds_since(t_start);

  SolverOptions options = solver;
  options.symmetric = weights.symmetric;
  Eigen::MatrixXd reference;
  Eigen::MatrixXd x0;
  if (is_iterative(options.kind)) {
    x0 = initial_guess(mesh, fixed, fixed_uv, free_ids);
    if (trace_error) {
      SolverOptions direct;
      direct.kind = SolverKind::direct;
      direct.symmetric = weights.symmetric;
      reference = solve_linear(A, rhs, direct).x;
      options.reference = &reference;
      options.record_trace = true;
    }
  }
  const auto t_solver = Clock::now();
  LinearSolveResult solved = solve_linear(A, rhs, options, x0.size() ? &x0 : nullptr);
  result.seconds_solver = seconds_since(t_solver);
  if (solved.x.rows() != n || solved.x.cols() != 2)
    throw SolverError("the linear solver returned a solution of the wrong size");
  for (int c = 0; c < n; ++c) {
    const double x = solved.x(c, 0), y = solved.x(c, 1);
    if (!std::isfinite(x) || !std::isfinite(y))
      throw SolverError("the " + solved.stats.method + " solution is not finite at vertex " +
                        std::to_string(free_ids[c]) +
                        "; the mesh is degenerate there (try uniform weights or repair it)");
    result.uv[free_ids[c]] = Vec2(x, y);
  }
  result.stats = std::move(solved.stats);
  result.seconds_total = seconds_since(t_start);
  return result;
}

namespace {

// The longest boundary loop of a disc, found with one scan of the halfedges' face slots and the
// components with one breadth-first pass over the flat CSR rings (same neighbours as
// halfedges_around_target). Equivalent to is_disc + boundary_loops().front() without walking the
// halfedge structure three times. Returns false when the mesh is not a disc.
bool disc_boundary(const SurfaceMesh& mesh, const FlatMesh& flat, std::vector<int>& loop) {
  const int nv = flat.num_vertices;
  if (flat.num_faces == 0 || nv == 0) return false;
  // thesis sec. 1.1: chi = 2c - 2g - b; one component (so no isolated vertex), one loop, g = 0.
  if (nv - static_cast<long>(mesh.number_of_edges()) + flat.num_faces != 1) return false;
  std::vector<std::uint8_t> seen(nv, 0);
  std::vector<int> queue(nv);
  const int* off = flat.adjacency_offsets.data();
  const int* adj = flat.adjacency.data();
  int head = 0, tail = 0;
  queue[tail++] = 0;
  seen[0] = 1;
  while (head < tail) {
    const int v = queue[head++];
    for (int k = off[v]; k < off[v + 1]; ++k)
      if (!seen[adj[k]]) {
        seen[adj[k]] = 1;
        queue[tail++] = adj[k];
      }
  }
  if (tail != nv) return false;
  // Border halfedges: count them all and walk the first one's loop backwards (prev), the mesh on
  // the left, exactly as boundary_loops() does.
  std::size_t borders = 0;
  Halfedge first = mesh.null_halfedge();
  for (Halfedge h : mesh.halfedges())
    if (mesh.is_border(h)) {
      if (borders++ == 0) first = h;
    }
  if (borders == 0) return false;
  loop.clear();
  loop.reserve(borders);
  Halfedge h = first;
  do {
    loop.push_back(static_cast<int>(mesh.source(h).idx()));
    h = mesh.prev(h);
  } while (h != first && loop.size() <= borders);
  return loop.size() == borders && h == first;
}

[[noreturn]] void throw_not_disc(const SurfaceMesh& mesh) {
  const auto loops = boundary_loops(mesh);
  const int components = connected_components(mesh);
  std::string what = "it has " + std::to_string(loops.size()) + " boundary loop" +
                     (loops.size() == 1 ? "" : "s") + " and genus " + std::to_string(genus(mesh));
  if (components != 1) what += " in " + std::to_string(components) + " components";
  throw TopologyError("the mesh is not a disc: " + what +
                      "; use `mercator atlas` for closed or higher-genus meshes");
}

//! The flat arrays of a disc mesh and its boundary loop mapped by `options` (thesis 1.2.5).
struct MappedDisc {
  FlatMesh flat;
  BoundaryParameterization border;
};
MappedDisc map_disc_boundary(const SurfaceMesh& mesh, const LinearParamOptions& options) {
  MappedDisc d;
  try {
    d.flat = flatten(mesh);
  } catch (const InputError&) {
    if (!is_disc(mesh)) throw_not_disc(mesh);  // the topology error comes first
    throw;
  }
  std::vector<int> loop;
  if (!disc_boundary(mesh, d.flat, loop)) throw_not_disc(mesh);
  BoundaryOptions boundary;
  boundary.map = options.boundary;
  boundary.corner_rule = options.corner_rule;
  boundary.corners = options.corners;
  d.border = map_boundary(d.flat, loop, boundary);
  return d;
}

}  // namespace

Parameterization parameterize_linear(const SurfaceMesh& mesh, const LinearParamOptions& options) {
  const auto t_start = Clock::now();
  if ((options.solver.kind == SolverKind::cg || options.solver.kind == SolverKind::pcg) &&
      !is_symmetric(options.weights)) {
    if (!is_disc(mesh)) throw_not_disc(mesh);  // the topology error comes first
    throw InputError("solver " + to_string(options.solver.kind) + " needs symmetric weights; " +
                     to_string(options.weights) +
                     " weights give a non-symmetric system: use bicgstab, bicg or direct");
  }

  const MappedDisc disc = map_disc_boundary(mesh, options);
  const FlatMesh& flat = disc.flat;
  const BoundaryParameterization& border = disc.border;
  const std::vector<std::array<int, 2>> chords = straight_side_chords(flat, border);
  const double seconds_setup = seconds_since(t_start);

  const auto t_weights = Clock::now();
  WeightRows weights = compute_weights(flat, options.weights);
  const double seconds_weights = seconds_since(t_weights);

  Parameterization result = solve_linear_map(flat, weights, border.vertices, border.uv,
                                             options.solver, options.trace_error);
  result.seconds_weights = seconds_weights;
  result.seconds_setup = seconds_setup;
  result.seconds_assembly += seconds_weights;
  result.warnings.insert(result.warnings.begin(), weights.warnings.begin(), weights.warnings.end());
  if (!chords.empty())
    result.warnings.push_back(std::to_string(chords.size()) +
                              " edge(s) join two boundary vertices on one side of the " +
                              to_string(options.boundary) + " (first " +
                              std::to_string(chords[0][0]) + "-" + std::to_string(chords[0][1]) +
                              "): their triangles degenerate (thesis Cor. 1.3); split them first "
                              "(split_straight_side_chords) or choose other corners");
  for (int c : border.corners) result.corners.push_back(border.vertices[c]);
  result.seconds_total = seconds_since(t_start);
  return result;
}

ChordSplit split_straight_side_chords(SurfaceMesh& mesh, const LinearParamOptions& options) {
  ChordSplit out;
  if (options.boundary != BoundaryMap::square && options.boundary != BoundaryMap::rectangle)
    return out;
  const MappedDisc disc = map_disc_boundary(mesh, options);
  const FlatMesh& flat = disc.flat;
  const BoundaryParameterization& border = disc.border;
  for (int c : border.corners) out.corners.push_back(border.vertices[c]);
  for (const auto& [a, b] : straight_side_chords(flat, border)) {
    const Halfedge h = mesh.halfedge(Vertex(a), Vertex(b));
    const Point3 mid = CGAL::midpoint(mesh.point(Vertex(a)), mesh.point(Vertex(b)));
    // split_edge: hnew runs a -> m and is followed by h (m -> b); then each side's quad is cut
    // from m to its opposite vertex.
    const Halfedge hnew = CGAL::Euler::split_edge(h, mesh);
    mesh.point(mesh.target(hnew)) = mid;
    (void)CGAL::Euler::split_face(hnew, mesh.next(h), mesh);
    const Halfedge back = mesh.opposite(h);  // b -> m
    (void)CGAL::Euler::split_face(back, mesh.next(mesh.next(back)), mesh);
    ++out.split_edges;
  }
  return out;
}

}  // namespace mercator
