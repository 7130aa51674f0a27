// Shared helpers of the metrics tests: small meshes built in code, a Tutte embedding, and an
// independent per-triangle computation of the distortion with Eigen::JacobiSVD.
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <CGAL/Surface_mesh/IO/OFF.h>
#include <gtest/gtest.h>
#include <Eigen/Dense>
#include <Eigen/SparseLU>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

namespace mercator::testing {

inline SurfaceMesh read_off(const std::filesystem::path& path) {
  SurfaceMesh mesh;
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  EXPECT_TRUE(CGAL::IO::read_OFF(in, mesh)) << path;
  return mesh;
}

inline Vec3 position(const SurfaceMesh& mesh, Vertex v) {
  const Point3& p = mesh.point(v);
  return {p.x(), p.y(), p.z()};
}

//! Corners of face f in the face's halfedge order.
inline std::array<int, 3> corners(const SurfaceMesh& mesh, Face f) {
  std::array<int, 3> c{};
  int i = 0;
  for (Vertex v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) c[i++] = int(v.idx());
  return c;
}

//! A regular grid of (nx+1) x (ny+1) vertices on [0, nx] x [0, ny], each square split in two,
//! mapped to 3D by `lift` (default: the plane z = 0).
inline SurfaceMesh grid_mesh(int nx, int ny, const std::function<Vec3(double, double)>& lift = {}) {
  SurfaceMesh mesh;
  std::vector<Vertex> v;
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const Vec3 p = lift ? lift(i, j) : Vec3(i, j, 0.0);
      v.push_back(mesh.add_vertex(Point3(p.x(), p.y(), p.z())));
    }
  }
  auto id = [&](int i, int j) { return v[j * (nx + 1) + i]; };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      mesh.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      mesh.add_face(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  }
  return mesh;
}

//! The xy coordinates of the vertices.
inline std::vector<Vec2> xy_of(const SurfaceMesh& mesh) {
  std::vector<Vec2> uv(mesh.number_of_vertices());
  for (Vertex v : mesh.vertices()) uv[v.idx()] = position(mesh, v).head<2>();
  return uv;
}

//! A fan: vertex 0 in the middle, vertices 1..m around it, faces (0, k, k+1).
inline SurfaceMesh fan_mesh(int m) {
  SurfaceMesh mesh;
  std::vector<Vertex> v{mesh.add_vertex(Point3(0, 0, 0))};
  for (int k = 0; k < m; ++k) {
    const double t = 2.0 * std::numbers::pi * k / m;
    v.push_back(mesh.add_vertex(Point3(std::cos(t), std::sin(t), 0.1 * std::sin(3 * t))));
  }
  for (int k = 0; k < m; ++k) mesh.add_face(v[0], v[1 + k], v[1 + (k + 1) % m]);
  return mesh;
}

//! Tutte's embedding (uniform weights, boundary on the unit circle, equal spacing) of a disc:
//! bijective by Tutte's theorem (thesis Thm. 1.4 with uniform weights).
inline std::vector<Vec2> tutte_embedding(const SurfaceMesh& mesh) {
  const int n = int(mesh.number_of_vertices());
  std::vector<Vec2> uv(n, Vec2::Zero());
  std::vector<char> fixed(n, 0);
  Halfedge start;
  for (Halfedge h : mesh.halfedges()) {
    if (mesh.is_border(h)) {
      start = h;
      break;
    }
  }
  std::vector<Vertex> loop;
  Halfedge h = start;
  do {
    loop.push_back(mesh.target(h));
    h = mesh.prev(h);  // mesh on the left: counter-clockwise
  } while (h != start);
  for (std::size_t k = 0; k < loop.size(); ++k) {
    const double t = 2.0 * std::numbers::pi * double(k) / double(loop.size());
    uv[loop[k].idx()] = Vec2(std::cos(t), std::sin(t));
    fixed[loop[k].idx()] = 1;
  }
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, 2);
  for (Vertex v : mesh.vertices()) {
    const int i = int(v.idx());
    triplets.emplace_back(i, i, 1.0);
    if (fixed[i]) {
      rhs.row(i) = uv[i].transpose();
      continue;
    }
    const double deg = double(mesh.degree(v));
    for (Vertex w : CGAL::vertices_around_target(mesh.halfedge(v), mesh)) {
      triplets.emplace_back(i, int(w.idx()), -1.0 / deg);
    }
  }
  Eigen::SparseMatrix<double> a(n, n);
  a.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu(a);
  const Eigen::MatrixXd x = lu.solve(rhs);
  for (int i = 0; i < n; ++i) uv[i] = x.row(i).transpose();
  return uv;
}

//! The distortion of one face computed the long way: the explicit 2x2 Jacobian J in an
//! orthonormal frame of the 3D triangle and the 3x2 Jacobian K of the inverse map, both through
//! Eigen::JacobiSVD.
struct ReferenceFace {
  double area_3d = 0, area_uv = 0;  // area_uv signed
  double s1 = 0, s2 = 0;            // singular values of J (s2 unsigned)
  double inv_max = 0, inv_min = 0;  // singular values of K = inverse map uv -> 3D
  double mips_cot = 0;              // eq. 1.21, cotangent form
  double dirichlet_cot = 0;         // Lemma 1.1
};

inline ReferenceFace reference_face(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec2& u0,
                                    const Vec2& u1, const Vec2& u2) {
  ReferenceFace r;
  const Vec3 e1 = p1 - p0, e2 = p2 - p0;
  r.area_3d = 0.5 * e1.cross(e2).norm();
  Eigen::Matrix2d u;
  u.col(0) = u1 - u0;
  u.col(1) = u2 - u0;
  r.area_uv = 0.5 * u.determinant();
  // Orthonormal frame of the triangle's plane, oriented by its corner order.
  const Vec3 a = e1.normalized();
  const Vec3 b = e1.cross(e2).cross(e1).normalized();
  Eigen::Matrix2d x;
  x << e1.dot(a), e2.dot(a), e1.dot(b), e2.dot(b);
  const Eigen::Matrix2d j = u * x.inverse();
  const Eigen::JacobiSVD<Eigen::Matrix2d> svd(j);
  r.s1 = svd.singularValues()(0);
  r.s2 = svd.singularValues()(1);
  Eigen::Matrix<double, 3, 2> p;
  p.col(0) = e1;
  p.col(1) = e2;
  const Eigen::Matrix<double, 3, 2> k = p * u.inverse();
  const Eigen::JacobiSVD<Eigen::Matrix<double, 3, 2>> svd_k(k);
  r.inv_max = svd_k.singularValues()(0);
  r.inv_min = svd_k.singularValues()(1);
  // Angles of the 3D triangle at corners 0, 1, 2 and the uv sides opposite to them.
  const Vec3 q[3] = {p0, p1, p2};
  const Vec2 w[3] = {u0, u1, u2};
  double num = 0.0;
  for (int c = 0; c < 3; ++c) {
    const Vec3 s = q[(c + 1) % 3] - q[c], t = q[(c + 2) % 3] - q[c];
    const double cot = s.dot(t) / s.cross(t).norm();
    num += cot * (w[(c + 2) % 3] - w[(c + 1) % 3]).squaredNorm();
  }
  r.mips_cot = num / (2.0 * std::abs(r.area_uv));
  r.dirichlet_cot = 0.25 * num;
  return r;
}

inline ReferenceFace reference_face(const SurfaceMesh& mesh, const std::vector<Vec2>& uv, Face f) {
  const auto c = corners(mesh, f);
  return reference_face(position(mesh, Vertex(c[0])), position(mesh, Vertex(c[1])),
                        position(mesh, Vertex(c[2])), uv[c[0]], uv[c[1]], uv[c[2]]);
}

//! Relative closeness: |a - b| <= tol * max(1, |b|).
inline ::testing::AssertionResult near_rel(double a, double b, double tol) {
  if (std::abs(a - b) <= tol * std::max(1.0, std::abs(b))) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << a << " vs " << b << " (tol " << tol << " relative)";
}

inline bool sanitized() {
  return std::getenv("MERCATOR_SANITIZED") != nullptr;
}

}  // namespace mercator::testing
