//! \file atomic_file.hpp
//! Atomic file writes: a temporary file in the target folder, then rename. A failure (exception
//! from the writer, full disk) leaves any existing file at the target untouched.
#pragma once

#include <filesystem>
#include <functional>
#include <ostream>

namespace mercator {

//! Calls write(stream) on a temporary file next to `path`, flushes, and renames it over `path`.
//! \throw IOError if the folder is not writable or the write fails; rethrows what write throws,
//!        after removing the temporary file.
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write,
                           bool binary = false);

}  // namespace mercator
