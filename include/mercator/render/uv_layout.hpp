//! \file uv_layout.hpp
//! Pictures of a parameterization: the parameter triangulation drawn in the plane, faces coloured
//! by a per-face value (distortion), with a colour bar, the boundary and flipped faces marked.
#pragma once

#include <mercator/core/surface_mesh.hpp>
#include <mercator/render/colormap.hpp>

#include <array>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace mercator {

struct LayoutOptions {
  //! Output file; the format follows the extension: .png, .svg or .pdf (case-insensitive).
  std::filesystem::path path;
  //! Width and height of the (square) picture, pixels for PNG, points for SVG/PDF; 64 .. 16384.
  int size_px = 1024;
  //! One value per face (indexed like the mesh's faces), e.g. DistortionMetrics::per_face_mips;
  //! empty: all faces in one neutral colour and no colour bar. NaN faces are grey, values outside
  //! value_range take the colour of the nearer end (the bar then shows an arrow at that end).
  std::vector<double> per_face_values;
  Colormap colormap = Colormap::viridis;
  //! Values mapped to the two ends of the colour map; unset: the 1st and 99th percentile of the
  //! finite values (widened when they coincide).
  std::optional<std::pair<double, double>> value_range;
  //! With an automatic value_range: make it symmetric around this value (useful with diverging).
  std::optional<double> value_center;
  std::string value_label = "MIPS energy per face";  //!< written along the colour bar
  std::string title;                                 //!< above the layout; empty: none
  //! Faces drawn on top in highlight_color with an outline, e.g. DistortionMetrics::flipped_faces.
  std::vector<int> highlight_faces;
  Rgb highlight_color{1.0, 0.0, 0.0};
  //! With highlight faces: a swatch and "<label>: <count>" in the bottom-left corner; empty: none.
  std::string highlight_label = "flipped faces";
  //! Draw the triangle edges; unset (auto): only for at most 200,000 faces whose mean edge is at
  //! least 2 pixels long in the picture.
  std::optional<bool> draw_edges;
  bool draw_boundary = true;  //!< the boundary loops as a thick dark line
};

//! What draw_uv_layout drew.
struct LayoutResult {
  int width = 0;  //!< picture size (pixels or points)
  int height = 0;
  double value_min = 0.0;  //!< value_range used (auto or given); 0..0 without values
  double value_max = 0.0;
  bool edges_drawn = false;
  std::size_t boundary_edges = 0;  //!< thick segments drawn: boundary edges, and seam sides
  std::size_t values_below = 0;    //!< finite values below value_min (drawn in the lowest colour)
  std::size_t values_above = 0;    //!< values above value_max, +inf included
  std::size_t values_nan = 0;      //!< NaN values (drawn grey)
};

//! Draws the parameter triangulation (mesh connectivity at positions uv) fitted into the picture
//! with margins (v points up), faces coloured by per_face_values through the colour map, the
//! colour bar with ticks and value_label on the right, the title on top, and writes the file
//! atomically (an existing file is replaced only when the new one is complete).
//! \param uv one position per vertex, indexed like the mesh's vertices.
//! \throw InputError on an unknown extension, uv.size() != vertices, non-finite uv, a mesh with
//!        removed elements (call collect_garbage()), a non-triangle face, no faces,
//!        per_face_values of the wrong size, highlight face ids out of range, an empty or
//!        non-finite value_range, size_px out of range.
//! \throw IOError if the file cannot be written (missing folder, not writable); the old file is
//!        then untouched and no temporary file stays behind.
[[nodiscard]] LayoutResult draw_uv_layout(const SurfaceMesh& mesh, const std::vector<Vec2>& uv,
                                          const LayoutOptions& options);

//! The same for a texture atlas with seams: one UV per face corner (corner k of face f is the
//! k-th vertex of FlatMesh::triangles, as WriteMeshOptions::corner_uv). Edges whose two faces
//! give a vertex different UVs are seams and are drawn as boundary, once on each side.
//! \throw InputError as above, and if corner_uv.size() != faces or a corner UV is not finite.
[[nodiscard]] LayoutResult draw_uv_layout(const SurfaceMesh& mesh,
                                          const std::vector<std::array<Vec2, 3>>& corner_uv,
                                          const LayoutOptions& options);

}  // namespace mercator
