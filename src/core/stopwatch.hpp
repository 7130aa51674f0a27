//! \file stopwatch.hpp
//! Wall-clock timing for the results' `seconds` fields, shared by the modules (not public).
#pragma once

#include <chrono>

namespace mercator {

//! Seconds on the steady clock since `start`.
inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace mercator
