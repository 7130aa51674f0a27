//! \file writer.hpp
//! Internal: a buffered writer with shortest round-trip number formatting (std::to_chars), and
//! blocks of items formatted in parallel.
#pragma once

#include <tbb/parallel_for.h>

#include <algorithm>
#include <charconv>
#include <cstring>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace mercator::io_detail {

//! Text appended to a string: shortest round-trip doubles (std::to_chars), integers, raw bytes.
template <class Derived>
class TextAppender {
 public:
  Derived& put(std::string_view s) {
    buffer_.append(s);
    return self().after_append();
  }
  Derived& put(char c) {
    buffer_.push_back(c);
    return self();
  }
  //! Shortest representation that reads back to the same double.
  Derived& num(double value) {
    char tmp[32];
    const auto [ptr, ec] = std::to_chars(tmp, tmp + sizeof tmp, value);
    buffer_.append(tmp, ptr);
    return self().after_append();
  }
  Derived& num(long long value) {
    char tmp[24];
    const auto [ptr, ec] = std::to_chars(tmp, tmp + sizeof tmp, value);
    buffer_.append(tmp, ptr);
    return self().after_append();
  }
  Derived& num(int value) { return num(static_cast<long long>(value)); }
  Derived& num(std::size_t value) { return num(static_cast<long long>(value)); }
  template <class T>
  Derived& raw(T value) {  // little-endian hosts only (checked by the caller)
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    buffer_.append(bytes, sizeof(T));
    return self().after_append();
  }

 protected:
  std::string buffer_;

 private:
  Derived& self() { return static_cast<Derived&>(*this); }
};

//! A block of text formatted on its own (by one task of write_items_in_parallel).
class TextBlock : public TextAppender<TextBlock> {
 public:
  TextBlock& after_append() { return *this; }
  [[nodiscard]] std::string_view text() const { return buffer_; }
  //! Empties the block, keeping room for `bytes` (no regrowth while a block is formatted).
  void clear(std::size_t bytes) {
    buffer_.clear();
    buffer_.reserve(bytes);
  }
};

class BufferedWriter : public TextAppender<BufferedWriter> {
 public:
  explicit BufferedWriter(std::ostream& out) : out_(out) { buffer_.reserve(kFlushAt + 256); }
  ~BufferedWriter() = default;
  BufferedWriter(const BufferedWriter&) = delete;
  BufferedWriter& operator=(const BufferedWriter&) = delete;

  BufferedWriter& after_append() {
    if (buffer_.size() >= kFlushAt) flush();
    return *this;
  }
  void flush() {
    out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    buffer_.clear();
  }
  //! Items [0, count) formatted by format(TextBlock&, i): from 262 144 items on, blocks of items
  //! formatted in parallel and written in order, so the bytes are those of a serial loop on any
  //! thread count (lion 100k's 300k lines: 0.033 s CPU serial, 0.057 in blocks).
  template <class Format>
  void put_items(std::size_t count, const Format& format) {
    // 160 bytes an item hold the longest line written: a cloud point with its normal, 6 doubles
    // of at most 24 characters and 6 separators (150 bytes). So a block reserves 2.5 MiB and
    // never regrows; the 32 blocks reserve 80 MiB, resident as far as their text goes.
    constexpr std::size_t kItems = 16384, kBlocks = 32, kBlockBytes = 160 * kItems,
                          kParallelItems = 16 * kItems;
    if (count < kParallelItems) {  // below: the tasks cost more CPU than they save
      for (std::size_t i = 0; i < count; ++i) format(*this, i);
      return;
    }
    flush();
    std::vector<TextBlock> blocks(kBlocks);
    for (std::size_t first = 0; first < count; first += kItems * kBlocks) {
      const std::size_t used = std::min(kBlocks, (count - first + kItems - 1) / kItems);
      tbb::parallel_for(std::size_t{0}, used, [&](std::size_t b) {
        TextBlock& block = blocks[b];
        block.clear(kBlockBytes);
        const std::size_t begin = first + b * kItems, end = std::min(count, begin + kItems);
        for (std::size_t i = begin; i < end; ++i) format(block, i);
      });
      for (std::size_t b = 0; b < used; ++b)
        out_.write(blocks[b].text().data(), static_cast<std::streamsize>(blocks[b].text().size()));
    }
  }

 private:
  static constexpr std::size_t kFlushAt = 1 << 20;
  std::ostream& out_;
};

}  // namespace mercator::io_detail
