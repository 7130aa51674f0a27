//! \file atlas.hpp
//! Parameterizing triangulations of arbitrary topology over a base mesh, and the texture atlas
//! built from it (thesis section 1.4; the same partition idea as 2.2.3).
//!
//! Three steps, each a capability of its own:
//!  1. simplify_to_base_mesh: half-edge collapses down to a base mesh T0 with V0 a subset of V,
//!     same genus and boundary loops;
//!  2. trace_surface_paths: every base edge becomes a shortest path on the surface, embedded into
//!     a refinement T' of the mesh by edge and 1-to-3 face splits (Fig. 1.38, 1.39), so that the
//!     paths cut T' into one disc-like surface triangle (patch) per base face;
//!  3. build_atlas: chord-length parameterization of the paths over the base edges, the
//!     shape-preserving map of each patch's interior over its base triangle (Cor. 1.3), and the
//!     charts packed into the unit square.
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace mercator {

// ---------------------------------------------------------------------------------------------
// 1. Base mesh

struct BaseMeshOptions {
  int target_faces = 100;  //!< stop when the base mesh has at most this many faces
  std::uint64_t seed = 1;  //!< ties in the collapse order are broken by this seed
};

//! A base mesh T0 whose vertices are vertices of the input mesh.
struct BaseMesh {
  //! vertices[i] = the input-mesh vertex (index into the input's vertices) that is base vertex i.
  std::vector<int> vertices;
  //! Faces as indices into `vertices`, oriented like the input mesh.
  std::vector<std::array<int, 3>> faces;
  //! Per input vertex: the base vertex (index into `vertices`) it was collapsed into, -1 when
  //! not known (a user-given base). trace_surface_paths uses it to keep each path in the
  //! corridor of its base edge.
  std::vector<int> region;
  int genus = 0;
  int boundary_loops = 0;
  int collapses = 0;           //!< half-edge collapses performed
  int rejected_collapses = 0;  //!< candidates refused (link condition, boundary rule, flips)
  double seconds = 0.0;
  std::vector<std::string> warnings;
};

//! Simplifies a manifold mesh by half-edge collapses only (so V0 is a subset of V), never changing
//! the topology (link condition, boundary rules: a boundary vertex collapses only along its
//! boundary, loops keep at least three vertices) and never folding a face over (normal flips);
//! the collapse order keeps a reasonable shape (small quadric error, well-shaped triangles).
//! \throw TopologyError for a non-manifold or multi-component mesh (message says what to do);
//!        InputError if target_faces is smaller than the topology allows, or non-finite input.
[[nodiscard]] BaseMesh simplify_to_base_mesh(const SurfaceMesh& mesh,
                                             const BaseMeshOptions& options = {});

//! A user-given base mesh: each vertex of `base` must coincide (within 1e-9 of the bounding-box
//! diagonal) with a vertex of `mesh`; the base must be manifold with the mesh's genus and
//! boundary loops.
//! \throw InputError naming the first base vertex that is no mesh vertex; TopologyError when the
//!        topology differs (message gives both).
[[nodiscard]] BaseMesh base_mesh_from_mesh(const SurfaceMesh& mesh, const SurfaceMesh& base);

// ---------------------------------------------------------------------------------------------
// 2. Surface paths

struct SurfacePathsOptions {
  std::uint64_t seed = 1;  //!< order of equally long paths
  //! Straighten each edge path towards the geodesic (shortest path across faces) before it is
  //! embedded; false keeps Dijkstra's paths along mesh edges.
  bool straighten = true;
};

//! The refined mesh T' and the surface edges on it.
struct SurfacePaths {
  //! T': the input mesh refined by edge and face splits. Its first n vertices are the input's
  //! n vertices, in order and unmoved; new vertices lie on input edges or faces.
  SurfaceMesh refined;
  //! base_edges[e] = {a, b}, base vertex indices with a < b, every edge of the base mesh once.
  std::vector<std::array<int, 2>> base_edges;
  //! paths[e] = the vertices of T' (indices) from base vertex a to base vertex b of base_edges[e];
  //! consecutive vertices are joined by an edge of T'.
  std::vector<std::vector<int>> paths;
  //! Per face of T': the base face (index into BaseMesh::faces) whose patch contains it.
  std::vector<int> face_patch;
  int edge_splits = 0;  //!< refinements (Fig. 1.38 a, 1.39)
  int face_splits = 0;  //!< 1-to-3 splits (Fig. 1.38 b)
  int reroutes = 0;     //!< paths traced again because they crossed, touched or left the
                        //!< cyclic order of the base edges at a base vertex
  double seconds = 0.0;
  std::vector<std::string> warnings;
};

//! Traces every base edge as a shortest path on the surface between its two base vertices and
//! embeds the paths into a refinement of the mesh: paths never cross or share edges or interior
//! vertices, leave each base vertex in the cyclic order of the base edges, and cut the mesh into
//! exactly one disc per base face, bounded by that face's three paths.
//! \throw SolverError if no valid set of paths was found (the message suggests a larger base).
[[nodiscard]] SurfacePaths trace_surface_paths(const SurfaceMesh& mesh, const BaseMesh& base,
                                               const SurfacePathsOptions& options = {});

// ---------------------------------------------------------------------------------------------
// 3. Patch maps and the atlas

struct AtlasOptions {
  BaseMeshOptions base;  //!< used when no base is given
  SurfacePathsOptions paths;
  double chart_padding = 0.01;  //!< gap between packed charts, fraction of the unit square
  //! false: the charts are not packed (AtlasChart::corners left at 0, Atlas::corner_uv empty), for
  //! users of the patch maps alone (corner_barycentric), such as the remesh.
  bool pack = true;
  std::function<void(const std::string& stage, double fraction)> progress;  //!< optional
};

struct AtlasChart {
  int base_face = -1;
  //! the chart's triangle in the unit square (counter-clockwise)
  std::array<Vec2, 3> corners{Vec2::Zero(), Vec2::Zero(), Vec2::Zero()};
  double surface_area = 0.0;  //!< 3D area of the patch
  int vertices = 0;           //!< vertices of T' in the patch, its paths included
  int faces = 0;
  int flipped_triangles = 0;  //!< of the patch map over its base triangle (0 by Cor. 1.3)
  double mips_energy = 0.0;   //!< E_M of the patch map (eq. 1.23)
};

struct Atlas {
  BaseMesh base;
  SurfacePaths paths;  //!< paths.refined is the mesh the atlas maps
  //! Per face of T' and corner: barycentric coordinates in its patch's base triangle
  //! (corners in the order of BaseMesh::faces[face_patch[f]]). A vertex on a path has one set of
  //! coordinates per adjacent patch; they name the same point of the shared base edge.
  //! The corners of face f are in FlatMesh order: source(halfedge(f)) first, then along the face
  //! (the order of FlatMesh::triangles and of WriteMeshOptions::corner_uv).
  std::vector<std::array<Vec3, 3>> corner_barycentric;
  //! Per face of T' and corner: its texture coordinate in the unit square (charts packed),
  //! the chart's affine image of corner_barycentric.
  std::vector<std::array<Vec2, 3>> corner_uv;
  //! Per face of T': E_2 = (s1^2 + s2^2) / (s1 s2) of its patch map (eq. 1.22, the same in the
  //! chart, a similarity of the base triangle); +inf for a flipped face, NaN for a degenerate one.
  std::vector<double> face_mips;
  //! Per vertex of T': one base face containing it and its barycentric coordinates there.
  std::vector<int> vertex_base_face;
  std::vector<Vec3> vertex_barycentric;
  std::vector<AtlasChart> charts;  //!< one per base face, indexed like BaseMesh::faces
  int flipped_triangles = 0;       //!< sum over the charts
  double seconds_simplify = 0.0, seconds_paths = 0.0, seconds_patch_maps = 0.0,
         seconds_packing = 0.0, seconds_total = 0.0;
  std::vector<std::string> warnings;
};

//! Simplifies `mesh` to a base mesh (options.base), traces the surface paths and builds the atlas.
//! \throw as simplify_to_base_mesh and trace_surface_paths.
[[nodiscard]] Atlas build_atlas(const SurfaceMesh& mesh, const AtlasOptions& options = {});

//! The same with a given base mesh (from base_mesh_from_mesh).
[[nodiscard]] Atlas build_atlas(const SurfaceMesh& mesh, const BaseMesh& base,
                                const AtlasOptions& options = {});

//! Step 3 alone, on paths already traced (or made by hand): chord-length parameterization of
//! each path over its base edge (thesis 1.2.1), the shape-preserving map (eq. 1.17) of each
//! patch's interior over its base triangle laid out isometrically in the plane, and the charts
//! packed into the unit square. options.base and options.paths are not used.
//! \pre paths.refined has no removed elements; its first vertices include base.vertices (the
//!      positions of the base vertices are read from paths.refined).
//! \throw InputError on inconsistent sizes or indices (face_patch, paths not joining their base
//!        edge's vertices, a base face edge without a path, a vertex inside two paths);
//!        SolverError when a patch is not a disc bounded by exactly its three paths, or a
//!        solve fails.
[[nodiscard]] Atlas build_atlas_from_paths(BaseMesh base, SurfacePaths paths,
                                           const AtlasOptions& options = {});

}  // namespace mercator
