// PNG (ISO/IEC 15948) of a two-colour image: palette, bit depth 1, filter 0 on every row, the
// rows compressed by zlib (RFC 1950/1951), chunk CRCs by zlib's crc32.
#include "render/png_writer.hpp"

#include <mercator/error.hpp>

#include <zlib.h>

#include <algorithm>
#include <cstddef>

namespace mercator::render_detail {
namespace {

void put_u32(std::string& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8)
    out.push_back(static_cast<char>((v >> shift) & 0xff));
}

void put_chunk(std::string& out, const char* type, const std::string& data) {
  put_u32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = out.size();
  out.append(type, 4);
  out += data;
  const auto* bytes = reinterpret_cast<const Bytef*>(out.data() + start);
  put_u32(out, static_cast<std::uint32_t>(crc32(0L, bytes, static_cast<uInt>(out.size() - start))));
}

//! The zlib stream of `raw`; Z_BEST_SPEED: a checkerboard's rows repeat, and the fastest level
//! already stores a repeated row in a few bytes.
std::string zlib_stream(const std::vector<std::uint8_t>& raw) {
  uLongf size = compressBound(static_cast<uLong>(raw.size()));
  std::string out(size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(out.data()), &size, raw.data(),
                static_cast<uLong>(raw.size()), Z_BEST_SPEED) != Z_OK)
    throw IOError("two_colour_png: zlib could not compress the image");
  out.resize(size);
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
  std::string png("\x89PNG\r\n\x1a\n", 8);
  put_chunk(png, "IHDR", header);
  put_chunk(png, "PLTE", palette);
  put_chunk(png, "IDAT", zlib_stream(raw));
  put_chunk(png, "IEND", {});
  return png;
}

std::uint8_t cairo_channel(double value) {
  // cairo: 16 bits as value * 65535 + 0.5 truncated; pixman's 8-bit pixel: the high byte
  return static_cast<std::uint8_t>(
      static_cast<std::uint16_t>(std::clamp(value, 0.0, 1.0) * 65535.0 + 0.5) >> 8);
}

}  // namespace mercator::render_detail
