//! \file writer.hpp
//! Internal: a buffered writer with shortest round-trip number formatting (std::to_chars).
#pragma once

#include <charconv>
#include <cstring>
#include <ostream>
#include <string>
#include <string_view>

namespace mercator::io_detail {

class BufferedWriter {
 public:
  explicit BufferedWriter(std::ostream& out) : out_(out) { buffer_.reserve(kFlushAt + 256); }
  ~BufferedWriter() = default;
  BufferedWriter(const BufferedWriter&) = delete;
  BufferedWriter& operator=(const BufferedWriter&) = delete;

  BufferedWriter& put(std::string_view s) {
    buffer_.append(s);
    maybe_flush();
    return *this;
  }
  BufferedWriter& put(char c) {
    buffer_.push_back(c);
    return *this;
  }
  //! Shortest representation that reads back to the same double.
  BufferedWriter& num(double value) {
    char tmp[32];
    const auto [ptr, ec] = std::to_chars(tmp, tmp + sizeof tmp, value);
    buffer_.append(tmp, ptr);
    maybe_flush();
    return *this;
  }
  BufferedWriter& num(long long value) {
    char tmp[24];
    const auto [ptr, ec] = std::to_chars(tmp, tmp + sizeof tmp, value);
    buffer_.append(tmp, ptr);
    maybe_flush();
    return *this;
  }
  BufferedWriter& num(int value) { return num(static_cast<long long>(value)); }
  BufferedWriter& num(std::size_t value) { return num(static_cast<long long>(value)); }
  template <class T>
  BufferedWriter& raw(T value) {  // little-endian hosts only (checked by the caller)
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    buffer_.append(bytes, sizeof(T));
    maybe_flush();
    return *this;
  }
  void flush() {
    out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    buffer_.clear();
  }

 private:
  static constexpr std::size_t kFlushAt = 1 << 20;
  void maybe_flush() {
    if (buffer_.size() >= kFlushAt) flush();
  }
  std::ostream& out_;
  std::string buffer_;
};

}  // namespace mercator::io_detail
