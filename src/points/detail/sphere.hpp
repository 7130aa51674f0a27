// Internal: spherical topology by partition into disc patches over a base mesh (thesis 2.2.3).
#pragma once

#include <mercator/param/weights.hpp>
#include <mercator/points/neighbourhoods.hpp>

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace mercator::points_detail {

struct SphereOptions {
  //! Base vertices as point ids: four for a tetrahedron, or the vertices of `base_triangles`;
  //! empty: chosen automatically (farthest points in E, seeded).
  std::vector<int> base_ids;
  //! A base mesh over point ids (closed, any genus the implementation supports); empty: the
  //! tetrahedron on base_ids. Supported: closed, consistently oriented, manifold, genus 0 (paths
  //! in E keep no base edge order around a vertex of higher genus; mesh_partition.hpp cuts such
  //! clouds over their surface instead).
  std::vector<std::array<int, 3>> base_triangles;
  Weights weights = Weights::shape_preserving;
  std::uint64_t seed = 1;
  //! Fig. 2.14: a base vertex with three paths whose first segments coincide moves to the point
  //! where they diverge.
  bool move_coincident_base_vertices = true;
  //! Fig. 2.9: the paths are grown by up to this many rings of E until E' falls apart into one
  //! component per base triangle.
  int max_band_rings = 4;
};

//! Seconds per stage of triangulate_sphere.
struct SphereStageSeconds {
  double base = 0.0;       //!< base vertices (farthest points) and the Fig. 2.14 moves
  double paths = 0.0;      //!< Dijkstra paths for the base edges
  double partition = 0.0;  //!< growing the paths, components of E', regrowing
  double patches = 0.0;    //!< triangulate_disc_patch of every patch
  double merge = 0.0;      //!< merging along the paths, repairs, checks, orientation
};

struct SphereTriangulation {
  std::vector<std::array<int, 3>> triangles;  //!< closed, consistently oriented, every point used
  std::vector<int> base_ids;                  //!< the base vertices used
  int patches = 0;
  std::vector<std::string> warnings;
  int band_rings = 0;    //!< rings the paths were grown by (Fig. 2.9)
  int moved_base = 0;    //!< base vertices moved to where their paths diverge (Fig. 2.14)
  int chord_flips = 0;   //!< edges two patches both had between points of their common path,
                         //!< flipped inside one patch
  bool flipped = false;  //!< the patches' orientation was reversed to face outwards
  SphereStageSeconds seconds;
};

//! Paths between base vertices by Dijkstra in E, the partition by growing the paths and
//! regrowing (Fig. 2.9, 2.10, 2.14), each patch by triangulate_disc_patch, merged along the paths.
//! The result faces outwards (positive enclosed volume).
//! \throw InputError for a graph of other size than the points, bad base ids, a disconnected E,
//!        a base mesh that is not a closed, connected, consistently oriented manifold of genus 0
//!        (a genus >= 1 cloud is partitioned over its surface: mesh_partition.hpp);
//!        SolverError when no valid paths or partition were found (the message names the fix).
[[nodiscard]] SphereTriangulation triangulate_sphere(std::span<const Vec3> points,
                                                     const Neighbourhoods& graph,
                                                     const SphereOptions& options);

//! Each patch (its points `members[f]`, its ordered boundary loop `boundaries[f]` with the patch
//! on its left) by triangulate_disc_patch (chord weights where `weights` fail), merged along the
//! shared loops (chords two patches both drew are flipped in one), checked to be one closed
//! manifold using every point and turned to face outwards. Any partition into disc patches
//! meeting along shared ordered paths works: the base-mesh one (2.2.3) or a surface's
//! (mesh_partition.hpp). Fills triangles, patches, warnings, chord_flips, flipped and the
//! patches / merge seconds.
//! \throw SolverError when the merge is no closed manifold (names the counts).
[[nodiscard]] SphereTriangulation triangulate_patches(
    std::span<const Vec3> points, const Neighbourhoods& graph,
    const std::vector<std::vector<int>>& members, const std::vector<std::vector<int>>& boundaries,
    Weights weights);

// ------------------------------------------------------------------ the steps, for tests

//! The partition of the points into one patch per base triangle (thesis 2.2.3, Fig. 2.7-2.10).
struct SpherePartition {
  std::vector<int> base_ids;                       //!< base vertices (point ids) after Fig. 2.14
  std::vector<std::array<int, 3>> base_triangles;  //!< over point ids, oriented
  std::vector<std::array<int, 2>> base_edges;      //!< point ids, first < second
  //! paths[e]: point ids from base_edges[e][0] to base_edges[e][1], consecutive ones adjacent in
  //! E; no two paths share a point other than a common end.
  std::vector<std::vector<int>> paths;
  //! Per point: the base triangle whose interior V_I^i holds it, -1 for a point on a path.
  std::vector<int> patch_of;
  //! Per base triangle (a, b, c): the closed loop path(a->b), path(b->c), path(c->a), each
  //! without its last point.
  std::vector<std::vector<int>> boundaries;
  int band_rings = 0;
  int moved_base = 0;
  SphereStageSeconds seconds;  //!< base, paths, partition
  std::vector<std::string> warnings;
};

//! The edges in three or more of the triangles (over point ids 0..point_count-1): a
//! triangulation's non-manifold edges, counted on the face list (a SurfaceMesh cannot hold one).
//! Faces with a repeated corner are left out. O(F), parallel over the points.
[[nodiscard]] int non_manifold_edges(const std::vector<std::array<int, 3>>& triangles,
                                     int point_count);

//! The genus of a base mesh over point ids.
//! \throw InputError unless it is a closed, consistently oriented, connected manifold over ids
//!        0..point_count-1 (the message names the edge, vertex or component count).
[[nodiscard]] int base_mesh_genus(const std::vector<std::array<int, 3>>& triangles,
                                  int point_count);

//! `count` base vertices by farthest-point sampling with graph distances (Dijkstra, Euclidean
//! edge lengths) in E, from a start point drawn with `seed`.
//! \throw InputError if E is disconnected or has fewer than `count` points.
[[nodiscard]] std::vector<int> farthest_point_base(std::span<const Vec3> points,
                                                   const Neighbourhoods& graph, int count,
                                                   std::uint64_t seed);

//! Base mesh, paths and partition: the first three stages of triangulate_sphere.
//! \throw as triangulate_sphere.
[[nodiscard]] SpherePartition partition_sphere(std::span<const Vec3> points,
                                               const Neighbourhoods& graph,
                                               const SphereOptions& options);

}  // namespace mercator::points_detail
