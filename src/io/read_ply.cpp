// PLY reader: ascii, binary little and big endian; vertex x y z (+ u v / s t / texture_u
// texture_v), face vertex_indices (or vertex_index) lists of any integer type. Unknown
// properties and elements are skipped.
#include "io/detail/readers.hpp"
#include "io/detail/text.hpp"

#include <bit>
#include <climits>
#include <cmath>
#include <cstring>
#include <optional>

namespace mercator::io_detail {

namespace {

std::optional<PlyType> ply_type(std::string_view s) {
  if (s == "char" || s == "int8") return PlyType::i8;
  if (s == "uchar" || s == "uint8") return PlyType::u8;
  if (s == "short" || s == "int16") return PlyType::i16;
  if (s == "ushort" || s == "uint16") return PlyType::u16;
  if (s == "int" || s == "int32") return PlyType::i32;
  if (s == "uint" || s == "uint32") return PlyType::u32;
  if (s == "float" || s == "float32") return PlyType::f32;
  if (s == "double" || s == "float64") return PlyType::f64;
  return std::nullopt;
}

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

template <class T>
T load(const char* p, bool swap) {
  T value;
  if (!swap) {
    std::memcpy(&value, p, sizeof(T));
  } else {
    char bytes[sizeof(T)];
    for (std::size_t i = 0; i < sizeof(T); ++i) bytes[i] = p[sizeof(T) - 1 - i];
    std::memcpy(&value, bytes, sizeof(T));
  }
  return value;
}

}  // namespace

std::size_t ply_type_size(PlyType type) {
  switch (type) {
    case PlyType::i8:
    case PlyType::u8:
      return 1;
    case PlyType::i16:
    case PlyType::u16:
      return 2;
    case PlyType::i32:
    case PlyType::u32:
    case PlyType::f32:
      return 4;
    case PlyType::f64:
      return 8;
  }
  return 1;
}

PlyHeader parse_ply_header(std::string_view data, const std::string& name) {
  if (data.empty()) fail(name, "empty file");
  PlyHeader header;
  std::size_t pos = 0;
  std::size_t line_no = 0;
  bool format_seen = false;
  auto next_line = [&](std::string_view& line) {
    if (pos >= data.size()) return false;
    const std::size_t nl = data.find('\n', pos);
    const std::size_t stop = nl == std::string_view::npos ? data.size() : nl;
    line = data.substr(pos, stop - pos);
    pos = nl == std::string_view::npos ? data.size() : nl + 1;
    ++line_no;
    return true;
  };
  std::string_view line;
  if (!next_line(line) || split_words(line) != std::vector<std::string_view>{"ply"}) {
    fail(name, "not a PLY file: it does not start with the line 'ply'");
  }
  while (true) {
    if (!next_line(line)) fail(name, "truncated: the PLY header has no 'end_header'");
    const auto words = split_words(line);
    auto bad = [&](const std::string& what) {
      fail(name, "PLY header line " + std::to_string(line_no) + ": " + what);
    };
    if (words.empty()) continue;
    const std::string_view key = words[0];
    if (key == "end_header") break;
    if (key == "comment" || key == "obj_info") continue;
    if (key == "format") {
      if (words.size() < 2) bad("format without a value");
      if (words[1] == "ascii") {
        header.encoding = PlyEncoding::ascii;
      } else if (words[1] == "binary_little_endian") {
        header.encoding = PlyEncoding::binary_le;
      } else if (words[1] == "binary_big_endian") {
        header.encoding = PlyEncoding::binary_be;
      } else {
        bad("unknown format '" + std::string(words[1].substr(0, 40)) + "'");
      }
      format_seen = true;
    } else if (key == "element") {
      if (words.size() != 3) bad("expected 'element NAME COUNT'");
      long long count = 0;
      if (!parse_int(words[2], count)) bad("element count is not an integer");
      if (count < 0) {
        bad("negative count " + std::to_string(count) + " for element '" + std::string(words[1]) +
            "'");
      }
      header.elements.push_back({std::string(words[1]), static_cast<std::size_t>(count), {}});
    } else if (key == "property") {
      if (header.elements.empty()) bad("property before any element");
      PlyProperty property;
      if (words.size() == 5 && words[1] == "list") {
        const auto count_type = ply_type(words[2]);
        const auto item_type = ply_type(words[3]);
        if (!count_type || !item_type) bad("unknown property type");
        if (*count_type == PlyType::f32 || *count_type == PlyType::f64) {
          bad("a list count must have an integer type");
        }
        property.is_list = true;
        property.count_type = *count_type;
        property.type = *item_type;
        property.name = std::string(words[4]);
      } else if (words.size() == 3) {
        const auto type = ply_type(words[1]);
        if (!type) bad("unknown property type '" + std::string(words[1].substr(0, 40)) + "'");
        property.type = *type;
        property.name = std::string(words[2]);
      } else {
        bad("expected 'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME'");
      }
      header.elements.back().properties.push_back(std::move(property));
    } else {
      bad("unknown keyword '" + std::string(key.substr(0, 40)) + "'");
    }
  }
  if (!format_seen) fail(name, "the PLY header has no 'format' line");
  header.data_offset = pos;
  return header;
}

PlyReader::PlyReader(std::string_view data, const PlyHeader& header, const std::string& name)
    : data_(data), pos_(header.data_offset), encoding_(header.encoding), name_(name) {}

std::size_t PlyReader::remaining() const {
  return pos_ < data_.size() ? data_.size() - pos_ : 0;
}

double PlyReader::read_real(PlyType type) {
  if (!ok_) return 0.0;
  if (encoding_ == PlyEncoding::ascii) {
    while (pos_ < data_.size() && is_space(data_[pos_])) ++pos_;
    const std::size_t start = pos_;
    while (pos_ < data_.size() && !is_space(data_[pos_])) ++pos_;
    if (pos_ == start) {
      ok_ = false;
      return 0.0;
    }
    double value = 0.0;
    const std::string_view token = data_.substr(start, pos_ - start);
    if (!parse_double(token, value)) {
      fail(name_, "line " + std::to_string(line_of(data_, start)) + ": expected a number, found '" +
                      std::string(token.substr(0, 40)) + "'");
    }
    return value;
  }
  const std::size_t size = ply_type_size(type);
  if (remaining() < size) {
    ok_ = false;
    pos_ = data_.size();
    return 0.0;
  }
  const char* p = data_.data() + pos_;
  pos_ += size;
  const bool swap =
      (encoding_ == PlyEncoding::binary_be) == (std::endian::native == std::endian::little);
  switch (type) {
    case PlyType::i8:
      return load<std::int8_t>(p, false);
    case PlyType::u8:
      return load<std::uint8_t>(p, false);
    case PlyType::i16:
      return load<std::int16_t>(p, swap);
    case PlyType::u16:
      return load<std::uint16_t>(p, swap);
    case PlyType::i32:
      return load<std::int32_t>(p, swap);
    case PlyType::u32:
      return load<std::uint32_t>(p, swap);
    case PlyType::f32:
      return load<float>(p, swap);
    case PlyType::f64:
      return load<double>(p, swap);
  }
  return 0.0;
}

long long PlyReader::read_int(PlyType type) {
  const double value = read_real(type);
  if (!ok_) return 0;
  if (!(value == std::floor(value)) || std::abs(value) > 9.0e15) {
    fail(name_, "expected an integer in the PLY data, found " + std::to_string(value));
  }
  return static_cast<long long>(value);
}

void PlyReader::skip(const PlyProperty& property) {
  if (!ok_) return;
  if (!property.is_list) {
    if (encoding_ == PlyEncoding::ascii) {
      (void)read_real(property.type);
    } else if (remaining() < ply_type_size(property.type)) {
      ok_ = false;
    } else {
      pos_ += ply_type_size(property.type);
    }
    return;
  }
  const long long count = read_int(property.count_type);
  if (!ok_) return;
  if (count < 0) fail(name_, "negative list length " + std::to_string(count) + " in the PLY data");
  if (encoding_ == PlyEncoding::ascii) {
    for (long long i = 0; i < count && ok_; ++i) (void)read_real(property.type);
  } else {
    const std::size_t size = ply_type_size(property.type);
    if (static_cast<unsigned long long>(count) > remaining() / size) {
      ok_ = false;
      pos_ = data_.size();
    } else {
      pos_ += static_cast<std::size_t>(count) * size;
    }
  }
}

void PlyReader::truncated(const PlyElement& element, std::size_t read) const {
  const std::string what = element.name == "vertex"
                               ? (element.count == 1 ? "vertex" : "vertices")
                               : element.name + (element.count == 1 ? "" : "s");
  fail(name_, "truncated: header says " + std::to_string(element.count) + " " + what +
                  ", file has " + std::to_string(read));
}

MeshFileContent parse_ply(std::string_view data, const std::string& name) {
  const PlyHeader header = parse_ply_header(data, name);
  PlyReader in(data, header, name);
  MeshFileContent content;
  auto& points = content.soup.points;
  PolygonList polygons;

  const PlyElement* vertex_element = nullptr;
  for (const auto& e : header.elements) {
    if (e.name == "vertex") vertex_element = &e;
  }
  if (vertex_element == nullptr) fail(name, "the PLY file has no 'vertex' element");
  const std::size_t nv = vertex_element->count;
  if (nv > static_cast<std::size_t>(INT_MAX)) {
    fail(name, "header says " + std::to_string(nv) + " vertices; at most " +
                   std::to_string(INT_MAX) + " are supported");
  }

  for (const auto& element : header.elements) {
    const auto& props = element.properties;
    if (props.empty()) continue;  // nothing stored per instance
    if (&element == vertex_element) {
      auto find = [&](std::string_view prop) {
        for (std::size_t i = 0; i < props.size(); ++i) {
          if (props[i].name == prop && !props[i].is_list) return static_cast<int>(i);
        }
        return -1;
      };
      const int ix = find("x"), iy = find("y"), iz = find("z");
      if (ix < 0 || iy < 0 || iz < 0) fail(name, "the PLY vertex element has no x, y, z");
      int iu = -1, iv = -1;
      for (const auto& [a, b] :
           {std::pair{"u", "v"}, std::pair{"s", "t"}, std::pair{"texture_u", "texture_v"},
            std::pair{"texture_s", "texture_t"}}) {
        if (iu < 0 && find(a) >= 0 && find(b) >= 0) iu = find(a), iv = find(b);
      }
      std::vector<int> role(props.size(), -1);  // 0..2 xyz, 3..4 uv
      role[ix] = 0, role[iy] = 1, role[iz] = 2;
      if (iu >= 0) role[iu] = 3, role[iv] = 4;
      points.reserve(std::min(nv, in.remaining() / 3 + 1));
      if (iu >= 0) content.uv.reserve(std::min(nv, in.remaining() / 3 + 1));
      for (std::size_t i = 0; i < nv; ++i) {
        double value[5] = {0, 0, 0, 0, 0};
        for (std::size_t p = 0; p < props.size(); ++p) {
          if (role[p] < 0) {
            in.skip(props[p]);
          } else {
            value[role[p]] = in.read_real(props[p].type);
          }
        }
        if (!in.ok()) in.truncated(element, i);
        check_finite(name, i, value[0], value[1], value[2]);
        points.emplace_back(value[0], value[1], value[2]);
        if (iu >= 0) {
          if (!std::isfinite(value[3]) || !std::isfinite(value[4])) {
            fail(name, "vertex " + std::to_string(i) + " has a non-finite texture coordinate");
          }
          content.uv.emplace_back(value[3], value[4]);
        }
      }
    } else if (element.name == "face") {
      int index_prop = -1;
      for (std::size_t p = 0; p < props.size(); ++p) {
        if (props[p].is_list &&
            (props[p].name == "vertex_indices" || props[p].name == "vertex_index")) {
          index_prop = static_cast<int>(p);
        }
      }
      if (index_prop < 0) fail(name, "the PLY face element has no 'vertex_indices' list");
      polygons.offsets.reserve(std::min(element.count, in.remaining()) + 1);
      polygons.corners.reserve(std::min(3 * element.count, in.remaining()));
      for (std::size_t f = 0; f < element.count; ++f) {
        for (std::size_t p = 0; p < props.size(); ++p) {
          if (static_cast<int>(p) != index_prop) {
            in.skip(props[p]);
            continue;
          }
          const long long k = in.read_int(props[p].count_type);
          if (!in.ok()) break;
          if (k < 3) {
            fail(name, "face " + std::to_string(f) + " has " + std::to_string(k) +
                           " corners; a face needs at least 3");
          }
          for (long long c = 0; c < k && in.ok(); ++c) {
            const long long v = in.read_int(props[p].type);
            if (!in.ok()) break;
            if (v < 0 || v >= static_cast<long long>(nv)) {
              fail(name, "face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                             ", but the file has " + std::to_string(nv) + " vertices");
            }
            polygons.corners.push_back(static_cast<int>(v));
          }
        }
        if (!in.ok()) in.truncated(element, f);
        polygons.close_polygon();
      }
    } else {
      for (std::size_t i = 0; i < element.count; ++i) {
        for (const auto& p : props) in.skip(p);
        if (!in.ok()) in.truncated(element, i);
      }
    }
  }
  triangulate_all(polygons, content);
  return content;
}

}  // namespace mercator::io_detail
