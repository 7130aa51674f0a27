// Procedural meshes and helpers for the param tests: planar domains (jittered grids, an L-shape),
// the thesis examples of Figs. 1.11 and 1.13, rigid-motion comparison, the shared disc meshes.
#pragma once

#include <mercator/core/surface_mesh.hpp>
#include <mercator/io/mesh_io.hpp>

#include <test_data.hpp>

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace mercator::testing {

inline SurfaceMesh make_mesh(const std::vector<Vec3>& points,
                             const std::vector<std::array<int, 3>>& triangles) {
  SurfaceMesh m;
  for (const Vec3& p : points) m.add_vertex(Point3(p.x(), p.y(), p.z()));
  for (const auto& t : triangles)
    if (m.add_face(Vertex(t[0]), Vertex(t[1]), Vertex(t[2])) == m.null_face())
      throw std::runtime_error("CGAL rejected a test face");
  return m;
}

struct PlanarMesh {
  std::vector<Vec3> points;  // z = 0
  std::vector<std::array<int, 3>> triangles;
};

//! nx x ny grid over [0,1]^2 (or [0, nx/ny] ...), interior vertices jittered by up to `jitter`
//! cells, diagonals chosen at random: a "random-ish" planar triangulation, counter-clockwise.
//! Cells (i, j) with skip(i, j) true are left out (for the L-shape).
template <typename Skip>
PlanarMesh jittered_grid(int nx, int ny, double jitter, unsigned seed, Skip skip) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  std::bernoulli_distribution coin(0.5);
  PlanarMesh m;
  const double h = 1.0 / ny;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const bool interior = i > 0 && j > 0 && i < nx && j < ny;
      m.points.emplace_back(i * h + (interior ? u(rng) * h : 0.0),
                            j * h + (interior ? u(rng) * h : 0.0), 0.0);
    }
  auto id = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      if (skip(i, j)) continue;
      if (coin(rng)) {
        m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      } else {
        m.triangles.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
        m.triangles.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      }
    }
  // drop vertices no triangle uses (cells skipped), keeping the order of the others
  std::vector<int> used(m.points.size(), -1);
  for (const auto& t : m.triangles)
    for (int c : t) used[c] = 0;
  PlanarMesh out;
  for (std::size_t i = 0; i < used.size(); ++i)
    if (used[i] == 0) {
      used[i] = static_cast<int>(out.points.size());
      out.points.push_back(m.points[i]);
    }
  for (auto& t : m.triangles)
    for (int& c : t) c = used[c];
  out.triangles = m.triangles;
  return out;
}

inline PlanarMesh jittered_square(int n, unsigned seed) {
  return jittered_grid(n, n, 0.2, seed, [](int, int) { return false; });
}

//! L-shaped (non-convex) planar domain: a 2n x 2n grid without its upper right n x n block.
inline PlanarMesh l_shape(int n, unsigned seed) {
  return jittered_grid(2 * n, 2 * n, 0.2, seed, [n](int i, int j) { return i >= n && j >= n; });
}

//! Applies a rotation (and translation) to the z = 0 points, putting the plane somewhere in 3D.
inline std::vector<Vec3> rotated_into_3d(const std::vector<Vec3>& points) {
  const Eigen::Matrix3d r =
      (Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()) * Eigen::AngleAxisd(-0.4, Vec3::UnitX()))
          .toRotationMatrix();
  std::vector<Vec3> out;
  for (const Vec3& p : points) out.push_back(r * p + Vec3(0.3, -1.2, 2.0));
  return out;
}

//! Largest distance between uv and the best rigid motion (rotation + translation, no reflection)
//! of the reference points (x, y of `ref`).
inline double rigid_distance(const std::vector<Vec2>& uv, const std::vector<Vec3>& ref) {
  Vec2 cu = Vec2::Zero(), cr = Vec2::Zero();
  for (std::size_t i = 0; i < uv.size(); ++i) {
    cu += uv[i];
    cr += ref[i].head<2>();
  }
  cu /= static_cast<double>(uv.size());
  cr /= static_cast<double>(uv.size());
  double dot = 0, cross = 0;
  for (std::size_t i = 0; i < uv.size(); ++i) {
    const Vec2 a = ref[i].head<2>() - cr, b = uv[i] - cu;
    dot += a.dot(b);
    cross += a.x() * b.y() - a.y() * b.x();
  }
  const double angle = std::atan2(cross, dot);
  const Eigen::Matrix2d rot = Eigen::Rotation2Dd(angle).toRotationMatrix();
  double worst = 0;
  for (std::size_t i = 0; i < uv.size(); ++i)
    worst = std::max(worst, (rot * (ref[i].head<2>() - cr) + cu - uv[i]).norm());
  return worst;
}

//! Fig. 1.11: v = (2, 0, 1) over the square w1..w4 = (+-1, +-1, 0); faces [v, w_i, w_i+1].
//! Vertex 0 is v, 1..4 are w1..w4.
inline SurfaceMesh figure_1_11() {
  return make_mesh({{2, 0, 1}, {-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}},
                   {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 1}});
}

//! Fig. 1.13: v = (1/2, 1/2) over the unit square w1..w4; vertex 0 is v, 1..4 are w1..w4.
inline SurfaceMesh figure_1_13() {
  return make_mesh({{0.5, 0.5, 0}, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}},
                   {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 1}});
}

inline SurfaceMesh load(const std::string& name) {
  return read_mesh(mesh_path(name)).mesh;
}

//! The disc meshes of ../shared/data (README: one boundary loop, genus 0).
inline const std::vector<std::string>& disc_meshes() {
  static const std::vector<std::string> names{"lion-head.off", "mesh_with_border.off",
                                              "mushroom.off",  "nefertiti.off",
                                              "patch-01.off",  "three_peaks.off"};
  return names;
}

inline bool sanitized() {
  return std::getenv("MERCATOR_SANITIZED") != nullptr;
}

}  // namespace mercator::testing
