// Point clouds: XYZ (3 or 6 columns), PWN (6 columns), PLY vertices with optional normals.
#include <mercator/core/atomic_file.hpp>
#include <mercator/error.hpp>
#include <mercator/io/point_cloud_io.hpp>

#include "io/detail/readers.hpp"
#include "io/detail/text.hpp"
#include "io/detail/writer.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>

namespace mercator {

namespace {

using io_detail::fail;

enum class CloudFormat { xyz, pwn, ply };

CloudFormat cloud_format(const std::filesystem::path& path) {
  const std::string ext = io_detail::to_lower(path.extension().string());
  if (ext == ".xyz") return CloudFormat::xyz;
  if (ext == ".pwn") return CloudFormat::pwn;
  if (ext == ".ply") return CloudFormat::ply;
  throw InputError(path.string() + ": unknown point cloud format '" + ext +
                   "'; use .xyz, .pwn or .ply");
}

//! One piece of an XYZ/PWN text; `columns` receives its lines' column count (0: no lines).
//! allow_empty: a piece of blank lines and comments only is no error.
PointCloud parse_xyz_piece(std::string_view data, const std::string& name, bool need_normals,
                           int& columns, bool allow_empty) {
  PointCloud cloud;
  io_detail::TextScanner in(data);
  cloud.points.reserve(data.size() / 24 + 1);
  columns = 0;
  std::size_t first_line = 0;
  std::size_t line = 1, counted_to = 0;  // line numbers counted incrementally
  while (in.skip_space()) {
    line += static_cast<std::size_t>(
        std::count(data.begin() + static_cast<std::ptrdiff_t>(counted_to),
                   data.begin() + static_cast<std::ptrdiff_t>(in.position()), '\n'));
    counted_to = in.position();
    double value[6];
    int k = 0;
    for (std::string_view t = in.line_token(); !t.empty(); t = in.line_token()) {
      if (k == 6) {
        fail(name, "line " + std::to_string(line) +
                       ": more than 6 columns; expected x y z or x y z nx ny nz");
      }
      if (!io_detail::parse_double(t, value[k])) {
        fail(name, "line " + std::to_string(line) + ": expected a number, found '" +
                       std::string(t.substr(0, 40)) + "'");
      }
      if (!std::isfinite(value[k])) {
        fail(name, "line " + std::to_string(line) + ": non-finite value (NaN or Inf)");
      }
      ++k;
    }
    in.rest_of_line();
    if (k != 3 && k != 6) {
      fail(name, "line " + std::to_string(line) + ": " + std::to_string(k) +
                     " columns; expected x y z or x y z nx ny nz");
    }
    if (columns == 0) {
      columns = k;
      first_line = line;
      if (need_normals && k != 6) {
        fail(name, "line " + std::to_string(line) + ": a PWN file needs 6 columns x y z nx ny nz");
      }
    } else if (k != columns) {
      fail(name, "line " + std::to_string(line) + " has " + std::to_string(k) + " columns, line " +
                     std::to_string(first_line) + " has " + std::to_string(columns) +
                     "; all lines need the same");
    }
    cloud.points.emplace_back(value[0], value[1], value[2]);
    if (k == 6) cloud.normals.emplace_back(value[3], value[4], value[5]);
  }
  if (cloud.points.empty() && !allow_empty) fail(name, "no points in the file");
  return cloud;
}

//! Texts of this many bytes or more are parsed in pieces in parallel (about 20 000 lines).
constexpr std::size_t kXyzPiece = std::size_t{1} << 20;

//! XYZ/PWN: pieces of about kXyzPiece bytes, cut after a newline, parsed in parallel and joined
//! in order. An error in any piece, or pieces with different column counts, is reported by
//! parsing the whole text again in one piece: the same message with the file's line numbers.
PointCloud parse_xyz(std::string_view data, const std::string& name, bool need_normals) {
  int columns = 0;
  if (data.size() < 2 * kXyzPiece) return parse_xyz_piece(data, name, need_normals, columns, false);
  std::vector<std::string_view> pieces;
  for (std::size_t begin = 0; begin < data.size();) {
    const std::size_t nl = data.find('\n', std::min(begin + kXyzPiece, data.size() - 1));
    const std::size_t end = nl == std::string_view::npos ? data.size() : nl + 1;
    pieces.push_back(data.substr(begin, end - begin));
    begin = end;
  }
  std::vector<PointCloud> parts(pieces.size());
  std::vector<int> piece_columns(pieces.size(), 0);
  std::atomic<bool> failed = false;
  tbb::parallel_for(std::size_t{0}, pieces.size(), [&](std::size_t i) {
    try {
      parts[i] = parse_xyz_piece(pieces[i], name, need_normals, piece_columns[i], true);
    } catch (const InputError&) {
      failed = true;
    }
  });
  for (const int c : piece_columns) {
    if (c != 0 && columns != 0 && c != columns) failed = true;
    if (c != 0) columns = c;
  }
  if (failed || columns == 0) return parse_xyz_piece(data, name, need_normals, columns, false);
  std::vector<std::size_t> start(parts.size() + 1, 0);  // where each part goes in the cloud
  for (std::size_t i = 0; i < parts.size(); ++i) start[i + 1] = start[i] + parts[i].points.size();
  PointCloud cloud;
  cloud.points.resize(start.back());
  if (columns == 6) cloud.normals.resize(start.back());
  tbb::parallel_for(std::size_t{0}, parts.size(), [&](std::size_t i) {
    std::copy(parts[i].points.begin(), parts[i].points.end(),
              cloud.points.begin() + static_cast<std::ptrdiff_t>(start[i]));
    std::copy(parts[i].normals.begin(), parts[i].normals.end(),
              cloud.normals.begin() + static_cast<std::ptrdiff_t>(start[i]));
  });
  return cloud;
}

PointCloud parse_ply_cloud(std::string_view data, const std::string& name) {
  using namespace io_detail;
  const PlyHeader header = parse_ply_header(data, name);
  PlyReader in(data, header, name);
  PointCloud cloud;
  bool seen_vertex = false;
  for (const auto& element : header.elements) {
    const auto& props = element.properties;
    if (props.empty()) continue;
    if (element.name != "vertex") {
      for (std::size_t i = 0; i < element.count; ++i) {
        for (const auto& p : props) in.skip(p);
        if (!in.ok()) in.truncated(element, i);
      }
      continue;
    }
    seen_vertex = true;
    std::vector<int> role(props.size(), -1);
    const char* names[6] = {"x", "y", "z", "nx", "ny", "nz"};
    bool have[6] = {};
    for (std::size_t p = 0; p < props.size(); ++p) {
      for (int r = 0; r < 6; ++r) {
        if (!props[p].is_list && props[p].name == names[r] && !have[r]) role[p] = r, have[r] = true;
      }
    }
    if (!have[0] || !have[1] || !have[2]) fail(name, "the PLY vertex element has no x, y, z");
    const bool normals = have[3] && have[4] && have[5];
    cloud.points.reserve(std::min(element.count, in.remaining() / 3 + 1));
    if (normals) cloud.normals.reserve(std::min(element.count, in.remaining() / 3 + 1));
    for (std::size_t i = 0; i < element.count; ++i) {
      double v[6] = {0, 0, 0, 0, 0, 0};
      for (std::size_t p = 0; p < props.size(); ++p) {
        if (role[p] < 0) {
          in.skip(props[p]);
        } else {
          v[role[p]] = in.read_real(props[p].type);
        }
      }
      if (!in.ok()) in.truncated(element, i);
      for (int r = 0; r < 6; ++r) {
        if (!std::isfinite(v[r])) {
          fail(name, "vertex " + std::to_string(i) + " has a non-finite coordinate (NaN or Inf)");
        }
      }
      cloud.points.emplace_back(v[0], v[1], v[2]);
      if (normals) cloud.normals.emplace_back(v[3], v[4], v[5]);
    }
  }
  if (!seen_vertex) fail(name, "the PLY file has no 'vertex' element");
  if (cloud.points.empty()) fail(name, "no points in the file");
  return cloud;
}

}  // namespace

PointCloud read_point_cloud(const std::filesystem::path& path) {
  const CloudFormat format = cloud_format(path);
  const io_detail::FileBytes file = io_detail::read_file_bytes(path);
  const std::string_view bytes = file.view();
  const std::string name = path.string();
  if (std::all_of(bytes.begin(), bytes.end(), io_detail::is_space)) fail(name, "empty file");
  switch (format) {
    case CloudFormat::xyz:
      return parse_xyz(bytes, name, false);
    case CloudFormat::pwn:
      return parse_xyz(bytes, name, true);
    case CloudFormat::ply:
      return parse_ply_cloud(bytes, name);
  }
  fail(name, "unknown point cloud format");
}

void write_point_cloud(const std::filesystem::path& path, const PointCloud& cloud) {
  const CloudFormat format = cloud_format(path);
  const bool normals = !cloud.normals.empty();
  if (normals && cloud.normals.size() != cloud.points.size()) {
    throw InputError(path.string() + ": " + std::to_string(cloud.normals.size()) + " normals for " +
                     std::to_string(cloud.points.size()) + " points; give one per point or none");
  }
  if (format == CloudFormat::pwn && !normals) {
    throw InputError(path.string() + ": a PWN file needs normals; write .xyz instead");
  }
  write_file_atomically(path, [&](std::ostream& os) {
    io_detail::BufferedWriter w(os);
    if (format == CloudFormat::ply) {
      w.put("ply\nformat ascii 1.0\ncomment written by mercator\nelement vertex ")
          .num(cloud.points.size())
          .put("\nproperty double x\nproperty double y\nproperty double z\n");
      if (normals) w.put("property double nx\nproperty double ny\nproperty double nz\n");
      w.put("end_header\n");
    }
    w.put_items(cloud.points.size(), [&](auto& b, std::size_t i) {
      const Point3& p = cloud.points[i];
      b.num(p.x()).put(' ').num(p.y()).put(' ').num(p.z());
      if (normals) {
        const Vector3& n = cloud.normals[i];
        b.put(' ').num(n.x()).put(' ').num(n.y()).put(' ').num(n.z());
      }
      b.put('\n');
    });
    w.flush();
    if (!os) throw IOError(path.string() + ": write failed (disk full?)");
  });
}

}  // namespace mercator
