// Locates the shared data (../shared/data beside the project) and the CLI binary for tests.
#pragma once

#include <test_paths.hpp>

#include <filesystem>
#include <string>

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

}  // namespace mercator::testing
