//! \file mips_detail.hpp
//! Internals of the MIPS optimizers (mips.hpp): flat level meshes, the local sweep, the collapse
//! hierarchy and the global Newton solver. Not public.
#pragma once

#include <mercator/param/mips.hpp>

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <vector>

namespace mercator::mips_detail {

//! SplitMix64: a small deterministic generator (the same sequence on every platform).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  //! Uniform in [0, n).
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(next() % n); }
  template <class T>
  void shuffle(std::vector<T>& items) {
    for (std::size_t i = items.size(); i > 1; --i) std::swap(items[i - 1], items[below(i)]);
  }

 private:
  std::uint64_t state_;
};

//! Signed double area of the uv triangle (a, b, c): positive when counter-clockwise.
inline double cross2(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

//! One level of the hierarchy (or the input mesh) as flat arrays over global vertex ids.
struct LevelMesh {
  int num_vertices = 0;             //!< global vertex count (uv array size)
  std::vector<int> tris;            //!< 3 per face, counter-clockwise
  std::vector<double> cot;          //!< 3 per face: cot of the 3D angle at each corner
  std::vector<int> vertices;        //!< the vertices that belong to this level
  std::vector<int> corner_offsets;  //!< CSR over global ids: corners (3 f + k) at each vertex
  std::vector<int> corners;
  std::vector<std::uint8_t> movable;  //!< per global id
  [[nodiscard]] std::size_t num_faces() const { return tris.size() / 3; }
};

//! Builds cotangents and the corner CSR. Faces of (near) zero 3D area get zero cotangents: they
//! carry no energy but are still kept from flipping.
[[nodiscard]] LevelMesh make_level(int num_vertices, std::vector<int> tris,
                                   const std::vector<double>& positions,
                                   const std::vector<std::uint8_t>& on_boundary,
                                   bool free_boundary);

//! E_M of the level (eq. 1.23 via eq. 1.21); +inf when a weighted face is not counter-clockwise.
[[nodiscard]] double level_energy(const LevelMesh& level, const std::vector<Vec2>& uv);
//! Number of faces whose signed uv area is not positive.
[[nodiscard]] std::size_t level_flips(const LevelMesh& level, const std::vector<Vec2>& uv);

//! One sweep of *optimize*: every movable vertex of the level once, in the order given.
void local_sweep(const LevelMesh& level, const std::vector<int>& order, std::vector<Vec2>& uv,
                 int newton_iterations);

//! A sweep order regrouped by colour (beyond the thesis): no two vertices of one colour share a
//! triangle (greedy colouring, vertices taken in the given order and kept in it within each
//! colour), so a colour's vertices can move at the same time.
struct ColoredOrder {
  std::vector<int> vertices;     //!< colour 0's vertices, then colour 1's, ...
  std::vector<int> color_start;  //!< colours + 1 offsets into vertices
};
[[nodiscard]] ColoredOrder color_order(const LevelMesh& level, const std::vector<int>& order);

//! local_sweep in a coloured order, colour by colour, each colour's vertices in parallel (TBB):
//! a vertex's update reads only its ring, which no other vertex of its colour moves, so the
//! result equals local_sweep(level, order.vertices, ...) whatever the threads.
void colored_sweep(const LevelMesh& level, const ColoredOrder& order, std::vector<Vec2>& uv,
                   int newton_iterations);

//! Anderson acceleration (Walker & Ni 2011; for geometry optimization Peng et al. 2018) of the
//! local sweeps on one level, beyond the thesis. A sweep in a fixed vertex order is a fixed-point
//! map G; from the last `depth` differences of G(x) and of the residual f = G(x) - x it mixes
//! x' = G(x_k) - sum_i gamma_i dG_i, with gamma minimizing |f_k - sum_i gamma_i dF_i| (GMRES on
//! the linearized sweep). Smooth error, which plain sweeps remove very slowly (Gauss-Seidel),
//! goes in tens of sweeps instead of thousands.
class AndersonAcceleration {
 public:
  AndersonAcceleration(const LevelMesh& level, int depth);
  //! `start`: the map before the sweep; `uv`: after it, of energy `swept_energy`. Replaces uv by
  //! the mix (damped toward uv by halves) when that flips no triangle and has lower E_M; returns
  //! E_M of uv.
  double accelerate(const std::vector<Vec2>& start, std::vector<Vec2>& uv, double swept_energy);
  //! How many sweeps the mix replaced.
  [[nodiscard]] int accepted() const { return accepted_; }

 private:
  static constexpr double kRegularization = 1e-9;
  static constexpr double kSmallestDamping = 0.125;
  const LevelMesh* level_;
  int depth_;
  std::vector<int> movable_;
  std::vector<Eigen::VectorXd> df_, dg_;  // oldest first
  Eigen::VectorXd last_f_, last_g_;
  std::vector<Vec2> trial_;
  int accepted_ = 0;
};

//! A removed vertex and where to put it back (Fig. 1.34, 1.35): psi(v) = sum tau_k psi(corner_k)
//! with corners[0] the vertex v was collapsed into.
struct CollapseRecord {
  int v = -1;
  int corners[3] = {-1, -1, -1};
  double tau[3] = {0, 0, 0};
};

//! Levels coarsest first; records[i] (i >= 1) reinserts the vertices of level i into level i - 1.
struct Hierarchy {
  std::vector<std::vector<int>> level_tris;
  std::vector<std::vector<CollapseRecord>> records;
  std::size_t rejected = 0;
};

//! Random independent sets of half-edge collapses (thesis 1.3.3), each level keeping topology
//! (link condition, boundary edges only for boundary vertices) and keeping every triangle
//! counter-clockwise in initial_uv, so that the initial map restricted to any level is flip-free.
[[nodiscard]] Hierarchy build_hierarchy(int num_vertices, const std::vector<int>& tris,
                                        const std::vector<double>& positions,
                                        const std::vector<std::uint8_t>& on_boundary,
                                        const std::vector<Vec2>& initial_uv,
                                        std::size_t coarsest_faces, int max_levels, Rng& rng);

//! Puts the vertices of `records` back (Fig. 1.35) into `fine` (the level they belong to). A
//! vertex whose parametric position would flip one of its triangles is moved into the kernel of
//! its one-ring instead; returns how many were.
//! \throw SolverError if no kernel point is found (cannot happen for a flip-free coarse map).
std::size_t reinsert(const LevelMesh& fine, const std::vector<CollapseRecord>& records,
                     std::vector<Vec2>& uv);

//! The Hessian of E_2 = |J|_F^2 / det J (Cor. 1.4) in the entries (a, b, c, d) of the Jacobian
//! J = [a b; c d], det J > 0, in closed form (an isotropic energy's eigensystem, Smith, de Goes &
//! Kim 2019): with the singular values s1 >= s2 of J, the twist and flip directions are
//! eigenvectors of eigenvalues -(s1 - s2)^2 / det^2 and (s1 + s2)^2 / det^2, and on the conformal
//! and anticonformal directions the Hessian is the 2 x 2 Hessian of s1/s2 + s2/s1 in (s1, s2),
//! rotated by 45 degrees. The four directions are orthonormal.
struct JacobianHessian {
  Eigen::Vector4d twist, flip, conformal, anticonformal;
  double twist_value = 0.0, flip_value = 0.0;
  Eigen::Matrix2d scaling;  //!< on (conformal, anticonformal)
  //! The 4 x 4 matrix.
  [[nodiscard]] Eigen::Matrix4d matrix() const;
};
//! `absolute`: every eigenvalue replaced by its absolute value, the positive definite
//! modification that global Newton factors (Chen et al. 2024: on lion-head-loop2 it needs 5 fresh
//! iterations where clamping the negative eigenvalues to 0 needs 6-9).
[[nodiscard]] JacobianHessian jacobian_hessian(double a, double b, double c, double d,
                                               bool absolute);

//! Projected Newton on E_M over all movable vertices (global optimizer).
class GlobalNewton {
 public:
  //! \pre `level` and `positions` outlive the optimizer.
  GlobalNewton(const LevelMesh& level, const std::vector<double>& positions);
  ~GlobalNewton();
  //! Orders and analyzes the Hessian's pattern now (the first iteration does it otherwise):
  //! the hierarchical optimizer prepares the finest level's Newton on the core that its coarse
  //! levels' sweeps leave idle.
  void analyze();
  //! One iteration; returns the new energy (never above the old one).
  double iterate(std::vector<Vec2>& uv);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mercator::mips_detail
