//! \file weights.hpp
//! Edge weights of the linear parameterizations (thesis 1.2.2-1.2.4, plus mean value coordinates),
//! stored as one row per vertex, parallel to the CSR one-ring adjacency of a FlatMesh.
#pragma once

#include <mercator/core/flat_mesh.hpp>

#include <string>
#include <vector>

namespace mercator {

//! Edge weights of the linear system (thesis 1.2.1-1.2.4, plus mean value).
enum class Weights {
  uniform,           //!< eq. 1.7 with p = 0 (Tutte)
  centripetal,       //!< eq. 1.7 with p = 1/2
  chord,             //!< eq. 1.7 with p = 1 (chord length)
  harmonic,          //!< eq. 1.10, cotangent weights (may be negative; map may flip, Fig. 1.11)
  shape_preserving,  //!< eq. 1.17, Floater's shape-preserving weights (Fig. 1.14)
  mean_value,        //!< Floater 2003 (beyond the thesis)
};

[[nodiscard]] std::string to_string(Weights w);
//! \throw InputError listing the valid names.
[[nodiscard]] Weights weights_from_string(const std::string& name);

//! True for the kinds whose weights are symmetric spring constants D_vw = D_wv (eq. 1.5, 1.6):
//! uniform, centripetal, chord, harmonic. Their system is symmetric positive definite.
[[nodiscard]] bool is_symmetric(Weights w);

//! One weight per directed edge (v, w): values[k] belongs to the neighbour
//! FlatMesh::adjacency[k] of the vertex v whose CSR range holds k.
//!
//! The linear system for the free vertices v is (eq. 1.3 / 1.13)
//!   psi(v) * sum_w values(v, w) = sum_w values(v, w) psi(w),
//! so a row may be unnormalized spring constants (symmetric = true, eq. 1.6) or convex weights
//! lambda_vw that sum to one (symmetric = false, eq. 1.15); both give the same map.
struct WeightRows {
  std::vector<double> values;  //!< size FlatMesh::adjacency.size()
  //! values(v, w) == values(w, v) for every edge: the system matrix is symmetric (CHOLMOD, CG).
  bool symmetric = false;
  std::vector<int> degenerate_faces;   //!< faces with zero area or a zero-length edge (all)
  std::vector<int> fallback_vertices;  //!< interior vertices whose row fell back to uniform
  std::vector<std::string> warnings;   //!< one sentence per kind of clamping that happened
};

//! Computes the weights of `kind` for every vertex.
//!
//! Rows of interior vertices:
//! - uniform / centripetal / chord: D_vw = |v - w|^-p, p = 0, 1/2, 1 (eq. 1.7), symmetric.
//! - harmonic: D_vw = (cot alpha + cot beta) / 2 (eq. 1.10), symmetric, may be negative.
//! - shape_preserving: Floater's weights (eq. 1.17): the one-ring is flattened by the exponential
//!   map (lengths kept, angles scaled to sum 2 pi), then the barycentric coordinates of the centre
//!   in the triangles [q_i, q_j, q_j+1] that contain it are averaged. Convex, rows sum to 1.
//! - mean_value: lambda_vw proportional to (tan(a_{j-1}/2) + tan(a_j/2)) / |v - w| with the
//!   angles a_j at v of the triangles [v, w_j, w_j+1]; convex, rows sum to 1.
//!
//! Rows of boundary vertices: the symmetric kinds use the same formulas (a boundary edge has
//! one triangle, so D_vw = cot(alpha) / 2 for harmonic); mean_value uses the one-sided formula;
//! shape_preserving leaves them zero. They matter only when boundary vertices are left free.
//!
//! Degenerate input never gives NaN or Inf: edge lengths are clamped to 1e-8 times the mean edge
//! length; a degenerate face (zero area or a zero-length edge) contributes nothing to the
//! cotangent weights; a shape_preserving or mean_value row whose one-ring is degenerate falls back
//! to uniform weights. Each case is listed in degenerate_faces / fallback_vertices and warnings.
//! \throw InputError if the mesh has a non-finite coordinate.
[[nodiscard]] WeightRows compute_weights(const FlatMesh& mesh, Weights kind);

}  // namespace mercator
