// STL reader, ascii and binary. Binary is recognised by its size (84 + 50 n bytes) even when
// its 80-byte header starts with "solid". Corners are stored per facet, unmerged: build_mesh's
// merge_coincident_vertices option joins them.
#include "io/detail/readers.hpp"
#include "io/detail/text.hpp"

#include <bit>
#include <climits>
#include <cstring>

namespace mercator::io_detail {

namespace {

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

std::string shown(std::string_view token) {
  std::string t(token.substr(0, 40));
  for (char& c : t) {
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
  }
  return "'" + t + "'";
}

float load_float_le(const char* p) {
  std::uint32_t bits;
  std::memcpy(&bits, p, 4);
  if constexpr (std::endian::native == std::endian::big) bits = __builtin_bswap32(bits);
  return std::bit_cast<float>(bits);
}

MeshFileContent parse_stl_binary(std::string_view data, const std::string& name) {
  if (data.size() < 84) {
    fail(name, "truncated: a binary STL needs at least 84 bytes, the file has " +
                   std::to_string(data.size()));
  }
  std::uint32_t n = 0;
  std::memcpy(&n, data.data() + 80, 4);
  if constexpr (std::endian::native == std::endian::big) n = __builtin_bswap32(n);
  const std::size_t available = (data.size() - 84) / 50;
  if (available < n) {
    fail(name, "truncated: header says " + std::to_string(n) + " triangles, file has " +
                   std::to_string(available));
  }
  if (static_cast<std::size_t>(n) * 3 > static_cast<std::size_t>(INT_MAX)) {
    fail(name, "too many triangles: " + std::to_string(n));
  }
  MeshFileContent content;
  if (available > n) {
    content.warnings.push_back(name + ": " +
                               std::to_string(data.size() - 84 - 50 * std::size_t{n}) +
                               " bytes after the last triangle were ignored");
  }
  auto& points = content.soup.points;
  auto& triangles = content.soup.triangles;
  points.reserve(3 * std::size_t{n});
  triangles.reserve(n);
  for (std::uint32_t t = 0; t < n; ++t) {
    const char* record = data.data() + 84 + 50 * std::size_t{t} + 12;  // skip the normal
    const int base = static_cast<int>(points.size());
    for (int c = 0; c < 3; ++c) {
      const double x = load_float_le(record + 12 * c);
      const double y = load_float_le(record + 12 * c + 4);
      const double z = load_float_le(record + 12 * c + 8);
      check_finite(name, points.size(), x, y, z);
      points.emplace_back(x, y, z);
    }
    triangles.push_back({base, base + 1, base + 2});
  }
  return content;
}

MeshFileContent parse_stl_ascii(std::string_view data, const std::string& name) {
  TextScanner in(data, 0);
  MeshFileContent content;
  auto& points = content.soup.points;
  PolygonList polygons;
  points.reserve(data.size() / 60 + 1);
  auto bad = [&](const std::string& what) {
    fail(name, "line " + std::to_string(in.line()) + ": " + what);
  };
  auto expect = [&](std::string_view keyword) {
    const std::string_view t = in.token();
    if (t.empty()) fail(name, "truncated: expected '" + std::string(keyword) + "' at the end");
    if (!iequals(t, keyword)) {
      bad("expected '" + std::string(keyword) + "', found " + shown(t));
    }
  };
  auto number = [&]() {
    const std::string_view t = in.token();
    if (t.empty()) fail(name, "truncated: the file ends inside a facet");
    double value = 0;
    if (!parse_double(t, value)) bad("expected a number, found " + shown(t));
    return value;
  };
  expect("solid");
  in.rest_of_line();  // the solid's name
  std::size_t facets = 0;
  while (true) {
    const std::string_view t = in.token();
    if (t.empty()) {
      fail(name, "truncated: the file ends after " + std::to_string(facets) + " facets" +
                     " without 'endsolid'");
    }
    if (iequals(t, "endsolid")) {
      in.rest_of_line();
      const std::string_view next = in.token();
      if (next.empty()) break;
      if (!iequals(next, "solid"))
        bad("expected 'solid' or the end of the file, found " + shown(next));
      in.rest_of_line();
      continue;
    }
    if (!iequals(t, "facet")) bad("expected 'facet' or 'endsolid', found " + shown(t));
    expect("normal");
    for (int k = 0; k < 3; ++k) (void)number();
    expect("outer");
    expect("loop");
    std::size_t corners = 0;
    while (true) {
      const std::string_view v = in.token();
      if (v.empty()) fail(name, "truncated: the file ends inside facet " + std::to_string(facets));
      if (iequals(v, "endloop")) break;
      if (!iequals(v, "vertex")) bad("expected 'vertex' or 'endloop', found " + shown(v));
      const double x = number(), y = number(), z = number();
      check_finite(name, points.size(), x, y, z);
      if (points.size() >= static_cast<std::size_t>(INT_MAX)) fail(name, "too many vertices");
      polygons.corners.push_back(static_cast<int>(points.size()));
      points.emplace_back(x, y, z);
      ++corners;
    }
    if (corners < 3) {
      bad("facet " + std::to_string(facets) + " has " + std::to_string(corners) +
          " corners; a facet needs at least 3");
    }
    expect("endfacet");
    polygons.close_polygon();
    ++facets;
  }
  triangulate_all(polygons, content);
  return content;
}

}  // namespace

MeshFileContent parse_stl(std::string_view data, const std::string& name) {
  if (data.empty()) fail(name, "empty file");
  bool binary = true;
  std::size_t first = 0;
  while (first < data.size() && is_space(data[first])) ++first;
  if (data.size() - first >= 5 && iequals(data.substr(first, 5), "solid")) {
    // Many binary files start with "solid" too: trust the size when it matches exactly.
    // An ascii file is text: a control byte in its first kilobyte means binary.
    binary = false;
    for (std::size_t i = 0; i < std::min<std::size_t>(data.size(), 1024); ++i) {
      const auto c = static_cast<unsigned char>(data[i]);
      if (c < 32 && !is_space(static_cast<char>(c))) binary = true;
    }
    if (!binary && data.size() >= 84) {
      std::uint32_t n = 0;
      std::memcpy(&n, data.data() + 80, 4);
      if constexpr (std::endian::native == std::endian::big) n = __builtin_bswap32(n);
      if (data.size() == 84 + 50 * std::size_t{n}) binary = true;
    }
  }
  return binary ? parse_stl_binary(data, name) : parse_stl_ascii(data, name);
}

}  // namespace mercator::io_detail
