//! \file point_cloud_io.hpp
//! Point clouds: XYZ (3 or 6 columns), PWN (x y z nx ny nz), PLY vertices (normals when present).
#pragma once

#include <mercator/core/surface_mesh.hpp>

#include <filesystem>
#include <vector>

namespace mercator {

struct PointCloud {
  std::vector<Point3> points;
  std::vector<Vector3> normals;  //!< empty, or one per point
};

//! \throw IOError if unreadable; InputError on an empty file, a malformed line (file:line),
//!        NaN/Inf coordinates, or mixed 3/6 column lines.
[[nodiscard]] PointCloud read_point_cloud(const std::filesystem::path& path);

//! Writes XYZ (with normals if present: 6 columns) or PLY, atomically.
void write_point_cloud(const std::filesystem::path& path, const PointCloud& cloud);

}  // namespace mercator
