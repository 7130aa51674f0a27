// Atomic file writes: write a temporary file beside the target, then rename it over the target.
#include <mercator/core/atomic_file.hpp>
#include <mercator/error.hpp>

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>
#include <system_error>

namespace mercator {

namespace {

std::atomic<unsigned long> temp_counter{0};

//! .<name>.tmp-<pid>-<counter> in the target's folder: unique per process and call.
std::filesystem::path temporary_path(const std::filesystem::path& folder,
                                     const std::filesystem::path& name) {
  std::string file = ".";
  file += name.string();
  file += ".tmp-";
  file += std::to_string(::getpid());
  file += '-';
  file += std::to_string(temp_counter.fetch_add(1));
  return folder / file;
}

void remove_quietly(const std::filesystem::path& p) {
  std::error_code ec;
  std::filesystem::remove(p, ec);
}

}  // namespace

void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write, bool binary) {
  namespace fs = std::filesystem;
  const std::string what = "cannot write " + path.string() + ": ";
  if (path.empty() || !path.has_filename()) throw IOError(what + "the path names no file");
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw IOError(what + "folder " + folder.string() + " does not exist; create it first");
  if (fs::is_directory(path, ec)) throw IOError(what + "it is a folder");

  const fs::path tmp = temporary_path(folder, path.filename());
  std::ofstream out;
  out.open(tmp, binary ? std::ios::out | std::ios::trunc | std::ios::binary
                       : std::ios::out | std::ios::trunc);
  if (!out.is_open()) {
    const int err = errno;
    throw IOError(what + "cannot create a temporary file in " + folder.string() + " (" +
                  std::strerror(err) + ")");
  }
  try {
    write(out);
    out.flush();
    if (!out) throw IOError(what + "writing failed (disk full or stream error)");
    out.close();
    if (out.fail()) throw IOError(what + "closing the file failed (disk full?)");
  } catch (...) {
    out.close();
    remove_quietly(tmp);
    throw;
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    remove_quietly(tmp);
    throw IOError(what + "cannot rename the temporary file over it (" + ec.message() + ")");
  }
}

}  // namespace mercator
