// ASCII OFF reader (Geomview's [ST][C][N]OFF), keeping coordinates as exact doubles.
//
// Format: a header keyword, then "V F E" counts, V vertex lines "x y z [nx ny nz] [r g b [a]] [s t]"
// (the optional parts as the keyword's prefix letters announce them), then F face lines
// "n i0 ... i(n-1) [r g b [a]]". '#' starts a comment. Polygons are fan-triangulated. Colours are
// floats in [0,1] or, when any component exceeds 1, integers 0-255; per-face colours are unwelded.
#include <cmath>
#include <string>

#include "mesh_readers.hpp"
#include "text_parse.hpp"

namespace lucent::detail {
namespace {

class OffParser {
 public:
  OffParser(const std::string& path, std::string_view text)
      : path_(path), lines_(text), text_size_(text.size()) {}

  LoadedMesh parse() {
    read_header();
    read_vertices();
    read_faces();
    finish();
    return std::move(out_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(path_ + ": line " + std::to_string(lines_.line_number()) + ": " + what);
  }

  // Next non-empty line with comments removed, split into tokens_; false at end of file.
  bool next_tokens() {
    std::string_view line;
    while (lines_.next(line)) {
      const std::size_t hash = line.find('#');
      if (hash != std::string_view::npos) line = line.substr(0, hash);
      split_tokens(line, tokens_);
      if (!tokens_.empty()) return true;
    }
    return false;
  }

  double number(std::size_t i, const char* element, std::size_t index) const {
    double v = 0.0;
    if (!parse_double(tokens_[i], v))
      fail(std::string(element) + " " + std::to_string(index) + ": '" + std::string(tokens_[i]) +
           "' is not a number");
    if (!std::isfinite(v))
      fail(std::string(element) + " " + std::to_string(index) + " has a non-finite value");
    return v;
  }

  void read_header() {
    if (!next_tokens()) throw InputError(path_ + ": no OFF header");
    std::string_view keyword = tokens_[0];
    if (keyword.size() < 3 || keyword.substr(keyword.size() - 3) != "OFF")
      fail("expected an OFF header, found '" + std::string(keyword) + "'");
    const std::string_view prefix = keyword.substr(0, keyword.size() - 3);
    if (prefix.find('4') != std::string_view::npos || prefix.find('n') != std::string_view::npos)
      fail("OFF variant '" + std::string(keyword) + "' (4D or nD) is not supported");
    has_st_ = prefix.find("ST") != std::string_view::npos;
    has_color_ = prefix.find('C') != std::string_view::npos;
    has_normal_ = prefix.find('N') != std::string_view::npos;

    std::size_t first = 1;  // counts may follow the keyword on the same line
    if (tokens_.size() == 1) {
      if (!next_tokens()) fail("missing vertex and face counts");
      first = 0;
    }
    if (tokens_.size() < first + 2) fail("expected vertex and face counts");
    int64_t nv = 0, nf = 0;
    if (!parse_int(tokens_[first], nv) || !parse_int(tokens_[first + 1], nf) || nv < 0 || nf < 0)
      fail("bad vertex or face count");
    // A vertex line has at least 6 bytes ("0 0 0\n"), a face line 8 ("3 0 1 2\n"): reject counts the
    // file cannot hold before reserving memory for them.
    const auto size = int64_t(text_size_);
    if (nv > size / 6 + 1 || nf > size / 8 + 1 || 6 * nv + 8 * nf > size + 16)
      fail("header announces " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
           " faces, more than the file can hold");
    vertex_count_ = std::size_t(nv);
    face_count_ = std::size_t(nf);
  }

  void read_vertices() {
    Mesh& mesh = out_.mesh;
    mesh.positions.reserve(vertex_count_);
    const std::size_t expected = 3 + (has_normal_ ? 3 : 0) + (has_st_ ? 2 : 0);
    for (std::size_t v = 0; v < vertex_count_; ++v) {
      if (!next_tokens())
        throw InputError(path_ + ": file ends after " + std::to_string(v) + " of " +
                         std::to_string(vertex_count_) + " vertices (truncated?)");
      const std::size_t color_values = tokens_.size() >= expected ? tokens_.size() - expected : 0;
      if (tokens_.size() < expected || (has_color_ && color_values < 3))
        fail("vertex " + std::to_string(v) + " has " + std::to_string(tokens_.size()) +
             " values, expected at least " + std::to_string(expected + (has_color_ ? 3 : 0)));
      std::size_t i = 0;
      glm::dvec3 p;
      for (int k = 0; k < 3; ++k) p[k] = number(i++, "vertex", v);
      mesh.positions.push_back(p);
      if (has_normal_) {
        glm::vec3 n;
        for (int k = 0; k < 3; ++k) n[k] = float(number(i++, "vertex", v));
        mesh.normals.push_back(n);
      }
      if (has_color_) {
        glm::vec4 c(1.0f);
        const std::size_t nc = std::min<std::size_t>(color_values, 4);
        for (std::size_t k = 0; k < nc; ++k) c[int(k)] = float(number(i++, "vertex", v));
        if (nc == 4) out_.colors_have_alpha = true;
        mesh.colors.push_back(c);
        i = 3 + (has_normal_ ? 3 : 0) + color_values;  // skip extra colour values
      }
      if (has_st_) {
        glm::vec2 t;
        for (int k = 0; k < 2; ++k) t[k] = float(number(i++, "vertex", v));
        mesh.uvs.push_back(t);
      }
    }
  }

  void read_faces() {
    std::vector<uint32_t> polygon;
    for (std::size_t f = 0; f < face_count_; ++f) {
      if (!next_tokens())
        throw InputError(path_ + ": file ends after " + std::to_string(f) + " of " +
                         std::to_string(face_count_) + " faces (truncated?)");
      int64_t n = 0;
      if (!parse_int(tokens_[0], n) || n < 3)
        fail("face " + std::to_string(f) + ": bad vertex count '" + std::string(tokens_[0]) + "'");
      if (int64_t(tokens_.size()) < 1 + n)
        fail("face " + std::to_string(f) + " has " + std::to_string(tokens_.size() - 1) +
             " indices, expected " + std::to_string(n));
      polygon.clear();
      for (int64_t k = 0; k < n; ++k) {
        int64_t index = 0;
        if (!parse_int(tokens_[std::size_t(1 + k)], index))
          fail("face " + std::to_string(f) + ": '" + std::string(tokens_[std::size_t(1 + k)]) +
               "' is not an index");
        if (index < 0 || index >= int64_t(vertex_count_))
          fail("face " + std::to_string(f) + ": vertex index " + std::to_string(index) +
               " is out of range (" + std::to_string(vertex_count_) + " vertices)");
        polygon.push_back(uint32_t(index));
      }
      const std::size_t before = out_.mesh.triangles.size();
      add_polygon(out_, polygon, uint32_t(f));
      // Trailing values after the indices: a face colour (3 or 4 numbers); 1 number is a colour-map
      // index, which has no meaning without Geomview's map, so it is ignored.
      const std::size_t extra = tokens_.size() - std::size_t(1 + n);
      if (extra >= 3) {
        glm::vec4 c(1.0f);
        for (std::size_t k = 0; k < std::min<std::size_t>(extra, 4); ++k)
          c[int(k)] = float(number(std::size_t(1 + n) + k, "face", f));
        if (extra >= 4) face_alpha_ = true;
        face_colors_.resize(before, glm::vec4(1.0f));  // faces before the first coloured one stay white
        face_colors_.insert(face_colors_.end(), out_.mesh.triangles.size() - before, c);
      } else if (!face_colors_.empty()) {
        face_colors_.insert(face_colors_.end(), out_.mesh.triangles.size() - before, glm::vec4(1.0f));
      }
    }
  }

  void finish() {
    Mesh& mesh = out_.mesh;
    if (!mesh.colors.empty()) normalize_file_colors(mesh.colors);
    if (!face_colors_.empty() && mesh.colors.empty()) {
      face_colors_.resize(mesh.triangles.size(), glm::vec4(1.0f));
      normalize_file_colors(face_colors_);
      unweld_with_triangle_colors(mesh, face_colors_);
      out_.colors_have_alpha = face_alpha_;
    }
  }

  const std::string& path_;
  LineReader lines_;
  std::vector<std::string_view> tokens_;
  std::size_t text_size_;
  bool has_st_ = false, has_color_ = false, has_normal_ = false;
  bool face_alpha_ = false;
  std::size_t vertex_count_ = 0, face_count_ = 0;
  std::vector<glm::vec4> face_colors_;
  LoadedMesh out_;
};

}  // namespace

LoadedMesh read_off_ascii(const std::string& path, std::string_view text) {
  return OffParser(path, text).parse();
}

}  // namespace lucent::detail
