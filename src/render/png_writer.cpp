// PNG (ISO/IEC 15948) of a two-colour image: palette, bit depth 1, filter 0 on every row, one
// zlib stream (RFC 1950) of one deflate block with the fixed Huffman codes (RFC 1951, 3.2.6).
#include "render/png_writer.hpp"

#include <algorithm>
#include <cstddef>

namespace mercator::render_detail {
namespace {

constexpr std::array<std::uint32_t, 256> kCrcTable = [] {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1) != 0 ? 0xedb88320u ^ (c >> 1) : c >> 1;
    table[n] = c;
  }
  return table;
}();

std::uint32_t crc32(const char* data, std::size_t size) {
  std::uint32_t c = 0xffffffffu;
  for (std::size_t i = 0; i < size; ++i)
    c = kCrcTable[(c ^ static_cast<std::uint8_t>(data[i])) & 0xff] ^ (c >> 8);
  return c ^ 0xffffffffu;
}

std::uint32_t adler32(const std::vector<std::uint8_t>& data) {
  std::uint32_t a = 1, b = 0;
  for (std::size_t i = 0; i < data.size();) {
    // 5552 bytes keep b below 2^32 before the reduction (zlib's NMAX)
    const std::size_t end = std::min(data.size(), i + 5552);
    for (; i < end; ++i) a += data[i], b += a;
    a %= 65521, b %= 65521;
  }
  return (b << 16) | a;
}

void put_u32(std::string& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8)
    out.push_back(static_cast<char>((v >> shift) & 0xff));
}

void put_chunk(std::string& out, const char* type, const std::string& data) {
  put_u32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = out.size();
  out.append(type, 4);
  out += data;
  put_u32(out, crc32(out.data() + start, out.size() - start));
}

//! Deflate's bit order: values from their lowest bit, Huffman codes from their highest.
class BitWriter {
 public:
  explicit BitWriter(std::string& out) : out_(out) {}
  void put(std::uint32_t bits, int count) {
    buffer_ |= std::uint64_t(bits) << filled_;
    filled_ += count;
    for (; filled_ >= 8; filled_ -= 8, buffer_ >>= 8) out_.push_back(static_cast<char>(buffer_));
  }
  void code(std::uint32_t code, int length) {
    std::uint32_t reversed = 0;
    for (int k = 0; k < length; ++k) reversed |= ((code >> k) & 1) << (length - 1 - k);
    put(reversed, length);
  }
  void flush() {
    if (filled_ > 0) put(0, 8 - filled_);
  }

 private:
  std::string& out_;
  std::uint64_t buffer_ = 0;
  int filled_ = 0;
};

// RFC 1951 3.2.5: length codes 257 .. 285 and distance codes 0 .. 29.
constexpr int kLengthBase[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                 31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
constexpr int kLengthExtra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                  2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
constexpr int kDistanceBase[30] = {1,    2,    3,    4,    5,    7,    9,    13,    17,    25,
                                   33,   49,   65,   97,   129,  193,  257,  385,   513,   769,
                                   1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
constexpr int kDistanceExtra[30] = {0, 0, 0, 0, 1, 1, 2, 2,  3,  3,  4,  4,  5,  5,  6,
                                    6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};
constexpr int kMaxMatch = 258, kWindow = 32768;

//! The fixed Huffman code of a literal/length symbol (RFC 1951 3.2.6).
void put_symbol(BitWriter& w, int symbol) {
  if (symbol < 144) return w.code(0x30 + symbol, 8);
  if (symbol < 256) return w.code(0x190 + symbol - 144, 9);
  if (symbol < 280) return w.code(symbol - 256, 7);
  w.code(0xc0 + symbol - 280, 8);
}

void put_match(BitWriter& w, int length, int distance) {
  int l = 28;
  while (kLengthBase[l] > length) --l;
  put_symbol(w, 257 + l);
  w.put(length - kLengthBase[l], kLengthExtra[l]);
  int d = 29;
  while (kDistanceBase[d] > distance) --d;
  w.code(d, 5);
  w.put(distance - kDistanceBase[d], kDistanceExtra[d]);
}

//! One final fixed-code block, greedy: at each byte the longest match of the row above
//! (`stride` back), the previous byte and the last position whose three bytes hashed alike.
std::string deflate(const std::vector<std::uint8_t>& data, std::size_t stride) {
  std::string out;
  BitWriter w(out);
  w.put(1, 1);  // BFINAL
  w.put(1, 2);  // BTYPE 01: fixed Huffman codes
  const std::size_t n = data.size();
  std::vector<int> last(1 << 15, -1);
  auto remember = [&](std::size_t i) {
    if (i + 3 <= n)
      last[((data[i] << 10) ^ (data[i + 1] << 5) ^ data[i + 2]) & 0x7fff] = static_cast<int>(i);
  };
  auto hashed = [&](std::size_t i) {
    return i + 3 <= n ? last[((data[i] << 10) ^ (data[i + 1] << 5) ^ data[i + 2]) & 0x7fff] : -1;
  };
  for (std::size_t i = 0; i < n;) {
    std::size_t best = 0, best_distance = 0;
    auto consider = [&](std::size_t distance) {
      if (distance == 0 || distance > i || distance > std::size_t(kWindow) || best == kMaxMatch)
        return;
      std::size_t length = 0;
      while (length < kMaxMatch && i + length < n &&
             data[i + length] == data[i + length - distance])
        ++length;
      if (length > best) best = length, best_distance = distance;
    };
    consider(stride);
    consider(1);
    if (const int p = hashed(i); p >= 0) consider(i - p);
    if (best < 3) {
      put_symbol(w, data[i]);
      remember(i++);
      continue;
    }
    put_match(w, static_cast<int>(best), static_cast<int>(best_distance));
    for (const std::size_t end = i + best; i < end;) remember(i++);
  }
  put_symbol(w, 256);  // end of block
  w.flush();
  return out;
}

}  // namespace

std::string two_colour_png(int width, int height, const std::vector<std::uint8_t>& bits,
                           const std::array<Rgb8, 2>& colours) {
  const std::size_t row = (std::size_t(width) + 7) / 8;
  std::vector<std::uint8_t> raw;  // each row: filter type 0, then its bytes
  raw.reserve((row + 1) * height);
  const std::uint8_t tail =
      width % 8 == 0 ? 0xff : static_cast<std::uint8_t>(0xff00 >> (width % 8));
  for (int y = 0; y < height; ++y) {
    raw.push_back(0);
    raw.insert(raw.end(), bits.begin() + y * row, bits.begin() + (y + 1) * row);
    raw.back() &= tail;  // the unused low bits of a row's last byte are 0
  }
  std::string header;
  put_u32(header, static_cast<std::uint32_t>(width));
  put_u32(header, static_cast<std::uint32_t>(height));
  header += std::string("\x01\x03\x00\x00\x00", 5);  // bit depth 1, palette, deflate, no interlace
  std::string palette;
  for (const Rgb8& c : colours) palette.append(reinterpret_cast<const char*>(c.data()), 3);
  std::string zlib("\x78\x01",
                   2);  // deflate, 32K window, no dictionary ((0x78 << 8) + 1) % 31 == 0
  zlib += deflate(raw, row + 1);
  put_u32(zlib, adler32(raw));
  std::string png("\x89PNG\r\n\x1a\n", 8);
  put_chunk(png, "IHDR", header);
  put_chunk(png, "PLTE", palette);
  put_chunk(png, "IDAT", zlib);
  put_chunk(png, "IEND", {});
  return png;
}

std::uint8_t cairo_channel(double value) {
  // cairo: 16 bits as value * 65535 + 0.5 truncated; pixman's 8-bit pixel: the high byte
  return static_cast<std::uint8_t>(
      static_cast<std::uint16_t>(std::clamp(value, 0.0, 1.0) * 65535.0 + 0.5) >> 8);
}

}  // namespace mercator::render_detail
