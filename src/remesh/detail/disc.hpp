// Shared steps of the disc remeshers (thesis 3.2, 3.3): the parameterization phi, the boundary
// curve dS with its arc-length parameter, corners by angle, and the interior system (3.1).
#pragma once

#include <mercator/core/flat_mesh.hpp>
#include <mercator/core/surface_mesh.hpp>
#include <mercator/param/boundary.hpp>
#include <mercator/remesh/options.hpp>

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace mercator::remesh_detail {

//! phi^-1 of a disc: parameter points per vertex and the boundary loop.
struct DiscParam {
  FlatMesh flat;
  std::vector<Vec3> positions;  //!< per input vertex
  std::vector<Vec2> uv;         //!< per input vertex
  std::vector<int> loop;        //!< boundary loop (counter-clockwise in uv)
  std::vector<int> corners;     //!< rectangle: positions in `loop` of the four corners
  std::vector<double> density;  //!< per input vertex: area-weight factor (empty: 1)
  double seconds = 0.0;
  std::vector<std::string> warnings;
};

//! The linear map of param.weights over `boundary` (then MIPS if param.mips).
//! \throw TopologyError if the mesh is not a disc; as parameterize_linear.
[[nodiscard]] DiscParam parameterize_disc(const SurfaceMesh& mesh, const RemeshParamOptions& param,
                                          const BoundaryOptions& boundary);

//! The boundary polygon dS with an arc-length parameter t in [0, length): measured along dS
//! (planar) or along dT (spatial; phi is linear on every boundary edge).
struct BoundaryCurve {
  std::vector<Vec2> uv;   //!< loop points
  std::vector<double> t;  //!< t[i] of loop point i; t[0] = 0; t.back() = length (closing)
  double length = 0.0;
  //! The point of dS at parameter s (taken modulo length).
  [[nodiscard]] Vec2 at(double s) const;
};
[[nodiscard]] BoundaryCurve boundary_curve(const DiscParam& disc, RemeshSpace space);

//! Inner angle at every loop vertex: of the polygon dS (planar) or the sum of the face angles
//! of T at the vertex (spatial).
[[nodiscard]] std::vector<double> boundary_angles(const DiscParam& disc, RemeshSpace space);

//! Positions in the loop of the k vertices with the smallest angles, greedily skipping those
//! closer than length / (2k) in t to one already taken; sorted by t.
[[nodiscard]] std::vector<int> sharpest_corners(const std::vector<double>& angles,
                                                const BoundaryCurve& curve, int k);

//! The parameter half way from t0 forward to t1 along the loop (t1 <= t0 wraps around).
[[nodiscard]] double wrap_mid(double t0, double t1, double length);

//! Solves (3.1) for the vertices with fixed[v] == 0: psi(v) sum_w D_vw = sum_w D_vw psi(w) over
//! the CSR neighbours (offsets, adjacency) with weights D (one per directed edge).
//! \throw SolverError if the solve fails.
void solve_interior(const std::vector<int>& offsets, const std::vector<int>& adjacency,
                    const std::vector<double>& weights, bool symmetric,
                    const std::vector<std::uint8_t>& fixed, std::vector<Vec2>& uv);

//! Stopping rule of the area iteration (AreaIterationOptions), per level: the largest move is
//! below tol, or it has not shrunk below 0.95 times its smallest value for kStallSteps steps in
//! a row. With the curvature density of curvature_adaptation (piecewise linear over the input's
//! triangles) the moves settle at a floor above the tolerance; further steps only wander
//! (lion-head loop1 98k faces, B = 3: 3 steps 0.21% / 0.21% Hausdorff, 10 steps 0.18% / 0.18%,
//! 100 steps 0.18% / 0.19%).
constexpr int kStallSteps = 10;
struct Settling {
  double tol;
  double smallest = std::numeric_limits<double>::infinity();
  int flat = 0;
  //! true when the iteration has settled after a step that moved a vertex by `moved`.
  bool done(double moved) {
    if (moved <= tol) return true;
    if (moved < 0.95 * smallest) {
      smallest = moved;
      flat = 0;
    }
    return ++flat > kStallSteps;
  }
};

//! One relaxed exact step of the area iteration: solves (3.1) with D_vw = a[w] (eq. 3.2) and
//! moves the free vertices `relaxation` of the way there. Returns the largest move.
//! \throw SolverError if the solve fails.
double relaxed_area_solve(const std::vector<int>& offsets, const std::vector<int>& adjacency,
                          const std::vector<double>& a, const std::vector<std::uint8_t>& fixed,
                          double relaxation, std::vector<Vec2>& uv);

//! One Gauss-Seidel sweep of (3.1) with D_vw = a[w] over the vertices with fixed[v] == 0, in
//! order, each moved `step` of the way to its weighted mean (1: plain Gauss-Seidel). Returns the
//! largest move.
double area_sweep(const std::vector<int>& offsets, const std::vector<int>& adjacency,
                  const std::vector<double>& a, const std::vector<std::uint8_t>& fixed, double step,
                  std::span<Vec2> uv);

//! CSR neighbours of the vertices of a triangle list (each undirected edge in both rows).
void triangle_adjacency(int num_vertices, std::span<const int> triangles, std::vector<int>& offsets,
                        std::vector<int>& adjacency);

//! CSR triangles around each vertex of a triangle list: triangles offsets[v] .. offsets[v + 1].
void vertex_fans(int num_vertices, std::span<const int> triangles, std::vector<int>& offsets,
                 std::vector<int>& fans);

//! The largest distance between two points (the bounding box diagonal) of uv.
[[nodiscard]] double diameter(std::span<const Vec2> uv);

}  // namespace mercator::remesh_detail
