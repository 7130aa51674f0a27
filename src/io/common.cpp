// Shared pieces of the readers: file loading, messages, polygon triangulation.
#include "io/detail/readers.hpp"
#include "io/detail/text.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <system_error>

namespace mercator::io_detail {

FileBytes read_file_bytes(const std::filesystem::path& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    throw IOError(path.string() + ": no such file");
  }
  if (std::filesystem::is_directory(status)) {
    throw IOError(path.string() + ": is a directory, not a file");
  }
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"),
                                                       &std::fclose);
  if (!file) {
    throw IOError(path.string() + ": cannot open: " + std::strerror(errno));
  }
  // Read straight into the buffer when the size is known (one copy); a file that grows, or whose
  // size is unknown (a pipe), doubles the buffer as it is read.
  std::size_t expected = 0;
  if (std::fseek(file.get(), 0, SEEK_END) == 0) {
    const long size = std::ftell(file.get());
    std::fseek(file.get(), 0, SEEK_SET);
    if (size > 0) expected = static_cast<std::size_t>(size);
  }
  FileBytes bytes(expected + 1);  // the extra byte tells the end from a file that grew
  std::size_t size = 0;
  while (true) {
    size += std::fread(bytes.data() + size, 1, bytes.capacity() - size, file.get());
    if (size < bytes.capacity()) break;
    FileBytes larger(2 * bytes.capacity() + (std::size_t{1} << 16));
    std::memcpy(larger.data(), bytes.data(), size);
    bytes = std::move(larger);
  }
  if (std::ferror(file.get())) {
    throw IOError(path.string() + ": read failed: " + std::strerror(errno));
  }
  bytes.set_size(size);
  return bytes;
}

void fail(const std::string& name, const std::string& what) {
  throw InputError(name + ": " + what);
}

std::size_t line_of(std::string_view text, std::size_t pos) {
  pos = std::min(pos, text.size());
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + pos, '\n'));
}

std::string to_lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

void check_finite(const std::string& name, std::size_t vertex, double x, double y, double z) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
    fail(name, "vertex " + std::to_string(vertex) + " has a non-finite coordinate (NaN or Inf)");
  }
}

namespace {

// Polygons with more corners than this are fanned: ear clipping is quadratic in the corner count.
constexpr std::size_t kMaxEarClippingCorners = 512;

struct Vec2d {
  double x, y;
};

double cross(const Vec2d& a, const Vec2d& b, const Vec2d& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// p strictly inside or on the edges of the counter-clockwise triangle abc.
bool in_triangle(const Vec2d& p, const Vec2d& a, const Vec2d& b, const Vec2d& c) {
  return cross(a, b, p) >= 0 && cross(b, c, p) >= 0 && cross(c, a, p) >= 0;
}

}  // namespace

void triangulate_polygon(std::span<const int> polygon, const std::vector<Point3>& points,
                         std::vector<std::array<int, 3>>& triangles) {
  const std::size_t n = polygon.size();
  if (n < 3) return;
  if (n == 3) {
    triangles.push_back({polygon[0], polygon[1], polygon[2]});
    return;
  }
  auto fan = [&](std::span<const int> corners) {
    for (std::size_t i = 1; i + 1 < corners.size(); ++i) {
      triangles.push_back({corners[0], corners[i], corners[i + 1]});
    }
  };
  if (n > kMaxEarClippingCorners) {
    fan(polygon);
    return;
  }
  // Best-fit plane normal by Newell's method; project onto two axes orthogonal to it, so that
  // the polygon is counter-clockwise in the projection.
  double nx = 0, ny = 0, nz = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Point3& p = points[static_cast<std::size_t>(polygon[i])];
    const Point3& q = points[static_cast<std::size_t>(polygon[(i + 1) % n])];
    nx += (p.y() - q.y()) * (p.z() + q.z());
    ny += (p.z() - q.z()) * (p.x() + q.x());
    nz += (p.x() - q.x()) * (p.y() + q.y());
  }
  const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
  if (!(len > 0) || !std::isfinite(len)) {
    fan(polygon);
    return;
  }
  nx /= len, ny /= len, nz /= len;
  // u: any unit vector orthogonal to n; v = n x u.
  double ux, uy, uz;
  if (std::abs(nx) < 0.9) {
    ux = 0, uy = nz, uz = -ny;  // n x e_x, up to sign
  } else {
    ux = -nz, uy = 0, uz = nx;  // e_y x n
  }
  const double ul = std::sqrt(ux * ux + uy * uy + uz * uz);
  ux /= ul, uy /= ul, uz /= ul;
  const double vx = ny * uz - nz * uy, vy = nz * ux - nx * uz, vz = nx * uy - ny * ux;

  thread_local std::vector<Vec2d> xy;
  thread_local std::vector<int> remaining;  // positions into polygon
  xy.resize(n);
  remaining.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Point3& p = points[static_cast<std::size_t>(polygon[i])];
    xy[i] = {p.x() * ux + p.y() * uy + p.z() * uz, p.x() * vx + p.y() * vy + p.z() * vz};
    remaining[i] = static_cast<int>(i);
  }
  std::size_t m = n;
  std::size_t i = 0;       // candidate ear: remaining[i]
  std::size_t misses = 0;  // consecutive candidates that were not ears
  while (m > 3) {
    const int a = remaining[(i + m - 1) % m], b = remaining[i], c = remaining[(i + 1) % m];
    bool ear = cross(xy[a], xy[b], xy[c]) > 0;
    if (ear) {
      for (std::size_t k = 0; k < m && ear; ++k) {
        const int p = remaining[k];
        if (p == a || p == b || p == c) continue;
        if (in_triangle(xy[p], xy[a], xy[b], xy[c])) ear = false;
      }
    }
    if (ear || misses >= m) {  // no ear left (degenerate polygon): clip anyway
      triangles.push_back({polygon[a], polygon[b], polygon[c]});
      remaining.erase(remaining.begin() + static_cast<std::ptrdiff_t>(i));
      --m;
      if (i >= m) i = 0;
      misses = 0;
    } else {
      i = (i + 1) % m;
      ++misses;
    }
  }
  triangles.push_back({polygon[remaining[0]], polygon[remaining[1]], polygon[remaining[2]]});
}

void triangulate_all(const PolygonList& polygons, MeshFileContent& content) {
  auto& triangles = content.soup.triangles;
  triangles.reserve(triangles.size() + polygons.corners.size() / 3);
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    const std::size_t begin = polygons.offsets[f], end = polygons.offsets[f + 1];
    const std::span<const int> corners(polygons.corners.data() + begin, end - begin);
    if (corners.size() > 3) ++content.polygons_triangulated;
    triangulate_polygon(corners, content.soup.points, triangles);
  }
}

}  // namespace mercator::io_detail
