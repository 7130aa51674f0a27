//! \file uv_atlas.hpp
//! Seam-aware metrics of a texture atlas: UVs given per face corner (OBJ `vt` that differ per
//! corner), so that every face is measured with its own corners. One definition for our
//! `unwrap`/`atlas` output and for anyone's (xatlas, Blender).
//!
//! Definitions (docs/ALGORITHMS.md, section "Atlas metrics", repeats them):
//! - corner k of face f is the k-th vertex of the face (source of halfedge(f) first), as in
//!   WriteMeshOptions::corner_uv; a_f is the signed area of its uv triangle (counter-clockwise
//!   positive), A_f the area of its 3D triangle.
//! - chart: a connected component of the faces, two faces joined when they share a mesh edge and
//!   both ends of the edge have exactly equal uv in the two faces. An interior mesh edge whose two
//!   faces are not joined is a seam edge.
//! - chart orientation: the sign of the chart's total signed uv area sum a_f (the area-weighted
//!   majority); a chart is mirrored when that sum is negative (clockwise: the uv map reverses the
//!   surface's orientation, which breaks normal maps).
//! - flipped triangle: a face whose orientation (exact predicate) is opposite to its chart's, or
//!   whose uv triangle is degenerate (collinear corners).
//! - overlap: two uv triangles overlap when their interiors intersect (positive-area
//!   intersection); touching along edges or at points is no overlap. Decided with exact
//!   orientation predicates (CGAL Epick) by the separating-axis test on the six edge lines;
//!   degenerate uv triangles overlap nothing. A uniform grid over the uv bounding box finds the
//!   candidate pairs.
//! - folded face: a face whose uv triangle overlaps another face of the same chart.
//! - overlapping_charts: the number of unordered chart pairs with at least one overlapping pair
//!   of faces.
//! - coverage: the share of the resolution x resolution pixel centres of [0,1]^2 that lie in at
//!   least one uv triangle (closed triangles, exact predicates): the union, not the sum.
//! - E_2(f) = (s1^2 + s2^2) / (s1 s2) of the face's 3D -> uv map (thesis eq. 1.23, Cor. 1.4) with
//!   s1 s2 = |a_f| / A_f: mirrored charts are measured like their mirror image. Faces with A_f = 0
//!   or a_f = 0 are skipped by every energy and area statistic. mips_energy_mean is the mean of
//!   E_2 weighted by A_f; p99 is the weighted 99th percentile (the smallest value v such that
//!   faces with E_2 <= v hold at least 99% of the 3D area); max the largest E_2.
//! - area ratio r_f = (|a_f| / sum |a|) / (A_f / sum A) over the measured faces; area distortion
//!   max(r_f, 1/r_f) >= 1 (1 = area kept up to one global scale); area_distortion_p99 is its
//!   A_f-weighted 99th percentile.
//! - texel density of a chart: sum |a_f| / sum A_f over its measured faces (uv area per 3D area);
//!   texel_density_spread = max / min - 1 over the charts with measured faces (0 when every chart
//!   has the same texel density).
//! - seam_length_ratio: total 3D length of the seam edges / total 3D length of all edges (each
//!   mesh edge counted once, boundary edges included in the total, never seams).
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <array>
#include <cstddef>
#include <vector>

namespace mercator {

struct UvAtlasOptions {
  int resolution = 1024;  //!< pixels per side of [0,1]^2 for the coverage (1 .. 16384)
};

struct UvAtlasMetrics {
  int charts = 0;              //!< connected components of faces sharing an edge with equal UVs
  double coverage = 0;         //!< share of [0,1]^2 covered by UV triangles (union, not sum)
  int overlapping_charts = 0;  //!< pairs of charts whose UV triangles overlap (exact tests)
  int flipped_triangles = 0;   //!< UV orientation opposite to its chart's, or degenerate
  int folded_faces = 0;        //!< faces whose UV triangle overlaps another of the same chart
  int mirrored_charts = 0;     //!< charts whose UV orientation is clockwise
  double mips_energy_mean = 0, mips_energy_p99 = 0, mips_energy_max = 0;  //!< area-weighted E_2
  double area_distortion_p99 = 0;     //!< weighted p99 of max(r, 1/r), r the face's area ratio
  double texel_density_spread = 0;    //!< max / min - 1 of the charts' uv area per 3D area
  double seam_length_ratio = 0;       //!< seam edges' 3D length / all edges'
  int seam_edges = 0;                 //!< interior edges whose two faces are in different charts
                                      //!< or in the same chart but with different uv (cut edges)
  int degenerate_uv_faces = 0;        //!< faces with collinear uv corners (also flipped)
  int faces_outside_unit_square = 0;  //!< faces with a uv corner outside [0,1]^2
  std::vector<int> chart_of_face;     //!< chart id per face, 0 .. charts-1, by first face
  std::vector<int> flipped_face_ids;  //!< the flipped faces, increasing
  std::vector<int> folded_face_ids;   //!< the folded faces, increasing
  std::vector<double> per_face_mips;  //!< E_2 per face; NaN where not measured
  std::vector<double> per_face_area_ratio;  //!< r_f per face; NaN where not measured
};

//! Measures the atlas `corner_uv` (one uv triple per face, indexed like mesh.faces()).
//! Parallel where it pays (TBB); the result does not depend on the number of threads.
//! \throw InputError if corner_uv.size() differs from the face count, a uv is not finite (naming
//!        the face), the resolution is out of range, the mesh has removed elements or a face
//!        that is no triangle.
[[nodiscard]] UvAtlasMetrics measure_uv_atlas(const SurfaceMesh& mesh,
                                              const std::vector<std::array<Vec2, 3>>& corner_uv,
                                              const UvAtlasOptions& options = {});

//! corner_uv of a per-vertex uv map (every face corner takes its vertex's uv): one chart per
//! connected component. \throw InputError if uv.size() differs from the vertex count.
[[nodiscard]] std::vector<std::array<Vec2, 3>> corner_uv_of(const SurfaceMesh& mesh,
                                                            const std::vector<Vec2>& uv);

}  // namespace mercator
