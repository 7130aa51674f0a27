//! \file polygon_soup.hpp
//! Triangle soups as read from files, their validation, and the (repairing) build of a SurfaceMesh.
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace mercator {

//! Triangles indexing into points; what the readers produce before any repair.
struct PolygonSoup {
  std::vector<Point3> points;
  std::vector<std::array<int, 3>> triangles;
};

//! One kind of problem found by validation: how many, and the first few element ids.
struct ValidationIssue {
  std::size_t count = 0;
  std::vector<std::size_t> first_ids;  //!< at most 10 ids (vertex, face or edge-as-face ids)
};

//! Problems of a soup, before repair (DESIGN.md / issue "Validation report").
//! Faces with an out-of-range index are only counted in out_of_range_indices; faces with a
//! repeated corner take no part in the edge, vertex-fan and orientation checks.
struct ValidationReport {
  ValidationIssue
      non_manifold_edges;  //!< edges with three or more faces (ids: the first face on it)
  ValidationIssue non_manifold_vertices;   //!< vertices whose faces, linked through their edges at
                                           //!< the vertex, form several fans (bowties)
  ValidationIssue degenerate_faces;        //!< repeated corner, or area <= 1e-14 * (bounding-box
                                           //!< diagonal)^2 (ids: faces)
  ValidationIssue duplicate_vertices;      //!< exactly the same coordinates as an earlier vertex
                                           //!< (ids: the later vertices)
  ValidationIssue isolated_vertices;       //!< in no face
  ValidationIssue non_finite_coordinates;  //!< NaN or Inf (ids: vertices)
  ValidationIssue inconsistent_orientation;  //!< edges with two faces that use it in the same
                                             //!< direction (count: edges; ids: their faces)
  ValidationIssue out_of_range_indices;  //!< faces naming a vertex that does not exist (ids: faces)
  [[nodiscard]] bool clean() const;      //!< no issue of any kind
};

//! Checks a soup without changing it; O(F) plus a sort of the points. Never throws.
[[nodiscard]] ValidationReport validate(const PolygonSoup& soup);

struct BuildMeshOptions {
  bool merge_coincident_vertices = false;  //!< STL stores corners per face: merge them
  bool remove_isolated_vertices = false;   //!< otherwise they are kept (and reported)
};

//! What build_mesh changed to make a manifold, oriented mesh; never silent.
struct RepairReport {
  std::size_t merged_vertices = 0;      //!< coincident vertices merged
  std::size_t duplicated_vertices = 0;  //!< copies made to split non-manifold edges / bowties
  std::size_t reoriented_faces = 0;     //!< faces flipped for a consistent orientation
  std::size_t removed_faces = 0;        //!< faces with a repeated corner (index-degenerate)
  std::size_t removed_isolated_vertices = 0;
  std::vector<std::string> warnings;  //!< one sentence per repair that happened
  [[nodiscard]] bool any() const { return !warnings.empty(); }
};

struct BuiltMesh {
  SurfaceMesh mesh;
  RepairReport repairs;
};

//! Builds a manifold SurfaceMesh from a soup, repairing non-manifold edges and vertices by
//! duplicating vertices and reporting every change. Vertex i of the soup is vertex i of the mesh
//! unless vertices were merged or isolated ones removed (then the survivors keep their order);
//! copies made by the repair are appended at the end. Face j is the j-th face that survived,
//! with halfedge(face) running from its corner 0 to its corner 1.
//!
//! Steps: merge coincident vertices (if asked), drop faces with a repeated corner, drop isolated
//! vertices (if asked). A soup that is then an oriented manifold (every edge in one face, or in
//! two that use it in opposite directions; one fan per vertex) is linked directly in O(F).
//! Otherwise faces are glued only along edges with exactly two faces, each glued part is
//! oriented like the majority of its faces, and every vertex gets one copy per fan of glued faces.
//! Zero-area faces with three distinct corners are kept (validate() reports them). Kept isolated
//! vertices get a warning too.
//! \throw InputError on NaN/Inf coordinates, out-of-range indices, or a soup without faces
//!        (also when every face has a repeated corner).
[[nodiscard]] BuiltMesh build_mesh(PolygonSoup soup, const BuildMeshOptions& options = {});

}  // namespace mercator
