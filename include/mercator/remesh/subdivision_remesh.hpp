//! \file subdivision_remesh.hpp
//! Remeshing with subdivision connectivity (thesis 3.2): a small base mesh T0, J one-to-four
//! splits (Fig. 3.5, 3.6), every vertex lifted onto the input surface by a parameterization phi.
//! Discs go through one planar parameterization (3.2.1, 3.2.2); closed meshes, higher genus and
//! discs with holes through the base mesh and patch maps of the atlas (thesis 1.4, Fig. 3.2).
#pragma once

#include <mercator/core/surface_mesh.hpp>
#include <mercator/param/boundary.hpp>
#include <mercator/remesh/options.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace mercator {

struct BaseMesh;  // mercator/atlas/atlas.hpp

//! The planar base mesh S0 of a disc (thesis 3.2.1).
enum class RemeshBase {
  automatic,  //!< hexagon for a circle boundary, else delaunay; the atlas for other topologies
  hexagon,    //!< six triangles around a centre vertex (Fig. 3.7 d)
  triangle,   //!< one triangle (Fig. 3.7 a; distorted refinements, for comparison)
  delaunay,   //!< corners + evenly spaced boundary vertices + Ruppert Steiner points (Fig. 3.8)
  atlas,      //!< the base mesh of `mercator atlas` (thesis 1.4), any topology
};
[[nodiscard]] std::string to_string(RemeshBase b);
//! \throw InputError listing the valid names.
[[nodiscard]] RemeshBase remesh_base_from_string(const std::string& name);

struct SubdivisionRemeshOptions {
  int levels = 4;  //!< J one-to-four splits: |T^J| = |T0| 4^J
  //! > 0: choose J (overriding levels) so that |T0| 4^J is nearest to this (on a log scale).
  long long target_faces = 0;
  RemeshBase base = RemeshBase::automatic;
  //! Weights of (3.1) for the interior vertices: of the disc, or on the atlas path of each base
  //! triangle in its patch map's coordinates (uniform there: the uniform barycentric split).
  //! Area weights (3.2) even out the triangle sizes where phi compresses the surface: lion-head
  //! at 98k faces has a Hausdorff distance of 0.5% of the diagonal with them, 3.3% with uniform
  //! weights; camel through the atlas 0.81% and 1.2% (input to remesh).
  RemeshWeights weights = RemeshWeights::area;
  RemeshSpace space = RemeshSpace::spatial;  //!< discs: where spacing and areas are measured
  //! Area weights, spatial: beta >= 0; a_u of (3.2) times 1 + beta kappa_u / mean kappa (kappa:
  //! the turn of the input's vertex normals per unit length), so that triangles shrink where the
  //! surface bends (discs; the atlas path has relaxation_curvature). 0 is the thesis's (3.2).
  //! Default 2.5, with snap: Hausdorff both ways at 98k faces in bench_remesh (docs/BENCHMARKS.md).
  //! The thesis's finding that area weights give a narrower relative-size histogram than
  //! uniform weights (Fig. 3.14) holds for beta 0 (its weights), not above 1.5 on nefertiti.
  double curvature_adaptation = 2.5;
  //! Discs, area weights: input vertices and edge midpoints farther than a quarter of the mean
  //! edge from the remesh get the nearest remesh vertex moved onto their parameter point
  //! (within its planar fan), so that the remesh passes through tips and ridges that fall
  //! between its vertices; kept only where it lowers the largest such distance. Lion-head at
  //! 98k faces (beta 2): Hausdorff input -> remesh 0.24% -> 0.19%. Atlas: after
  //! surface_relaxation, the same targets get the nearest free remesh vertex moved onto them
  //! (camel 100k faces: 0.29% -> 0.20%). false: (3.1) as solved, the atlas as relaxed.
  bool snap = true;
  RemeshParamOptions param{};                  //!< discs: phi
  BoundaryMap boundary = BoundaryMap::circle;  //!< discs: boundary of phi (thesis 1.2.5)
  int corners = 4;                             //!< delaunay base: the k sharpest boundary vertices
  int base_boundary_vertices = 12;             //!< delaunay base: about this many boundary vertices
  AreaIterationOptions area_iteration{};
  //! atlas: simplify to at most this many base faces; 0 (auto): target_faces / 64 (J = 3, so
  //! that each patch map covers a small, nearly flat piece and its distortion stays local),
  //! at least 100 and at most a third of the input's faces; 100 when no target_faces is given.
  //! Elephant at 100k faces: 100 base faces give a Hausdorff distance of 2.0% / 7.9% of the
  //! diagonal (a leg inside one patch is squeezed into a corner of its base triangle), 1600
  //! give 0.30% / 0.39%.
  int atlas_base_faces = 0;
  //! atlas: Jacobi steps of the relaxation of the lifted vertices on the input surface: each
  //! vertex moves 0.3 of the way to its neighbours' centroid weighted by a_w of (3.2) times the
  //! curvature density of curvature_adaptation, within its tangent plane, then to the nearby
  //! closest point of the input; input vertices farther than half an edge from the remesh get a
  //! remesh vertex snapped onto them, before and after (then half as many steps again). Only
  //! boundary vertices stay. Camel at 100k faces: Hausdorff 0.44% / 0.81% -> 0.30% / 0.24%,
  //! minimum angle 0.04 -> 1.3 degrees. 0: the vertices where the patch maps put them.
  int surface_relaxation = 10;
  //! atlas, area weights: beta of curvature_adaptation in surface_relaxation's weights. Camel at
  //! 100k faces: minimum angle 1.25 degrees with 1, 0.03 with 2 (Hausdorff 0.30% both ways).
  double relaxation_curvature = 1.0;
  std::uint64_t seed = 1;  //!< atlas: collapse order and path ties
  //! Refuse (InputError) before allocating when the remesh would need more memory than this.
  double max_memory_bytes = 8e9;
  std::function<void(const std::string& stage, double fraction)> progress;  //!< optional
};

struct SubdivisionRemesh {
  SurfaceMesh mesh;  //!< T^J; vertices on the input surface
  //! Discs: the parameter point of every vertex of `mesh` (S^J); empty for the atlas path.
  std::vector<Vec2> uv;
  //! level_vertices[k] = |V(T^k)|, k = 0..J: the first level_vertices[k] vertices of `mesh` are
  //! those of T^k (same positions: T^k is T^J restricted to them).
  std::vector<int> level_vertices;
  //! level_triangles[k]: the triangles of T^k, 3 vertex ids each (ids into `mesh`).
  std::vector<std::vector<int>> level_triangles;
  //! Per vertex of T0 (base vertex): the input vertex it sits on, or -1 (Steiner, hexagon centre,
  //! moved by the atlas path's surface_relaxation).
  std::vector<int> base_input_vertex;
  RemeshBase base = RemeshBase::automatic;  //!< the base actually used
  int atlas_base_target = 0;                //!< atlas: the base size asked of the simplification
  int levels = 0;                           //!< J actually used
  //! Solves of (3.1) plus Gauss-Seidel sweeps (area weights, finer levels; the atlas path: summed
  //! over its base triangles); 0 for uniform weights through the atlas.
  int iterations = 0;
  //! The area iteration settled on every level (and patch): its largest move fell below the
  //! tolerance or stopped shrinking (AreaIterationOptions), before max_iterations.
  bool converged = true;
  //! Remesh vertices snapped onto input points (discs: snap; atlas: surface_relaxation).
  int snapped = 0;
  double seconds_param = 0.0, seconds_base = 0.0, seconds_refine = 0.0, seconds_solve = 0.0,
         seconds_lift = 0.0, seconds_relax = 0.0, seconds_total = 0.0;
  std::vector<std::string> warnings;

  //! T^k as a mesh (its vertices are the first level_vertices[k] of `mesh`).
  [[nodiscard]] SurfaceMesh level_mesh(int k) const;
};

//! Remeshes `mesh` with subdivision connectivity of level options.levels.
//! \throw InputError for levels outside 0..12, a remesh larger than max_memory_bytes, a base
//!        that does not fit the topology (hexagon / triangle / delaunay need a disc);
//!        TopologyError for a non-manifold mesh; SolverError as the solves and the atlas.
[[nodiscard]] SubdivisionRemesh remesh_subdivision(const SurfaceMesh& mesh,
                                                   const SubdivisionRemeshOptions& options = {});

//! The same through the atlas (Fig. 3.2) over a given base mesh T0 instead of the simplification's
//! (from base_mesh_from_mesh: its vertices are vertices of `mesh`, same genus and boundary loops);
//! atlas_base_faces and target_faces' base size are not used, target_faces still picks J.
//! \throw as remesh_subdivision and build_atlas.
[[nodiscard]] SubdivisionRemesh remesh_subdivision_over_base(
    const SurfaceMesh& mesh, const BaseMesh& base, const SubdivisionRemeshOptions& options = {});

//! Bytes the remesh of `faces` faces needs (a conservative estimate used by the refusal).
[[nodiscard]] double remesh_memory_estimate(double faces);

}  // namespace mercator
