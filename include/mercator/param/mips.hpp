//! \file mips.hpp
//! Most isometric parameterizations (thesis section 1.3): minimize the MIPS energy E_M (eq. 1.23)
//! over all vertices, boundary included (free boundary), without ever flipping a triangle.
//!
//! Three optimizers:
//! - local: the thesis's procedure *optimize* (1.3.2). Vertices are visited in a seeded random
//!   order; each vertex's local energy E_u (Thm. 1.12) is minimized by Newton's method with the
//!   gradient and Hessian of Prop. 1.6 in the shifted-neighbour form, restricted to the kernel of
//!   its one-ring (Fig. 1.29) by a step cap, and with backtracking so that E_M never increases.
//! - hierarchical (1.3.3): random independent sets of half-edge collapses build coarser levels
//!   (about 25% fewer triangles each, Fig. 1.33); every collapse records the parametric
//!   (barycentric) coordinates of the removed vertex in its flattened fan (Fig. 1.34). The coarsest
//!   level starts from the initial map restricted to its vertices; each finer level reinserts its
//!   vertices at their parametric coordinates (Fig. 1.35) and runs *optimize*.
//! - global (beyond the thesis): Newton's method on E_M over all vertices with per-triangle
//!   Hessians projected to positive semi-definite, a sparse Cholesky solve (CHOLMOD) and a line
//!   search capped at the largest step that flips no triangle (Smith & Schaefer 2015).
//!
//! Flips are prevented locally (every triangle keeps a positive signed area); a free boundary
//! may, in rare cases, come to overlap a far part of itself. MipsResult::warnings says so when
//! the final boundary is not simple.
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace mercator {

//! Which minimizer of E_M runs.
enum class MipsOptimizer {
  local,         //!< thesis procedure *optimize*: vertex-by-vertex Newton (1.3.2)
  hierarchical,  //!< *optimize* on a hierarchy of half-edge collapses (1.3.3)
  global,        //!< projected Newton over all vertices with a flip-free line search
};

//! "local", "hierarchical", "global"; and the inverse.
[[nodiscard]] std::string to_string(MipsOptimizer optimizer);
//! \throw InputError listing the valid names.
[[nodiscard]] MipsOptimizer mips_optimizer_from_string(const std::string& name);

//! Reported after every sweep (local, hierarchical) or Newton iteration (global).
struct MipsProgress {
  int level = 0;                   //!< hierarchy level, 0 = coarsest; levels - 1 is the input mesh
  int levels = 1;                  //!< number of levels (1 for local and global)
  int sweep = 0;                   //!< sweeps / iterations done on this level
  int total_sweeps = 0;            //!< over all levels
  std::size_t faces = 0;           //!< triangles of this level
  double energy = 0.0;             //!< E_M of this level after the sweep
  double relative_decrease = 0.0;  //!< (E_before - E_after) / E_after of this sweep
  bool finest = true;              //!< this level is the input mesh (its uv is the full map)
};

struct MipsOptions {
  MipsOptimizer optimizer = MipsOptimizer::hierarchical;
  //! Stop a level when the relative decrease of E_M over one sweep (iteration) is below this.
  double tolerance = 1e-6;
  //! At most this many sweeps (iterations) on the finest level; coarser levels get the same cap.
  int max_sweeps = 1000;
  std::uint64_t seed = 1;  //!< vertex order and collapse choice; same seed, same result
  //! Boundary vertices move too (thesis 1.3.2, Fig. 1.29.b); false keeps them where they are.
  bool free_boundary = true;
  //! local / hierarchical: Newton iterations per vertex visit (thesis: about 5 suffice).
  int newton_iterations = 8;
  //! local / hierarchical: Anderson acceleration of the local sweeps over the last this many
  //! sweeps (beyond the thesis; Walker & Ni 2011, Peng et al. 2018), each level in one seeded
  //! random vertex order; 0 gives the thesis's plain sweeps, each in a new random order. E_M never
  //! increases and no triangle flips either way. Lion-head, hierarchical: 3.2-3.3 s to 0.02%
  //! above the minimum with 10, 6.7-7.9 s to 0.08-0.10% with 0 (docs/ALGORITHMS.md).
  int anderson_depth = 10;
  //! hierarchical: stop coarsening below this many triangles (the thesis's level 0 has 32).
  std::size_t coarsest_faces = 64;
  //! hierarchical: at most this many levels (including the input mesh).
  int max_levels = 64;
  //! hierarchical: on the input mesh (the finest level), run the global optimizer's Newton
  //! iterations instead of local sweeps (beyond the thesis). The coarse levels give Newton a start
  //! close to the minimum: on lion-head-loop2 (267k faces) about 7 iterations instead of 18,
  //! 6.1 s instead of 19.6 s with local sweeps, and a lower E_M (the default for that reason;
  //! false gives the thesis's local sweeps on every level).
  bool finest_newton = true;
  //! hierarchical: tolerance on the levels coarser than the input; negative (the default) picks
  //! 1e-6, or 1e-3 with finest_newton. Local sweeps on the finest level remove smooth error very
  //! slowly, so the coarse levels must be well converged for them (lion-head with 1e-3: 1000
  //! finest sweeps end 0.35% above the minimum, with 1e-6: 155 sweeps, 0.08%); Newton removes
  //! smooth error at once, so rough coarse levels suffice there.
  double coarse_tolerance = -1.0;
  //! Optional, called after every sweep (iteration) of every level.
  std::function<void(const MipsProgress&)> progress;
};

//! Per hierarchy level (the input mesh last).
struct MipsLevelStats {
  std::size_t vertices = 0;
  std::size_t faces = 0;
  int sweeps = 0;
  double initial_energy = 0.0;  //!< E_M of this level right after reinsertion (or the start)
  double final_energy = 0.0;
  double seconds = 0.0;  //!< reinsertion + optimization of this level
};

struct MipsResult {
  std::vector<Vec2> uv;         //!< one per vertex, indexed like the mesh
  double initial_energy = 0.0;  //!< E_M of initial_uv
  double final_energy = 0.0;    //!< E_M of uv
  int sweeps = 0;               //!< sweeps (iterations) over all levels
  int levels = 1;               //!< hierarchy levels including the input mesh
  //! E_M of the input mesh: the initial energy, then one value per finest-level sweep (iteration).
  std::vector<double> energy_trace;
  std::vector<double> seconds_per_level;    //!< coarsest first; the hierarchy build not included
  std::vector<MipsLevelStats> level_stats;  //!< coarsest first
  std::size_t rejected_collapses = 0;   //!< collapse candidates refused (topology, geometry, uv)
  std::size_t fallback_insertions = 0;  //!< reinsertions moved off their parametric coordinates
  int accelerated_sweeps = 0;  //!< sweeps whose result the Anderson mix replaced (all levels)
  bool converged = false;      //!< finest level stopped by the tolerance
  std::vector<std::string> warnings;
  double seconds_hierarchy = 0.0;  //!< building the collapse hierarchy
  double seconds_total = 0.0;  //!< the optimizer's own time: set-up (hierarchy included), sweeps
};

namespace detail {
class MipsState;
}

//! The optimizer as a stateful object: construct, call step() until it returns false, read uv().
//! One step is one sweep (local, hierarchical) or one Newton iteration (global). On a coarse level
//! of the hierarchy only the vertices of that level have meaningful uv. The mesh must outlive it.
class MipsSolver {
 public:
  //! Checks the input and, for hierarchical, builds the hierarchy.
  //! \throw InputError if initial_uv.size() != number of vertices, on non-finite values, if a
  //!        parameter triangle of initial_uv is flipped or degenerate (naming the face; a map whose
  //!        every triangle is clockwise is mirrored instead, with a warning), or on bad options;
  //!        TopologyError if the mesh is not a triangle mesh without removed elements.
  MipsSolver(const SurfaceMesh& mesh, const std::vector<Vec2>& initial_uv,
             const MipsOptions& options = {});
  ~MipsSolver();
  MipsSolver(MipsSolver&&) noexcept;
  MipsSolver& operator=(MipsSolver&&) noexcept;

  //! One sweep / iteration; false once finished (converged or max_sweeps on the finest level).
  bool step();
  [[nodiscard]] bool finished() const;
  //! Current map (all vertices); see the class comment for coarse levels.
  [[nodiscard]] const std::vector<Vec2>& uv() const;
  //! Triangles (3 vertex ids each, counter-clockwise) of the current level.
  [[nodiscard]] const std::vector<int>& level_triangles() const;
  [[nodiscard]] int level() const;  //!< 0 = coarsest
  [[nodiscard]] int levels() const;
  [[nodiscard]] double energy() const;  //!< E_M of the current level
  //! Runs step() to the end and returns the result (uv moved out).
  [[nodiscard]] MipsResult finish();

 private:
  const SurfaceMesh* mesh_;  //!< must outlive the solver
  std::unique_ptr<detail::MipsState> state_;
};

//! Minimizes E_M starting from the bijective initial_uv (e.g. parameterize_linear).
//! \throw as MipsSolver's constructor.
[[nodiscard]] MipsResult optimize_mips(const SurfaceMesh& mesh, const std::vector<Vec2>& initial_uv,
                                       const MipsOptions& options = {});

//! E_M (eq. 1.23) of a map: the sum over faces of nonzero 3D area of E_2 (eq. 1.21); +infinity
//! if any such face is flipped or degenerate in uv.
//! \throw InputError if uv.size() != number of vertices.
[[nodiscard]] double mips_energy(const SurfaceMesh& mesh, const std::vector<Vec2>& uv);

//! Keeps the boundary of `uv` and re-solves the interior with harmonic (cotangent) weights
//! (eq. 1.10), the comparison of thesis Fig. 1.32. The result may flip triangles where cotangent
//! weights are negative (measure it).
//! \throw TopologyError if the mesh is not a disc; InputError on a size mismatch;
//!        SolverError as solve_linear.
[[nodiscard]] std::vector<Vec2> harmonic_interior(const SurfaceMesh& mesh,
                                                  const std::vector<Vec2>& uv);

//! Prop. 1.6: value, gradient and Hessian of F_T (eq. 1.24) at psi(u) = 0 for the triangle
//! [u, v, w] with psi(v), psi(w) given relative to psi(u) and the cotangents of the 3D angles
//! alpha (at u), beta (at v), gamma (at w). Exposed for tests.
struct MipsLocalTerm {
  double value = 0.0;
  Vec2 gradient = Vec2::Zero();
  Eigen::Matrix2d hessian = Eigen::Matrix2d::Zero();
};
[[nodiscard]] MipsLocalTerm mips_local_term(const Vec2& v, const Vec2& w, double cot_alpha,
                                            double cot_beta, double cot_gamma);

//! One local step of *optimize* (thesis 1.3.2): Newton's method on the local energy
//! E_u(x) = sum_i F_{T_i}(x) (Thm. 1.12) of a vertex u with the triangles T_i = [u, v_i, w_i],
//! using Prop. 1.6 with the neighbours shifted so that u sits at the origin. Every step is capped
//! to stay inside the kernel (all [x, v_i, w_i] counter-clockwise, Fig. 1.29) and backtracked so
//! that E_u decreases. `cots` holds (cot alpha_i, cot beta_i, cot gamma_i) of the 3D angles at u,
//! v_i, w_i; a triangle with all three zero contributes no energy but still may not flip.
struct MipsVertexStep {
  Vec2 position = Vec2::Zero();  //!< the new psi(u) (== start if no step decreased E_u)
  double energy_before = 0.0;    //!< E_u(start)
  double energy_after = 0.0;     //!< E_u(position)
  int iterations = 0;            //!< Newton iterations taken
};
//! \pre start lies strictly inside the kernel (checked: throws InputError otherwise).
[[nodiscard]] MipsVertexStep minimize_local_energy(const Vec2& start, const std::vector<Vec2>& v,
                                                   const std::vector<Vec2>& w,
                                                   const std::vector<Eigen::Vector3d>& cots,
                                                   int max_iterations = 8);

//! E_2 (eq. 1.21) of the map from the 3D triangle (p0, p1, p2) to the uv triangle (u0, u1, u2):
//! (s1^2 + s2^2) / (s1 s2) = ||J||_F ||J^-1||_F, also for a clockwise (mirrored) uv triangle;
//! +infinity when the uv triangle is degenerate. Exposed for tests.
[[nodiscard]] double mips_triangle_energy(const Vec3& p0, const Vec3& p1, const Vec3& p2,
                                          const Vec2& u0, const Vec2& u1, const Vec2& u2);

}  // namespace mercator
