//! \file atomic_file.hpp
//! Atomic file writes: a temporary file in the target folder, then rename. A failure (exception
//! from the writer, full disk) leaves any existing file at the target untouched.
#pragma once

#include <filesystem>
#include <functional>
#include <ostream>

namespace mercator {

//! Calls write(stream) on a temporary file next to `path` (`.<name>.tmp-<pid>-<counter>` in the
//! same folder, so the rename stays on one file system), flushes, checks the stream state and
//! renames it over `path`. Safe to call from several threads, also for the same target (the last
//! rename wins, each file is complete).
//! \param binary open the stream in binary mode.
//! \throw IOError "cannot write <path>: <reason>" if the folder does not exist (named in the
//!        message) or is not writable, `path` is a folder, the stream fails (e.g. disk full) or
//!        the rename fails; rethrows what write throws. In every case the temporary file is
//!        removed and an existing file at `path` is left untouched.
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write, bool binary = false);

}  // namespace mercator
