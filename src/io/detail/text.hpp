//! \file text.hpp
//! Internal helpers of the readers: whole-file loading, error messages, a whitespace tokenizer
//! over a buffer and std::from_chars number parsing. Not part of the public API.
#pragma once

#include <mercator/error.hpp>

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

namespace mercator::io_detail {

//! A file's bytes in a buffer that is not zeroed before the read fills it.
class FileBytes {
 public:
  FileBytes() = default;
  explicit FileBytes(std::size_t capacity)
      : data_(new char[capacity]), capacity_(capacity) {}  // default-initialised: not zeroed
  [[nodiscard]] char* data() { return data_.get(); }
  [[nodiscard]] std::size_t capacity() const { return capacity_; }
  void set_size(std::size_t size) { size_ = size; }
  [[nodiscard]] std::string_view view() const { return {data_.get(), size_}; }

 private:
  std::unique_ptr<char[]> data_;
  std::size_t capacity_ = 0, size_ = 0;
};

//! The whole file as bytes.
//! \throw IOError if it is missing, a directory or unreadable.
[[nodiscard]] FileBytes read_file_bytes(const std::filesystem::path& path);

//! Throws InputError "name: what".
[[noreturn]] void fail(const std::string& name, const std::string& what);

//! Number of the line (1-based) that holds byte `pos` of `text`.
[[nodiscard]] std::size_t line_of(std::string_view text, std::size_t pos);

//! Lower-case copy of an ASCII string.
[[nodiscard]] std::string to_lower(std::string_view s);

[[nodiscard]] inline bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

//! Parses a whole token as a double (a leading '+' is accepted). NaN/Inf parse successfully;
//! the caller checks finiteness so it can name the element.
[[nodiscard]] inline bool parse_double(std::string_view token, double& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const char* end = token.data() + token.size();
  auto [ptr, ec] = std::from_chars(token.data(), end, out);
  return ec == std::errc() && ptr == end;
}

//! Parses a whole token as a signed integer (a leading '+' is accepted).
[[nodiscard]] inline bool parse_int(std::string_view token, long long& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const char* end = token.data() + token.size();
  auto [ptr, ec] = std::from_chars(token.data(), end, out);
  return ec == std::errc() && ptr == end;
}

//! Whitespace-separated tokens of a text buffer; `comment` starts a comment up to the line end
//! (0 for none). Every call consumes input or reports the end, so loops over it terminate.
class TextScanner {
 public:
  explicit TextScanner(std::string_view text, char comment = '#')
      : text_(text), comment_(comment) {}

  //! Skips whitespace, newlines and comments; false at the end of the text.
  bool skip_space() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (is_space(c)) {
        ++pos_;
      } else if (comment_ != 0 && c == comment_) {
        skip_to_next_line();
      } else {
        return true;
      }
    }
    return false;
  }

  //! The next token, crossing lines; empty at the end.
  std::string_view token() {
    if (!skip_space()) return {};
    return take_token();
  }

  //! The next token on the current line only; empty at the line's end (the newline is not
  //! consumed) or at a comment.
  std::string_view line_token() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') return {};
      if (comment_ != 0 && c == comment_) return {};
      if (!is_space(c)) return take_token();
      ++pos_;
    }
    return {};
  }

  //! Moves past the next newline (or to the end).
  void skip_to_next_line() {
    const std::size_t nl = text_.find('\n', pos_);
    pos_ = nl == std::string_view::npos ? text_.size() : nl + 1;
  }

  //! The rest of the current line (without the newline), consumed.
  std::string_view rest_of_line() {
    const std::size_t start = pos_;
    const std::size_t nl = text_.find('\n', pos_);
    const std::size_t stop = nl == std::string_view::npos ? text_.size() : nl;
    pos_ = nl == std::string_view::npos ? text_.size() : nl + 1;
    return text_.substr(start, stop - start);
  }

  [[nodiscard]] bool at_end() const { return pos_ >= text_.size(); }
  [[nodiscard]] std::size_t position() const { return pos_; }
  void set_position(std::size_t pos) { pos_ = pos < text_.size() ? pos : text_.size(); }
  [[nodiscard]] std::size_t remaining() const { return text_.size() - pos_; }
  //! 1-based line of the current position (counts newlines: use for error messages only).
  [[nodiscard]] std::size_t line() const { return line_of(text_, pos_); }
  [[nodiscard]] std::string_view text() const { return text_; }

 private:
  std::string_view take_token() {
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }

  std::string_view text_;
  std::size_t pos_ = 0;
  char comment_;
};

}  // namespace mercator::io_detail
