//! \file readers.hpp
//! Internal: the per-format parsers behind read_mesh_file, polygon triangulation and the PLY
//! header shared with the point-cloud reader.
#pragma once

#include <mercator/io/mesh_io.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace mercator::io_detail {

//! Polygons as read, before triangulation: corners of polygon i are
//! corners[offsets[i] .. offsets[i+1]).
struct PolygonList {
  std::vector<int> corners;
  std::vector<std::size_t> offsets{0};
  [[nodiscard]] std::size_t size() const { return offsets.size() - 1; }
  void close_polygon() { offsets.push_back(corners.size()); }
};

//! Appends the n-2 triangles of a simple polygon with n >= 3 corners, by ear clipping in the
//! polygon's best-fit (Newell) plane; keeps the polygon's orientation. Degenerate or
//! self-intersecting polygons still give n-2 triangles (the remainder is fanned).
void triangulate_polygon(std::span<const int> polygon, const std::vector<Point3>& points,
                         std::vector<std::array<int, 3>>& triangles);

//! Moves the polygons into content.soup.triangles (indices must already be in range),
//! counting the ones with more than three corners.
void triangulate_all(const PolygonList& polygons, MeshFileContent& content);

//! Throws "name: vertex i has a non-finite coordinate" unless x, y, z are finite.
void check_finite(const std::string& name, std::size_t vertex, double x, double y, double z);

MeshFileContent parse_off(std::string_view data, const std::string& name);
MeshFileContent parse_obj(std::string_view data, const std::string& name);
MeshFileContent parse_ply(std::string_view data, const std::string& name);
MeshFileContent parse_stl(std::string_view data, const std::string& name);

// ------------------------------------------------------------------------------------ PLY

enum class PlyType : std::uint8_t { i8, u8, i16, u16, i32, u32, f32, f64 };
enum class PlyEncoding : std::uint8_t { ascii, binary_le, binary_be };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::f32;
  bool is_list = false;
  PlyType count_type = PlyType::u8;  //!< for lists
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::ascii;
  std::vector<PlyElement> elements;
  std::size_t data_offset = 0;  //!< first byte after "end_header\n"
};

//! \throw InputError naming the file on a malformed header.
PlyHeader parse_ply_header(std::string_view data, const std::string& name);

//! Reads the values of PLY elements one by one, ascii or binary, with bounds checks.
class PlyReader {
 public:
  PlyReader(std::string_view data, const PlyHeader& header, const std::string& name);
  //! A scalar as double (ints converted exactly up to 2^53).
  double read_real(PlyType type);
  //! A scalar as integer; \throw InputError for a non-integral float value.
  long long read_int(PlyType type);
  //! Skips one property (a scalar or a whole list).
  void skip(const PlyProperty& property);
  //! Throws "name: truncated: header says N <element>s, file has k" when the data ran out.
  [[noreturn]] void truncated(const PlyElement& element, std::size_t read) const;
  [[nodiscard]] bool ok() const { return ok_; }
  [[nodiscard]] std::size_t remaining() const;
  [[nodiscard]] bool binary() const { return encoding_ != PlyEncoding::ascii; }

 private:
  std::string_view data_;
  std::size_t pos_;
  PlyEncoding encoding_;
  const std::string& name_;
  bool ok_ = true;  //!< false once a read ran past the data or met a malformed token
};

[[nodiscard]] std::size_t ply_type_size(PlyType type);

}  // namespace mercator::io_detail
