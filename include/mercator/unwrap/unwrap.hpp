//! \file unwrap.hpp
//! Texture unwrapping that keeps the mesh: charts are sets of input faces (cut along existing
//! edges only), each a topological disc flattened by free-boundary MIPS (thesis 1.3) without
//! flips, folds or boundary self-overlap, oriented like the surface, and packed at one texel
//! density into [0,1]^2 (the chart idea of thesis 1.4 without refining the mesh).
//!
//! Steps: (1) charts grow face by face from seeds with a cost that follows the normal (so seams
//! run along curvature) and never cross sharp creases or user seams; every chart is checked to
//! be a disc (one boundary loop, Euler characteristic 1, no pinched vertex) and split otherwise;
//! tiny charts merge into a neighbour. (2) Each chart is mapped by the shape-preserving linear map
//! (eq. 1.17) onto a circle and then by free-boundary MIPS; a chart whose map flips a face, whose
//! boundary overlaps itself (exact segment tests) or whose E_M exceeds max_distortion is split in
//! two and flattened again; flattened neighbours merge where their union passes every check. (3)
//! The charts, scaled to equal texel density, are tried in turns from their minimum-area
//! bounding box (multiples of 45 or 22.5 degrees; large ones also with their longest hull edges
//! on the floor) and packed by their rasterized shape (per texel column the runs of the
//! footprint, bays left free; largest first, each at the placement of the lowest top plus the
//! free height it closes off), coarse to fine (blocks of texels first, then texels near the best
//! block offsets), with the padding in texels; a scale search per variant of turns and score,
//! the best packing then stretched uniformly until it meets the padding (docs/ALGORITHMS.md).
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace mercator {

struct UnwrapOptions {
  int resolution = 1024;        //!< texels per side of the texture the atlas is packed for
  double padding_texels = 2.0;  //!< gap between charts and to the square's edges, texels (>= 0)
  //! A chart whose area-weighted mean E_2 (eq. 1.21; 2 for a similarity)
  //! after MIPS is above this is split in two (> 2).
  double max_distortion = 2.02;
  //! A chart in which the area-weighted 99th percentile of max(r, 1/r), r the face's share of
  //! the chart's uv area over its share of the 3D area, is above this is split in two (the
  //! texel density varies too much inside it); 0 turns the test off.
  double max_area_distortion = 4.0;
  //! Largest angle (degrees) between a face normal and its chart's mean normal while growing.
  double max_normal_angle = 75.0;
  //! Dihedral angle (degrees, between the two face normals) from which an edge is a sharp crease
  //! that no chart crosses.
  double crease_angle = 75.0;
  //! A chart whose uv area is below this share of its convex hull's area is split in two (it
  //! would pack badly); 0 keeps every shape.
  double min_hull_fill = 0.7;
  int charts = 0;  //!< 0: automatic (grown until the normal cone is full); N: N seeds
  //! User seams: mesh edges given by their two vertex ids; charts never cross them.
  std::vector<std::array<int, 2>> seams{};
  std::uint64_t seed = 1;  //!< MIPS vertex order; same seed, same atlas
  //! MIPS stops when one sweep lowers E_M by less than this relative amount.
  double mips_tolerance = 1e-4;
  //! Optional, called with (stage, fraction in [0, 1]); stages "charts", "flatten", "pack". May be
  //! called from TBB worker threads, one call at a time: keep it short.
  std::function<void(const std::string& stage, double fraction)> progress{};
};

//! Per chart.
struct UnwrapChart {
  int faces = 0;
  double surface_area = 0.0;      //!< 3D area
  double mips_energy_mean = 0.0;  //!< area-weighted mean E_2 of its faces
  double mips_energy_max = 0.0;
  int boundary_edges = 0;
  double rotation = 0.0;  //!< radians the packer turned the flattened chart
};

struct Unwrap {
  //! Per face (mesh.faces() order), corner k = k-th vertex of the face (source of halfedge(f)
  //! first), as WriteMeshOptions::corner_uv takes them. Inside [0,1]^2.
  std::vector<std::array<Vec2, 3>> corner_uv;
  std::vector<int> chart_of_face;  //!< chart id per face, 0 .. charts-1
  std::vector<UnwrapChart> chart_info;
  int charts = 0;
  double coverage = 0.0;  //!< sum of the charts' uv areas (they do not overlap): share of [0,1]^2
  double texel_density = 0.0;  //!< uv area per 3D area, the same for every chart
  int splits_not_disc = 0;     //!< charts split because they were no disc
  int splits_flatten = 0;      //!< charts split for a flip, boundary overlap or max_distortion
  int merges = 0;              //!< tiny grown charts merged + flattened neighbours merged
  int seam_edges = 0;          //!< interior mesh edges between two charts
  int crease_edges = 0;        //!< edges sharper than crease_angle (never crossed)
  double seconds_charts = 0.0, seconds_flatten = 0.0, seconds_pack = 0.0, seconds_total = 0.0;
  std::vector<std::string> warnings;
};

//! Unwraps a manifold triangle mesh of any genus, boundary loops and components.
//! \throw InputError on bad options (naming the option), non-finite coordinates, a seam that is
//!        no mesh edge; TopologyError for a non-manifold mesh, one with removed elements or a
//!        face that is no triangle (the message says what to do).
[[nodiscard]] Unwrap unwrap(const SurfaceMesh& mesh, const UnwrapOptions& options = {});

//! The charts as one mesh of disjoint discs: one vertex per (mesh vertex, chart) at its uv, faces
//! in mesh order (for pictures and tests). uv_out receives the per-vertex uv of the result.
//! \throw InputError if `atlas` does not fit `mesh`.
[[nodiscard]] SurfaceMesh cut_along_charts(const SurfaceMesh& mesh, const Unwrap& atlas,
                                           std::vector<Vec2>* uv_out = nullptr);

}  // namespace mercator
