//! \file distortion.hpp
//! Distortion of a parameterization: flips, bijectivity, E_M (thesis eq. 1.23), Dirichlet energy
//! (eq. 1.9), angle and area distortion, stretch (Sander et al. 2001). docs/ALGORITHMS.md defines
//! each.
//!
//! Definitions (the same text goes to docs/ALGORITHMS.md, section "Distortion metrics").
//!
//! Per face t with 3D corners p0, p1, p2 (area A_t > 0) and uv corners u0, u1, u2 (signed area
//! a_t, positive for a counter-clockwise uv triangle), psi|_t is the affine map from the 3D
//! triangle, written in an orthonormal 2D frame of its own plane oriented by the corner order, to
//! the uv triangle (thesis 1.3.1). Its Jacobian J (2x2) has singular values s1 >= s2 >= 0, and det
//! J = a_t / A_t, so s1 s2 = |a_t| / A_t and s1^2 + s2^2 = ||J||_F^2 (the frame: first axis along
//! p1 - p0; s1 from sums of squares of J's entries, s2 = |det J| / s1, no cancellation).
//!
//! - flipped face: a_t <= 0, decided by an exact orientation predicate on the uv corners.
//! - degenerate face: A_t == 0 (collinear 3D corners); it is skipped by every energy and mean.
//! - valid faces V: faces neither flipped nor degenerate.
//! - E_2(t) = ||J||_F ||J^-1||_F = (s1^2 + s2^2) / (s1 s2) (Cor. 1.4), equal to the cotangent form
//!   of eq. 1.21; E_2 >= 2 with equality iff psi|_t is a similarity (rotation + uniform scale).
//! - mips_energy E_M = sum over V of E_2(t) (eq. 1.23).
//! - dirichlet_energy E_D = sum over all non-degenerate faces (flipped ones included: E_D is a
//!   quadratic form in uv) of A_t (s1^2 + s2^2) / 2 (eq. 1.8 per face, = Lemma 1.1's cotangent
//!   form; eq. 1.9 rearranges the same sum over the edges with the weights of eq. 1.10, each edge
//!   counted twice as the thesis notes under eq. 1.2). 2 E_D(t) = E_2(t) a_t (eq. 1.22).
//! - normalization: c^2 = (sum over V of A_t) / (sum over V of a_t) scales uv to the 3D area, so
//!   that the following measures are invariant under uniform scaling of uv (c s1, c s2 below).
//! - stretch (Sander, Snyder, Gortler, Hoppe 2001) of the inverse map uv -> 3D, whose singular
//!   values are Gamma_t = 1 / (c s2) and gamma_t = 1 / (c s1):
//!   stretch_l2 = sqrt( sum_V A_t (Gamma_t^2 + gamma_t^2) / 2 / sum_V A_t ) >= 1,
//!   stretch_linf = max_V Gamma_t >= 1; both are 1 exactly for an isometry up to scale.
//! - angle_distortion = sum_V A_t (s1/s2 + s2/s1) / 2 / sum_V A_t = area-weighted mean of E_2/2;
//!   >= 1, and 1 exactly for a conformal map (every psi|_t a similarity).
//! - area_distortion = sum_V A_t (r_t + 1/r_t) / 2 / sum_V A_t with r_t = c^2 s1 s2 = c^2 a_t / A_t
//!   the face's uv area share over its 3D area share; >= 1, and 1 exactly for an authalic map
//!   (area preserving up to one global scale).
//! - boundary_simple: the uv polygons of all boundary loops have no self-intersection (two
//!   boundary edges that are not consecutive in a loop share no point; two consecutive ones do not
//!   fold back onto each other) and no two loops share a point. Exact predicates (CGAL Epick).
//! - boundary_winding_ok: with the loops oriented so that the mesh lies to their left, the sum of
//!   their winding numbers is 0 or 1 everywhere, i.e. no point is enclosed twice (two nested
//!   charts, a hole loop outside its outer loop, an outer loop running clockwise). Only decided
//!   when boundary_simple holds; false when it does not.
//! - bijective: no flipped face, boundary_simple and boundary_winding_ok. For piecewise linear maps
//!   this is the degree argument: with every face positively oriented the number of preimages of a
//!   point equals the sum of the loops' winding numbers around it.
//!
//! Means and sums are over V; with V empty the means and stretches are +infinity, mips_energy is 0
//! (dirichlet_energy still sums the non-degenerate faces) and per_face_area_ratio is a_t / A_t.
//! A closed mesh has no boundary loop: boundary_simple holds vacuously, and it always has flips.
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <array>
#include <cstddef>
#include <optional>
#include <vector>

namespace mercator {

struct DistortionMetrics {
  std::size_t faces = 0;              //!< faces measured (all of the mesh's)
  std::size_t valid_faces = 0;        //!< faces neither flipped nor degenerate (the set V)
  std::size_t flipped_triangles = 0;  //!< parameter triangles with signed area <= 0
  std::vector<int> flipped_faces;     //!< their ids (all of them), increasing
  std::size_t degenerate_faces = 0;   //!< faces of zero 3D area, skipped by energies and means
  bool boundary_simple = true;        //!< every boundary polygon in uv is simple, none cross
  bool boundary_winding_ok = true;    //!< loops nest so that no point is covered twice
  bool bijective = false;             //!< no flips, simple boundary, winding ok
  double mips_energy = 0.0;           //!< sum over valid faces of (s1^2+s2^2)/(s1 s2), eq. 1.23
  double mips_energy_per_face = 0.0;  //!< mips_energy / valid_faces (2 is an isometry up to scale)
  double dirichlet_energy = 0.0;      //!< sum over faces of area_3d * (s1^2 + s2^2) / 2, eq. 1.9
  double stretch_l2 = 0.0;            //!< Sander's L2 stretch, 1 for an isometry up to scale
  double stretch_linf = 0.0;          //!< max singular value of the inverse map, normalized
  double angle_distortion = 0.0;      //!< area-weighted mean of (s1/s2 + s2/s1) / 2; 1 = conformal
  double area_distortion = 0.0;       //!< area-weighted mean of (r + 1/r) / 2; 1 = authalic
  //! Per face, indexed like the mesh's faces (empty when DistortionOptions::per_face is false):
  std::vector<double> per_face_mips;  //!< E_2 = (s1^2 + s2^2)/(s1 s2); +inf flipped, NaN degenerate
  std::vector<double> per_face_area_ratio;  //!< r_t = (a_t / sum_V a) / (A_t / sum_V A), signed
                                            //!< (<= 0 for flipped faces), NaN for degenerate ones
  std::vector<double> per_face_sigma_max;   //!< s1 of the 3D -> 2D map (not normalized)
  std::vector<double> per_face_sigma_min;   //!< s2 times sign(det J): <= 0 for flipped faces
  //! Two boundary edges that intersect (vertex ids a0-a1 and b0-b1), when boundary_simple is false.
  std::optional<std::array<int, 4>> boundary_crossing;
};

struct DistortionOptions {
  bool per_face = true;        //!< fill the per_face_* arrays
  bool check_boundary = true;  //!< run the boundary tests (else boundary_simple stays true and
                               //!< bijective only means "no flips")
};

//! All metrics of the uv map `uv` (one point per vertex index) of a triangle mesh.
//! Parallel over faces (TBB); results do not depend on the number of threads.
//! \throw InputError if uv.size() != number of vertices, on non-finite uv (naming the vertex),
//!        if the mesh has removed elements (call collect_garbage() first) or a non-triangle face.
[[nodiscard]] DistortionMetrics measure_distortion(const SurfaceMesh& mesh,
                                                   const std::vector<Vec2>& uv,
                                                   const DistortionOptions& options = {});

//! Distortion of one linear map between a 3D triangle and a uv triangle.
struct TriangleDistortion {
  double area_3d = 0.0;     //!< A_t >= 0
  double area_uv = 0.0;     //!< a_t, signed (counter-clockwise positive)
  double sigma_max = 0.0;   //!< s1
  double sigma_min = 0.0;   //!< s2 * sign(a_t)
  double frobenius2 = 0.0;  //!< ||J||_F^2 = s1^2 + s2^2 (0 when A_t == 0)
  //! E_2 = (s1^2 + s2^2) / (s1 s2); +inf when a_t <= 0 or A_t == 0.
  [[nodiscard]] double mips() const;
};
[[nodiscard]] TriangleDistortion triangle_distortion(const Vec3& p0, const Vec3& p1, const Vec3& p2,
                                                     const Vec2& u0, const Vec2& u1,
                                                     const Vec2& u2);

//! The boundary tests of measure_distortion alone (fast: a sparse uniform grid over the boundary
//! edges, exact predicates; linear time for boundaries of evenly sized edges).
struct UvBoundaryCheck {
  bool simple = true;
  bool winding_ok = true;
  std::size_t loops = 0;
  std::optional<std::array<int, 4>> crossing;  //!< vertex ids of two intersecting boundary edges
};
//! \throw InputError as measure_distortion.
[[nodiscard]] UvBoundaryCheck check_uv_boundary(const SurfaceMesh& mesh,
                                                const std::vector<Vec2>& uv);

}  // namespace mercator
