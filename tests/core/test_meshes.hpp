// Small procedural meshes for the core tests, built with CGAL's own add_face (independent of
// build_mesh), and a minimal OFF reader for the shared meshes (independent of the io module).
#pragma once

#include <mercator/core/polygon_soup.hpp>
#include <mercator/core/surface_mesh.hpp>

#include "test_data.hpp"

#include <array>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace mercator::testing {

//! Builds a mesh with CGAL's Surface_mesh::add_face; throws if CGAL rejects a face.
inline SurfaceMesh mesh_from(const PolygonSoup& soup) {
  SurfaceMesh m;
  for (const Point3& p : soup.points) m.add_vertex(p);
  for (const auto& t : soup.triangles) {
    const Face f = m.add_face(Vertex(t[0]), Vertex(t[1]), Vertex(t[2]));
    if (f == m.null_face()) throw std::runtime_error("CGAL rejected a test face");
  }
  return m;
}

inline PolygonSoup tetrahedron_soup() {
  PolygonSoup s;
  s.points = {Point3(0, 0, 0), Point3(1, 0, 0), Point3(0, 1, 0), Point3(0, 0, 1)};
  // outward orientation
  s.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  return s;
}

inline PolygonSoup cube_soup() {
  PolygonSoup s;
  for (int i = 0; i < 8; ++i) s.points.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  // quads with outward normals, split along one diagonal
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    s.triangles.push_back({q[0], q[1], q[2]});
    s.triangles.push_back({q[0], q[2], q[3]});
  }
  return s;
}

//! A planar nx x ny grid of rectangles (each split in two) over [0, nx*dx] x [0, ny*dy] in z = 0,
//! counter-clockwise seen from +z. Vertex (i, j) has index j * (nx + 1) + i.
inline PolygonSoup grid_soup(int nx, int ny, double dx = 1.0, double dy = 1.0) {
  PolygonSoup s;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) s.points.emplace_back(i * dx, j * dy, 0.0);
  auto id = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      s.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      s.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return s;
}

//! A planar annulus between radii r0 < r1 with `rings` rings of `sectors` quads, z = 0,
//! counter-clockwise seen from +z. Vertex (ring k, sector i) has index k * sectors + i.
inline PolygonSoup annulus_soup(int rings, int sectors, double r0 = 1.0, double r1 = 2.0) {
  PolygonSoup s;
  for (int k = 0; k <= rings; ++k) {
    const double r = r0 + (r1 - r0) * k / rings;
    for (int i = 0; i < sectors; ++i) {
      const double a = 2.0 * std::numbers::pi * i / sectors;
      s.points.emplace_back(r * std::cos(a), r * std::sin(a), 0.0);
    }
  }
  auto id = [&](int k, int i) { return k * sectors + (i % sectors); };
  for (int k = 0; k < rings; ++k)
    for (int i = 0; i < sectors; ++i) {
      s.triangles.push_back({id(k, i), id(k + 1, i + 1), id(k, i + 1)});
      s.triangles.push_back({id(k, i), id(k + 1, i), id(k + 1, i + 1)});
    }
  return s;
}

//! A torus (radii R > r) as an n x m grid wrapped in both directions, consistently oriented.
inline PolygonSoup torus_soup(int n, int m, double R = 3.0, double r = 1.0) {
  PolygonSoup s;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      const double u = 2.0 * std::numbers::pi * i / n, v = 2.0 * std::numbers::pi * j / m;
      s.points.emplace_back((R + r * std::cos(v)) * std::cos(u),
                            (R + r * std::cos(v)) * std::sin(u), r * std::sin(v));
    }
  auto id = [&](int i, int j) { return (j % m) * n + (i % n); };
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      s.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      s.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return s;
}

//! Reads a triangle OFF file (the shared meshes: '#' comments, optional face colours).
inline PolygonSoup read_off_soup(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
  }
  if (lines.empty() || lines[0].substr(0, 3) != "OFF")
    throw std::runtime_error(path + " is not an OFF file");
  std::size_t next = 1;
  std::istringstream header(lines[0].size() > 3 ? lines[0].substr(3) : lines[next++]);
  std::size_t nv = 0, nf = 0;
  header >> nv >> nf;
  if (lines.size() < next + nv + nf) throw std::runtime_error(path + " is truncated");
  PolygonSoup s;
  s.points.reserve(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    std::istringstream ls(lines[next++]);
    double x, y, z;
    ls >> x >> y >> z;
    s.points.emplace_back(x, y, z);
  }
  for (std::size_t f = 0; f < nf; ++f) {
    std::istringstream ls(lines[next++]);
    int k = 0;
    std::array<int, 3> t{};
    ls >> k >> t[0] >> t[1] >> t[2];
    if (k != 3 || !ls) throw std::runtime_error(path + " has a face that is not a triangle");
    s.triangles.push_back(t);
  }
  return s;
}

}  // namespace mercator::testing
