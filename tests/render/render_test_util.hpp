// Helpers for the render tests: read PNG pixels back, simple procedural meshes.
#pragma once

#include <mercator/core/surface_mesh.hpp>
#include <mercator/render/colormap.hpp>

#include <cairo.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

namespace mercator::testing {

struct Pixel {
  int r = 0, g = 0, b = 0;
};

//! A PNG decoded by cairo (independently of how it was written).
class PngImage {
 public:
  explicit PngImage(const std::filesystem::path& path) {
    surface_ = cairo_image_surface_create_from_png(path.c_str());
    if (cairo_surface_status(surface_) != CAIRO_STATUS_SUCCESS) {
      cairo_surface_destroy(surface_);
      throw std::runtime_error("cannot read PNG " + path.string());
    }
    cairo_surface_flush(surface_);
  }
  ~PngImage() { cairo_surface_destroy(surface_); }
  PngImage(const PngImage&) = delete;
  PngImage& operator=(const PngImage&) = delete;

  [[nodiscard]] int width() const { return cairo_image_surface_get_width(surface_); }
  [[nodiscard]] int height() const { return cairo_image_surface_get_height(surface_); }
  [[nodiscard]] Pixel at(int x, int y) const {
    const unsigned char* row =
        cairo_image_surface_get_data(surface_) + y * cairo_image_surface_get_stride(surface_);
    const std::uint32_t v = reinterpret_cast<const std::uint32_t*>(row)[x];
    return {static_cast<int>((v >> 16) & 0xff), static_cast<int>((v >> 8) & 0xff),
            static_cast<int>(v & 0xff)};
  }

 private:
  cairo_surface_t* surface_ = nullptr;
};

inline Pixel to_pixel(const Rgb& c) {
  return {static_cast<int>(std::lround(255 * c.r)), static_cast<int>(std::lround(255 * c.g)),
          static_cast<int>(std::lround(255 * c.b))};
}

inline int distance(const Pixel& a, const Pixel& b) {
  return std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
}

inline bool is_white(const Pixel& p) {
  return p.r == 255 && p.g == 255 && p.b == 255;
}

inline std::string read_all(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_all(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

inline std::vector<std::string> folder_entries(const std::filesystem::path& folder) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(folder)) {
    names.push_back(e.path().filename().string());
  }
  return names;
}

//! An n x n grid of unit squares over [0, n]^2 (z = 0), each split into two counter-clockwise
//! triangles; uv = (x, y) / n.
struct Grid {
  SurfaceMesh mesh;
  std::vector<Vec2> uv;
};
inline Grid make_grid(int n) {
  Grid g;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      g.mesh.add_vertex(Point3(i, j, 0));
      g.uv.emplace_back(static_cast<double>(i) / n, static_cast<double>(j) / n);
    }
  }
  auto v = [n](int i, int j) { return Vertex(static_cast<Vertex::size_type>(j * (n + 1) + i)); };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      g.mesh.add_face(v(i, j), v(i + 1, j), v(i + 1, j + 1));
      g.mesh.add_face(v(i, j), v(i + 1, j + 1), v(i, j + 1));
    }
  }
  return g;
}

}  // namespace mercator::testing
