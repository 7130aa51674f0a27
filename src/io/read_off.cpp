// OFF reader (Geomview Object File Format: OFF, COFF, NOFF, CNOFF, STOFF headers).
#include "io/detail/readers.hpp"
#include "io/detail/text.hpp"

#include <climits>

namespace mercator::io_detail {

namespace {

std::string found(std::string_view token) {
  std::string t(token.substr(0, 40));
  for (char& c : t) {
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
  }
  return "'" + t + "'";
}

}  // namespace

MeshFileContent parse_off(std::string_view data, const std::string& name) {
  TextScanner in(data);
  if (!in.skip_space()) fail(name, "empty file");
  const std::size_t header_pos = in.position();
  std::string_view keyword = in.token();
  long long counts[3] = {0, 0, 0};
  int have = 0;
  if (keyword.size() >= 3 && keyword.substr(keyword.size() - 3) == "OFF") {
    const std::string_view prefix = keyword.substr(0, keyword.size() - 3);
    for (char c : prefix) {
      if (c == '4' || c == 'n') {
        fail(name, "unsupported OFF variant '" + std::string(keyword) +
                       "': only 3D vertices are supported");
      }
      if (c != 'S' && c != 'T' && c != 'C' && c != 'N') {
        fail(name, "not an OFF file: header " + found(keyword));
      }
    }
    // "OFF BINARY" is not supported; counts may follow on the same line.
    const std::size_t after = in.position();
    const std::string_view next = in.line_token();
    if (next == "BINARY") fail(name, "binary OFF is not supported; convert it to ascii OFF or PLY");
    in.set_position(after);
  } else if (parse_int(keyword, counts[0])) {
    have = 1;  // header keyword omitted
  } else {
    fail(name, "not an OFF file: expected 'OFF' at line " +
                   std::to_string(line_of(data, header_pos)) + ", found " + found(keyword));
  }
  for (; have < 2; ++have) {
    const std::string_view t = in.token();
    if (t.empty()) fail(name, "truncated: the header has no vertex and face counts");
    if (!parse_int(t, counts[have])) {
      fail(name, "line " + std::to_string(in.line()) + ": expected a count, found " + found(t));
    }
  }
  in.rest_of_line();  // the edge count, ignored
  const long long nv = counts[0], nf = counts[1];
  if (nv < 0 || nf < 0) {
    fail(name, "negative counts in the header: " + std::to_string(nv) + " vertices, " +
                   std::to_string(nf) + " faces");
  }
  if (nv > INT_MAX || nf > INT_MAX) {
    fail(name, "the header says " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                   " faces; at most " + std::to_string(INT_MAX) + " are supported");
  }

  MeshFileContent content;
  auto& points = content.soup.points;
  // Never trust the counts for allocation: a vertex takes at least 6 bytes ("0 0 0\n").
  points.reserve(std::min<std::size_t>(static_cast<std::size_t>(nv), in.remaining() / 6 + 1));
  for (long long i = 0; i < nv; ++i) {
    double xyz[3];
    for (double& c : xyz) {
      const std::string_view t = in.token();
      if (t.empty()) {
        fail(name, "truncated: header says " + std::to_string(nv) + " vertices, file has " +
                       std::to_string(i));
      }
      if (!parse_double(t, c)) {
        fail(name, "line " + std::to_string(in.line()) + ": vertex " + std::to_string(i) +
                       ": expected a coordinate, found " + found(t));
      }
    }
    check_finite(name, static_cast<std::size_t>(i), xyz[0], xyz[1], xyz[2]);
    points.emplace_back(xyz[0], xyz[1], xyz[2]);
    in.rest_of_line();  // normals, colours, texture coordinates
  }

  PolygonList polygons;
  polygons.offsets.reserve(std::min<std::size_t>(static_cast<std::size_t>(nf), in.remaining() / 8) +
                           1);
  polygons.corners.reserve(
      std::min<std::size_t>(3 * static_cast<std::size_t>(nf), in.remaining() / 2));
  for (long long f = 0; f < nf; ++f) {
    const std::string_view t = in.token();
    if (t.empty()) {
      fail(name, "truncated: header says " + std::to_string(nf) + " faces, file has " +
                     std::to_string(f));
    }
    long long k = 0;
    if (!parse_int(t, k)) {
      fail(name, "line " + std::to_string(in.line()) + ": face " + std::to_string(f) +
                     ": expected a corner count, found " + found(t));
    }
    if (k < 3) {
      fail(name, "line " + std::to_string(in.line()) + ": face " + std::to_string(f) + " has " +
                     std::to_string(k) + " corners; a face needs at least 3");
    }
    for (long long c = 0; c < k; ++c) {
      const std::string_view ti = in.token();
      if (ti.empty()) {
        fail(name, "truncated: face " + std::to_string(f) + " lists " + std::to_string(c) +
                       " of its " + std::to_string(k) + " corners (header says " +
                       std::to_string(nf) + " faces)");
      }
      long long v = 0;
      if (!parse_int(ti, v)) {
        fail(name, "line " + std::to_string(in.line()) + ": face " + std::to_string(f) +
                       ": expected a vertex index, found " + found(ti));
      }
      if (v < 0 || v >= nv) {
        fail(name, "face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                       ", but the file has " + std::to_string(nv) + " vertices");
      }
      polygons.corners.push_back(static_cast<int>(v));
    }
    polygons.close_polygon();
    in.rest_of_line();  // face colours
  }
  triangulate_all(polygons, content);
  return content;
}

}  // namespace mercator::io_detail
