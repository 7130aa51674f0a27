// Locates the shared data (../shared/data beside the project) and the CLI binary for tests.
#pragma once

#include <test_paths.hpp>

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace mercator::testing {

inline std::filesystem::path source_dir() {
  return MERCATOR_SOURCE_DIR;
}

//! ../shared/data (or $MERCATOR_DATA_DIR when set).
inline std::filesystem::path data_dir() {
  if (const char* env = std::getenv("MERCATOR_DATA_DIR")) return env;
  return source_dir().parent_path() / "shared" / "data";
}
inline std::filesystem::path mesh_path(const std::string& name) {
  return data_dir() / "meshes" / name;
}
inline std::filesystem::path points_path(const std::string& name) {
  return data_dir() / "points" / name;
}
inline std::filesystem::path test_data(const std::string& name) {
  return source_dir() / "tests" / "data" / name;
}
inline std::filesystem::path cli_path() {
  return MERCATOR_CLI_PATH;
}

//! A fresh empty folder under the build's temporary area, removed by the caller when it likes.
inline std::filesystem::path scratch_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("mercator-test-" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

//! The shared meshes and their topology from ../shared/data/README.md.
struct SharedMesh {
  const char* name;
  std::size_t vertices, faces;
  int loops, genus;
};
inline const std::vector<SharedMesh>& shared_meshes() {
  static const std::vector<SharedMesh> table = {
      {"bunny00.off", 37706, 75408, 0, 0},
      {"camel.off", 9770, 19536, 0, 0},
      {"cow.off", 2904, 5804, 0, 0},
      {"eight.off", 315, 634, 0, 2},
      {"elephant.off", 2775, 5558, 0, 3},
      {"elk.off", 1645, 3290, 0, 1},
      {"fandisk.off", 6475, 12946, 0, 0},
      {"hand.off", 1197, 2390, 0, 0},
      {"head.off", 1487, 2918, 3, 0},
      {"holes.off", 4291, 8288, 7, 0},
      {"knot1.off", 3200, 6400, 0, 1},
      {"lion-head.off", 8356, 16674, 1, 0},
      {"mesh_with_border.off", 548, 1014, 1, 0},
      {"mushroom.off", 2337, 4608, 1, 0},
      {"nefertiti.off", 299, 562, 1, 0},
      {"patch-01.off", 735, 1396, 1, 0},
      {"pig.off", 468, 891, 7, 0},
      {"sphere966.off", 926, 1848, 0, 0},
      {"three_peaks.off", 1907, 3671, 1, 0},
  };
  return table;
}

}  // namespace mercator::testing
