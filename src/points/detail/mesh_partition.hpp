// Internal: closed clouds of any genus (thesis 2.2.3 over a base of any genus): the partition of
// the points into disc patches taken from a closed manifold mesh of them (CGAL's advancing front),
// each patch then triangulated anew by the meshless parameterization (triangulate_patches).
#pragma once

#include <mercator/param/weights.hpp>
#include <mercator/points/neighbourhoods.hpp>

#include "points/detail/local_spacing.hpp"
#include "points/detail/sphere.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <utility>
#include <vector>

namespace mercator::points_detail {

//! What repaired_closed_surface changed to make a reconstruction one closed manifold.
struct SurfaceRepair {
  int dropped_components = 0;  //!< pieces other than the one of most faces, removed
  int dropped_faces = 0;       //!< their faces, the fans at non-manifold points, widened holes
  int filled_holes = 0;        //!< boundary loops filled with triangles on their own points
  int fill_triangles = 0;      //!< triangles the fills added
  int largest_hole = 0;        //!< points on the longest loop filled
  int cut_handles = 0;         //!< false handles cut (short non-separating cycles)
  [[nodiscard]] bool any() const {
    return dropped_faces > 0 || filled_holes > 0 || cut_handles > 0;
  }
};

//! A closed, connected, consistently oriented manifold over point ids (points in no triangle are
//! allowed: they are the ones the reconstruction dropped).
struct ClosedSurface {
  std::vector<std::array<int, 3>> triangles;
  int genus = 0;
  SurfaceRepair repair;  //!< what was changed to close it
};

//! Triangles over the points made one closed, oriented manifold: the fans of non-manifold edges'
//! and points' extra copies and every piece but the one of most faces removed, each boundary loop
//! of at most max(64, points / 10) points filled with triangles on its own points (CGAL's
//! triangulate_hole, no new point), a loop that cannot be filled widened by the faces at its
//! points and filled again (4 rounds); then false handles (short_handles up to
//! kFalseHandleRatio) cut: the faces at their points removed, the two holes of each filled, as
//! long as that lowers the genus and keeps it at least min_genus (4 rounds; a user's base mesh
//! of genus g asks for g); then, while the genus is above min_genus, the tubes across the
//! points' local planes (kAcrossPlaneCos), then those of unsupported triangles
//! (kUnsupportedEdgeRatio), each cut the same way once and followed by the short handles again
//! (the other order leaves elk genus 2 for 1). The points of what was
//! removed are in no triangle. The rules' lengths are in local spacings (local_frames over
//! `graph`, made once where the genus is above min_genus).
//! nullopt when no closed manifold piece is left.
[[nodiscard]] std::optional<ClosedSurface> repaired_closed_surface(
    std::span<const Vec3> points, const Neighbourhoods& graph,
    std::vector<std::array<int, 3>> triangles, int min_genus = 0);

//! A non-separating cycle of a closed surface: its points in order, its length (of the two
//! shortest-path tree paths and the closing edge: no shorter than the cycle, longer where the
//! paths share a prefix) and the local spacing (local_frames) at its first point.
struct ShortHandle {
  std::vector<int> cycle;
  double length = 0.0, spacing = 0.0;
};

//! A false handle's meridian is at most this many local spacings (at the cycle's first point)
//! long: tunnels thinner than the sampling, as advancing front makes across thin gaps. Shortest
//! non-separating cycles of the surfaces after the other cuts, in local spacings: false ones elk
//! from 1.16, oni 2.91; true handles elephant 4.30, eight 4.89, elk 5.69, kitten 9.38, knot1 9.99
//! (camel's false one at 4.4 is left to the tube rules). CGAL's advancing front breaks ties
//! between its candidates by heap address, so the same cloud's surface varies from run to run
//! (oni: 2833 or 2834 facets, the 2.91 handle in one of them): the rules must hold for either.
inline constexpr double kFalseHandleRatio = 3.5;

//! A triangle of the reconstruction with an edge longer than this many times the mean local
//! spacing of its two points (local_frames) is not supported by the cloud; a tube of them is
//! a false handle across a gap wider than the sampling (elk: genus 4 -> 2 when cut before the
//! plane rule, 2.0 the same, 3.0 genus 3; cow 20 and camel 26 such faces, no tube; elephant,
//! eight, knot1, kitten none).
inline constexpr double kUnsupportedEdgeRatio = 2.5;

//! A triangle whose normal is within acos(0.06) = 86.6 degrees of perpendicular to a corner's
//! local plane (local_frames: of it and its 10 nearest points) stands across the
//! cloud; a tube of them is a false handle between parts that come close. Sweep: camel genus
//! 1 -> 0, elephant 4 -> 3, elk 4 -> 1 with the unsupported tubes after it, all three right from
//! 0.05 to 0.08 (0.04: camel 1, elk 2; 0.1: elk 0); eight, knot1, kitten untouched.
inline constexpr double kAcrossPlaneCos = 0.06;

//! Short handles of a closed, oriented, connected manifold over point ids. Candidates: every
//! empty triangle (three surface edges that bound no face) of non-separating cycle, whatever its
//! length (a tube three points around is thinner than the sampling resolves), and for every
//! vertex v the shortest non-separating cycle through a point within max_ratio / 2 local
//! spacings of v, of length at most max_ratio times v's spacing[v] (Dijkstra in the
//! surface's edges; non-separating: its Z2 homology class, from a tree-cotree, is not 0). Taken
//! greedily, empty triangles first, then shortest relative to the local spacing: those whose
//! classes are independent of the ones taken and whose one-rings are apart.
[[nodiscard]] std::vector<ShortHandle> short_handles(
    std::span<const Vec3> points, std::span<const double> spacing,
    const std::vector<std::array<int, 3>>& triangles, double max_ratio);

//! CGAL's advancing front surface reconstruction of the points, oriented and made one closed
//! manifold by repaired_closed_surface (false handles cut down to min_genus); nullopt when it
//! cannot be.
[[nodiscard]] std::optional<ClosedSurface> advancing_front_surface(std::span<const Vec3> points,
                                                                   const Neighbourhoods& graph,
                                                                   int min_genus = 0);

struct SurfacePartitionOptions {
  //! The surface's vertices per region seed (at least one seed). knot1's 3200 vertices,
  //! Hausdorff to the knot (result to knot / knot to result, % of the diagonal): 50: 0.36 / 0.18,
  //! 100: 0.15 / 0.16, 200: 0.70 / 0.42, 500: 6.1 / 1.1 (large regions bend far from a plane).
  int points_per_patch = 100;
  std::uint64_t seed = 1;  //!< for the first region seed
  //! Non-empty: one region seed per point instead, the surface face of the nearest centroid (a
  //! base mesh's triangle centroids); points_per_patch and seed are then unused.
  std::vector<Vec3> seed_points{};
};

//! Disc patches of the points over a closed surface: face regions grown at once from
//! farthest-apart seed faces (breadth first in the dual graph), a face joining a region only
//! where that keeps the region a disc with one simple boundary loop (it shares one edge and its
//! third corner is new to the region, or two edges); faces no region can take seed new regions.
struct SurfacePartition {
  //! Per region: its boundary loop over point ids, the region on its left (the surface's
  //! orientation), and its points (loop first, then the interior ones and the dropped points
  //! whose nearest surface face it holds).
  std::vector<std::vector<int>> boundaries, members;
  std::vector<int> region_of_face;  //!< per surface triangle
  int seeded_regions = 0;           //!< regions grown from the farthest-point seeds
  //! (point, nearest surface vertex) per point in no surface triangle
  std::vector<std::pair<int, int>> dropped_links;
};

[[nodiscard]] SurfacePartition partition_surface(std::span<const Vec3> points,
                                                 const ClosedSurface& surface,
                                                 const SurfacePartitionOptions& options = {});

//! The partition of `surface`, every patch triangulated by the meshless parameterization over E
//! joined with the surface's edges (so that every patch point reaches its loop inside the patch)
//! and merged: a closed manifold of the surface's genus on every point. patches and base_ids
//! (empty) are filled as by triangulate_sphere.
//! \throw SolverError as triangulate_patches.
[[nodiscard]] SphereTriangulation triangulate_over_surface(
    std::span<const Vec3> points, const Neighbourhoods& graph, const ClosedSurface& surface,
    Weights weights, const SurfacePartitionOptions& options = {});

}  // namespace mercator::points_detail
