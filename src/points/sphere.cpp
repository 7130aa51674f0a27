// Spherical topology (thesis 2.2.3): each patch of the partition triangulated as a disc over its
// ordered path loop, the patches merged along the shared paths into one closed manifold.
#include "points/detail/sphere.hpp"
#include "core/parallel.hpp"
#include "core/stopwatch.hpp"
#include "points/detail/disc_patch.hpp"

#include <mercator/error.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <unordered_set>
#include <utility>

namespace mercator::points_detail {
namespace {

using Triangle = std::array<int, 3>;

std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b);
}

//! (undirected edge, face) for every corner, sorted by edge.
std::vector<std::pair<std::uint64_t, int>> edge_incidences(const std::vector<Triangle>& tris) {
  std::vector<std::pair<std::uint64_t, int>> inc;
  inc.reserve(3 * tris.size());
  for (int f = 0; f < int(tris.size()); ++f)
    for (int k = 0; k < 3; ++k) inc.emplace_back(edge_key(tris[f][k], tris[f][(k + 1) % 3]), f);
  std::sort(inc.begin(), inc.end());
  return inc;
}

//! The corner of t after a, cyclically (t must contain a).
int after(const Triangle& t, int a) {
  for (int k = 0; k < 3; ++k)
    if (t[k] == a) return t[(k + 1) % 3];
  return -1;
}

//! Two patches that both put an edge between points of their common path give that edge four
//! triangles. Flips it inside one patch (to the other diagonal of its two triangles there, if
//! that is no edge yet); returns the flips made.
int flip_shared_chords(std::vector<Triangle>& tris, const std::vector<int>& face_patch) {
  int flips = 0;
  for (int round = 0; round < 16; ++round) {
    const auto inc = edge_incidences(tris);
    std::unordered_set<std::uint64_t> edges;
    for (const auto& [key, f] : inc) edges.insert(key);
    std::vector<char> touched(tris.size(), 0);
    int round_flips = 0;
    bool bad = false;
    for (std::size_t i = 0; i < inc.size();) {
      std::size_t j = i;
      while (j < inc.size() && inc[j].first == inc[i].first) ++j;
      if (j - i > 2) {
        bad = true;
        const int x = int(inc[i].first >> 32), y = int(inc[i].first & 0xffffffffu);
        bool flipped = false;
        for (std::size_t a = i; a < j && !flipped; ++a)
          for (std::size_t b = i; b < j && !flipped; ++b) {
            const int f1 = inc[a].second, f2 = inc[b].second;
            if (f1 == f2 || face_patch[f1] != face_patch[f2] || touched[f1] || touched[f2])
              continue;
            if (after(tris[f1], x) != y || after(tris[f2], y) != x) continue;
            const int p = after(tris[f1], y), q = after(tris[f2], x);
            if (p == q || edges.count(edge_key(p, q))) continue;
            tris[f1] = {x, q, p};  // (x, y, p) + (y, x, q) -> (x, q, p) + (q, y, p)
            tris[f2] = {q, y, p};
            edges.insert(edge_key(p, q));
            touched[f1] = touched[f2] = 1;
            ++round_flips;
            flipped = true;
          }
      }
      i = j;
    }
    flips += round_flips;
    if (!bad || round_flips == 0) break;
  }
  return flips;
}

struct ManifoldCheck {
  int bad_edges = 0;     //!< not exactly two faces, or both in the same direction
  int bad_vertices = 0;  //!< faces around the point are not one closed fan
  int unused = 0;        //!< points in no triangle
};

ManifoldCheck check_closed_manifold(const std::vector<Triangle>& tris, int n) {
  ManifoldCheck check;
  const auto inc = edge_incidences(tris);
  for (std::size_t i = 0; i < inc.size();) {
    std::size_t j = i;
    while (j < inc.size() && inc[j].first == inc[i].first) ++j;
    const int a = int(inc[i].first >> 32), b = int(inc[i].first & 0xffffffffu);
    if (j - i != 2 || a == b || after(tris[inc[i].second], a) == after(tris[inc[i + 1].second], a))
      ++check.bad_edges;
    i = j;
  }
  std::vector<std::vector<std::pair<int, int>>> link(n);  // v -> (a, b) of each face (v, a, b)
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) link[t[k]].emplace_back(t[(k + 1) % 3], t[(k + 2) % 3]);
  for (int v = 0; v < n; ++v) {
    const auto& l = link[v];
    if (l.empty()) {
      ++check.unused;
      continue;
    }
    int u = l.front().first, steps = 0;
    do {
      const auto it = std::find_if(l.begin(), l.end(), [u](const auto& e) { return e.first == u; });
      if (it == l.end()) break;
      u = it->second;
      ++steps;
    } while (u != l.front().first && steps <= int(l.size()));
    if (u != l.front().first || steps != int(l.size())) ++check.bad_vertices;
  }
  return check;
}

double signed_volume(std::span<const Vec3> points, const std::vector<Triangle>& tris) {
  double volume = 0.0;
  for (const auto& t : tris) volume += points[t[0]].dot(points[t[1]].cross(points[t[2]]));
  return volume / 6.0;
}

std::vector<std::vector<int>> patch_members(const SpherePartition& part) {
  std::vector<std::vector<int>> members(part.boundaries.begin(), part.boundaries.end());
  for (int v = 0; v < int(part.patch_of.size()); ++v)
    if (part.patch_of[v] >= 0) members[part.patch_of[v]].push_back(v);
  return members;
}

}  // namespace

int non_manifold_edges(const std::vector<Triangle>& tris, int n) {
  // per smaller end, the larger ends of its edges (a counting sort); an edge in three or more
  // triangles is a run of three or more equal values in its sorted row
  auto proper = [](const Triangle& t) { return t[0] != t[1] && t[1] != t[2] && t[2] != t[0]; };
  std::vector<int> offsets(n + 1, 0);
  for (const Triangle& t : tris)
    if (proper(t))
      for (int k = 0; k < 3; ++k) ++offsets[std::min(t[k], t[(k + 1) % 3]) + 1];
  for (int v = 0; v < n; ++v) offsets[v + 1] += offsets[v];
  std::vector<int> ends(offsets[n]), fill(offsets.begin(), offsets.end() - 1);
  for (const Triangle& t : tris)
    if (proper(t))
      for (int k = 0; k < 3; ++k)
        ends[fill[std::min(t[k], t[(k + 1) % 3])]++] = std::max(t[k], t[(k + 1) % 3]);
  return core_detail::reduce_range(
      n, 0,
      [&](const tbb::blocked_range<int>& range, int count) {
        for (int v = range.begin(); v < range.end(); ++v) {
          int* row = ends.data() + offsets[v];
          int* const row_end = ends.data() + offsets[v + 1];
          std::sort(row, row_end);  // rows are disjoint: sorted in parallel
          for (int* run = row; run != row_end;) {
            int* const next = std::upper_bound(run, row_end, *run);
            count += next - run >= 3;
            run = next;
          }
        }
        return count;
      },
      std::plus<>());
}

SphereTriangulation triangulate_patches(std::span<const Vec3> points, const Neighbourhoods& graph,
                                        const std::vector<std::vector<int>>& members,
                                        const std::vector<std::vector<int>>& boundaries,
                                        Weights weights) {
  SphereTriangulation out;
  out.patches = int(members.size());
  auto clock = std::chrono::steady_clock::now();
  std::vector<PatchTriangulation> patches(members.size());
  const auto triangulate = [&](int f) {
    try {
      patches[f] = triangulate_disc_patch(points, graph, members[f], boundaries[f], weights);
    } catch (const Error& e) {  // e.g. shape-preserving rows on a noisy shell: chord is convex
      if (weights == Weights::chord) throw;
      patches[f] = triangulate_disc_patch(points, graph, members[f], boundaries[f], Weights::chord);
      out.warnings.push_back("patch " + std::to_string(f) + ": " + e.what() +
                             "; triangulated with chord weights instead");
    }
  };
  // one patch after the other: the direct solver is parallel inside, and its supernodal LU is
  // not safe to run on several threads at once (it crashed on sphere_20k)
  for (int f = 0; f < out.patches; ++f) triangulate(f);
  out.seconds.patches = seconds_since(clock);

  clock = std::chrono::steady_clock::now();
  std::vector<int> face_patch;
  for (int f = 0; f < out.patches; ++f) {
    out.triangles.insert(out.triangles.end(), patches[f].triangles.begin(),
                         patches[f].triangles.end());
    face_patch.resize(out.triangles.size(), f);
    for (const auto& w : patches[f].warnings)
      out.warnings.push_back("patch " + std::to_string(f) + ": " + w);
  }
  out.chord_flips = flip_shared_chords(out.triangles, face_patch);
  if (out.chord_flips > 0)
    out.warnings.push_back(std::to_string(out.chord_flips) +
                           " edges two patches shared across their common path were flipped");
  const ManifoldCheck check = check_closed_manifold(out.triangles, int(points.size()));
  if (check.bad_edges + check.bad_vertices + check.unused > 0)
    throw SolverError("sphere triangulation: the merged patches have " +
                      std::to_string(check.bad_edges) + " non-manifold edges, " +
                      std::to_string(check.bad_vertices) + " non-manifold points and " +
                      std::to_string(check.unused) +
                      " unused points; choose other base points or neighbourhoods");
  if (signed_volume(points, out.triangles) < 0.0) {
    out.flipped = true;
    for (auto& t : out.triangles) std::swap(t[1], t[2]);
  }
  out.seconds.merge = seconds_since(clock);
  return out;
}

SphereTriangulation triangulate_sphere(std::span<const Vec3> points, const Neighbourhoods& graph,
                                       const SphereOptions& options) {
  const SpherePartition part = partition_sphere(points, graph, options);
  SphereTriangulation out =
      triangulate_patches(points, graph, patch_members(part), part.boundaries, options.weights);
  out.base_ids = part.base_ids;
  out.band_rings = part.band_rings;
  out.moved_base = part.moved_base;
  out.warnings.insert(out.warnings.begin(), part.warnings.begin(), part.warnings.end());
  out.seconds.base = part.seconds.base;
  out.seconds.paths = part.seconds.paths;
  out.seconds.partition = part.seconds.partition;
  return out;
}

}  // namespace mercator::points_detail
