// PLY reader (ASCII, binary little and big endian), keeping coordinates as exact doubles.
//
// Follows Greg Turk's PLY description: a header of `element NAME COUNT` and `property TYPE NAME` /
// `property list COUNT_TYPE ITEM_TYPE NAME` lines, then the elements in header order. From `vertex` it
// takes x y z, nx ny nz, red green blue [alpha] and s t (or u v, texture_u texture_v); from `face` the
// `vertex_indices` (or `vertex_index`) list and red green blue [alpha]. Other elements and properties
// are read and skipped. Integer colours are 0-255, float colours 0-1. Per-face colours are unwelded.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "mesh_readers.hpp"
#include "text_parse.hpp"

namespace lucent::detail {
namespace {

enum class PlyType : uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };
enum class PlyFormat : uint8_t { Ascii, BinaryLittle, BinaryBig };

bool parse_type(std::string_view name, PlyType& type) {
  static const struct {
    const char* name;
    PlyType type;
  } kTypes[] = {{"char", PlyType::Int8},      {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
                {"uint8", PlyType::UInt8},    {"short", PlyType::Int16},     {"int16", PlyType::Int16},
                {"ushort", PlyType::UInt16},  {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
                {"int32", PlyType::Int32},    {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
                {"float", PlyType::Float32},  {"float32", PlyType::Float32}, {"double", PlyType::Float64},
                {"float64", PlyType::Float64}};
  for (const auto& t : kTypes)
    if (name == t.name) {
      type = t.type;
      return true;
    }
  return false;
}

std::size_t type_size(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::UInt8:
      return 1;
    case PlyType::Int16:
    case PlyType::UInt16:
      return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32:
      return 4;
    case PlyType::Float64:
      return 8;
  }
  return 0;
}

bool host_is_little_endian() {
  const uint16_t probe = 1;
  unsigned char first = 0;
  std::memcpy(&first, &probe, 1);
  return first == 1;
}

bool is_integer(PlyType t) {
  return t != PlyType::Float32 && t != PlyType::Float64;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32;
  bool is_list = false;
  PlyType count_type = PlyType::UInt8;
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
};

class PlyParser {
 public:
  PlyParser(const std::string& path, std::string_view bytes) : path_(path), bytes_(bytes) {}

  LoadedMesh parse() {
    read_header();
    for (const PlyElement& e : elements_) {
      if (e.name == "vertex")
        read_vertices(e);
      else if (e.name == "face")
        read_faces(e);
      else
        skip_element(e);
    }
    if (!face_colors_.empty() && out_.mesh.colors.empty()) {
      normalize_face_colors();
      unweld_with_triangle_colors(out_.mesh, face_colors_);
      out_.colors_have_alpha = face_alpha_;
    }
    return std::move(out_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw InputError(path_ + ": " + what); }

  void read_header() {
    if (bytes_.substr(0, 3) != "ply") fail("not a PLY file (no 'ply' magic)");
    LineReader lines(bytes_);
    std::string_view line;
    std::vector<std::string_view> tokens;
    bool have_format = false;
    std::size_t consumed = 0;
    while (true) {
      if (!lines.next(line)) fail("header has no end_header line");
      consumed += line.size() + 1;
      split_tokens(line, tokens);
      const std::string where = "header line " + std::to_string(lines.line_number()) + ": ";
      if (tokens.empty() || tokens[0] == "ply" || tokens[0] == "comment" || tokens[0] == "obj_info") continue;
      if (tokens[0] == "end_header") break;
      if (tokens[0] == "format") {
        if (tokens.size() < 2) fail(where + "format line without a format");
        if (tokens[1] == "ascii")
          format_ = PlyFormat::Ascii;
        else if (tokens[1] == "binary_little_endian")
          format_ = PlyFormat::BinaryLittle;
        else if (tokens[1] == "binary_big_endian")
          format_ = PlyFormat::BinaryBig;
        else
          fail(where + "unknown format '" + std::string(tokens[1]) + "'");
        have_format = true;
      } else if (tokens[0] == "element") {
        int64_t count = 0;
        if (tokens.size() < 3 || !parse_int(tokens[2], count) || count < 0) fail(where + "bad element line");
        // Every element takes at least one byte: larger counts cannot be in the file.
        if (uint64_t(count) > bytes_.size())
          fail(where + "element count " + std::to_string(count) + " exceeds the file size");
        elements_.push_back({std::string(tokens[1]), std::size_t(count), {}});
      } else if (tokens[0] == "property") {
        if (elements_.empty()) fail(where + "property before any element");
        PlyProperty p;
        if (tokens.size() == 5 && tokens[1] == "list") {
          p.is_list = true;
          if (!parse_type(tokens[2], p.count_type) || !parse_type(tokens[3], p.type) ||
              !is_integer(p.count_type))
            fail(where + "bad list property types");
          p.name = std::string(tokens[4]);
        } else if (tokens.size() == 3) {
          if (!parse_type(tokens[1], p.type))
            fail(where + "unknown property type '" + std::string(tokens[1]) + "'");
          p.name = std::string(tokens[2]);
        } else {
          fail(where + "bad property line");
        }
        elements_.back().properties.push_back(p);
      } else {
        fail(where + "unknown header keyword '" + std::string(tokens[0]) + "'");
      }
    }
    if (!have_format) fail("header has no format line");
    pos_ = std::min(consumed, bytes_.size());
  }

  // ---- value reading: one scalar of a given type, from ASCII tokens or binary bytes ----

  double read_value(PlyType type, const std::string& element) {
    if (format_ == PlyFormat::Ascii) {
      const std::string_view token = next_token(element);
      double v = 0.0;
      if (!parse_double(token, v)) fail(element + ": '" + std::string(token) + "' is not a number");
      return v;
    }
    const std::size_t size = type_size(type);
    if (bytes_.size() - pos_ < size) fail(element + ": file ends early (truncated?)");
    unsigned char raw[8];
    std::memcpy(raw, bytes_.data() + pos_, size);
    pos_ += size;
    if ((format_ == PlyFormat::BinaryBig) == host_is_little_endian()) std::reverse(raw, raw + size);
    switch (type) {
      case PlyType::Int8:
        return double(int8_t(raw[0]));
      case PlyType::UInt8:
        return double(raw[0]);
      case PlyType::Int16: {
        int16_t v;
        std::memcpy(&v, raw, 2);
        return double(v);
      }
      case PlyType::UInt16: {
        uint16_t v;
        std::memcpy(&v, raw, 2);
        return double(v);
      }
      case PlyType::Int32: {
        int32_t v;
        std::memcpy(&v, raw, 4);
        return double(v);
      }
      case PlyType::UInt32: {
        uint32_t v;
        std::memcpy(&v, raw, 4);
        return double(v);
      }
      case PlyType::Float32: {
        float v;
        std::memcpy(&v, raw, 4);
        return double(v);
      }
      case PlyType::Float64: {
        double v;
        std::memcpy(&v, raw, 8);
        return v;
      }
    }
    return 0.0;
  }

  std::string_view next_token(const std::string& element) {
    while (pos_ < bytes_.size() && is_space(bytes_[pos_])) ++pos_;
    const std::size_t start = pos_;
    while (pos_ < bytes_.size() && !is_space(bytes_[pos_])) ++pos_;
    if (pos_ == start) fail(element + ": file ends early (truncated?)");
    return bytes_.substr(start, pos_ - start);
  }

  std::size_t read_count(const PlyProperty& p, const std::string& element) {
    const double n = read_value(p.count_type, element);
    if (!(n >= 0.0) || n != std::floor(n) || n > double(bytes_.size())) fail(element + ": bad list length");
    return std::size_t(n);
  }

  // Fixed-size binary elements can be checked against the remaining bytes before reading them.
  void check_binary_size(const PlyElement& e) {
    if (format_ == PlyFormat::Ascii) return;
    std::size_t size = 0;
    for (const PlyProperty& p : e.properties) {
      if (p.is_list) return;
      size += type_size(p.type);
    }
    if (size != 0 && (bytes_.size() - pos_) / size < e.count)
      fail("element '" + e.name + "': " + std::to_string(e.count) + " announced, the file holds only " +
           std::to_string((bytes_.size() - pos_) / size) + " (truncated?)");
  }

  void skip_element(const PlyElement& e) {
    check_binary_size(e);
    const std::string element = "element '" + e.name + "'";
    for (std::size_t i = 0; i < e.count; ++i)
      for (const PlyProperty& p : e.properties) {
        const std::size_t n = p.is_list ? read_count(p, element) : 1;
        for (std::size_t k = 0; k < n; ++k) read_value(p.type, element);
      }
  }

  static int slot_of(const std::string& name) {
    static const char* const kSlots[][3] = {
        {"x", nullptr, nullptr},         {"y", nullptr, nullptr},         {"z", nullptr, nullptr},
        {"nx", nullptr, nullptr},        {"ny", nullptr, nullptr},        {"nz", nullptr, nullptr},
        {"red", "diffuse_red", "r"},     {"green", "diffuse_green", "g"}, {"blue", "diffuse_blue", "b"},
        {"alpha", "diffuse_alpha", "a"}, {"s", "u", "texture_u"},         {"t", "v", "texture_v"}};
    for (int slot = 0; slot < 12; ++slot)
      for (const char* alias : kSlots[slot])
        if (alias && name == alias) return slot;
    if (name == "texture_s") return 10;
    if (name == "texture_t") return 11;
    return -1;
  }

  void read_vertices(const PlyElement& e) {
    check_binary_size(e);
    std::vector<int> slots;
    bool present[12] = {};
    bool integer_color = false;
    for (const PlyProperty& p : e.properties) {
      const int slot = p.is_list ? -1 : slot_of(p.name);
      slots.push_back(slot);
      if (slot >= 0) present[slot] = true;
      if (slot >= 6 && slot <= 9) integer_color = is_integer(p.type);
    }
    if (!present[0] || !present[1] || !present[2]) fail("element 'vertex' lacks x, y or z");
    const bool has_normal = present[3] && present[4] && present[5];
    const bool has_color = present[6] && present[7] && present[8];
    const bool has_uv = present[10] && present[11];
    out_.colors_have_alpha = has_color && present[9];
    vertex_count_ = e.count;

    Mesh& mesh = out_.mesh;
    mesh.positions.reserve(e.count);
    double values[12];
    for (std::size_t v = 0; v < e.count; ++v) {
      const std::string element = "vertex " + std::to_string(v);
      std::fill(values, values + 12, 0.0);
      values[9] = integer_color ? 255.0 : 1.0;
      for (std::size_t i = 0; i < e.properties.size(); ++i) {
        const PlyProperty& p = e.properties[i];
        const std::size_t n = p.is_list ? read_count(p, element) : 1;
        for (std::size_t k = 0; k < n; ++k) {
          const double value = read_value(p.type, element);
          if (slots[i] >= 0) values[slots[i]] = value;
        }
      }
      for (int k = 0; k < 12; ++k)
        if (!std::isfinite(values[k])) fail(element + " has a non-finite value");
      mesh.positions.emplace_back(values[0], values[1], values[2]);
      if (has_normal) mesh.normals.emplace_back(float(values[3]), float(values[4]), float(values[5]));
      if (has_color) {
        const float scale = integer_color ? 1.0f / 255.0f : 1.0f;
        mesh.colors.emplace_back(float(values[6]) * scale, float(values[7]) * scale, float(values[8]) * scale,
                                 float(values[9]) * scale);
      }
      if (has_uv) mesh.uvs.emplace_back(float(values[10]), float(values[11]));
    }
  }

  void read_faces(const PlyElement& e) {
    int index_property = -1;
    for (std::size_t i = 0; i < e.properties.size(); ++i) {
      const PlyProperty& p = e.properties[i];
      if (p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index") && index_property < 0)
        index_property = int(i);
      if (!p.is_list) {
        const int slot = slot_of(p.name);
        if (slot >= 6 && slot <= 9) {
          face_color_integer_ = is_integer(p.type);
          if (slot == 9) face_alpha_ = true;
          has_face_color_ = true;
        }
      }
    }
    if (index_property < 0) fail("element 'face' has no vertex_indices list");
    std::vector<uint32_t> polygon;
    for (std::size_t f = 0; f < e.count; ++f) {
      const std::string element = "face " + std::to_string(f);
      glm::vec4 color(face_color_integer_ ? 255.0f : 1.0f);
      polygon.clear();
      for (std::size_t i = 0; i < e.properties.size(); ++i) {
        const PlyProperty& p = e.properties[i];
        const std::size_t n = p.is_list ? read_count(p, element) : 1;
        for (std::size_t k = 0; k < n; ++k) {
          const double value = read_value(p.type, element);
          if (int(i) == index_property) {
            if (value != std::floor(value) || value < 0.0 || value >= double(vertex_count_))
              fail(element + ": vertex index " + std::to_string(value) + " is out of range (" +
                   std::to_string(vertex_count_) + " vertices)");
            polygon.push_back(uint32_t(value));
          } else if (!p.is_list) {
            const int slot = slot_of(p.name);
            if (slot >= 6 && slot <= 9) color[slot - 6] = float(value);
          }
        }
      }
      if (polygon.size() < 3) fail(element + " has fewer than 3 vertices");
      const std::size_t before = out_.mesh.triangles.size();
      add_polygon(out_, polygon, uint32_t(f));
      if (has_face_color_)
        face_colors_.insert(face_colors_.end(), out_.mesh.triangles.size() - before, color);
    }
  }

  void normalize_face_colors() {
    for (glm::vec4& c : face_colors_) {
      if (face_color_integer_) c /= 255.0f;
      if (!std::isfinite(c.r + c.g + c.b + c.a)) fail("a face colour is not finite");
    }
  }

  const std::string& path_;
  std::string_view bytes_;
  std::size_t pos_ = 0;
  PlyFormat format_ = PlyFormat::Ascii;
  std::vector<PlyElement> elements_;
  std::size_t vertex_count_ = 0;
  bool has_face_color_ = false, face_color_integer_ = false, face_alpha_ = false;
  std::vector<glm::vec4> face_colors_;
  LoadedMesh out_;
};

}  // namespace

LoadedMesh read_ply(const std::string& path, std::string_view bytes) {
  return PlyParser(path, bytes).parse();
}

}  // namespace lucent::detail
