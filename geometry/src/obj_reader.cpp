// Wavefront OBJ reader, keeping coordinates as exact doubles.
//
// Reads `v x y z [w]` (also the common `v x y z r g b [a]` colour extension), `vt u v`, `vn x y z`,
// `f` with `v`, `v/vt`, `v//vn` and `v/vt/vn` corners (negative indices count back from the latest
// element), and `g`/`o` group names, kept per triangle. Polygons are fan-triangulated. Every distinct
// (v, vt, vn) corner becomes one output vertex, so UV and normal seams stay separate vertices. A normal
// or UV array is kept only when every corner has one. Materials (`mtllib`, `usemtl`), smoothing groups,
// lines and points are ignored.
#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

#include "mesh_readers.hpp"
#include "text_parse.hpp"

namespace lucent::detail {
namespace {

struct Corner {
  int64_t v = -1, vt = -1, vn = -1;  // zero-based, -1 = absent
  bool operator==(const Corner& o) const { return v == o.v && vt == o.vt && vn == o.vn; }
};

struct CornerHash {
  std::size_t operator()(const Corner& c) const {
    uint64_t h = uint64_t(c.v) * 0x9E3779B97F4A7C15ull;
    h ^= uint64_t(c.vt) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
    h ^= uint64_t(c.vn) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
    return std::size_t(h);
  }
};

class ObjParser {
 public:
  ObjParser(const std::string& path, std::string_view text) : path_(path), lines_(text) {}

  LoadedMesh parse() {
    std::string_view line;
    while (lines_.next(line)) {
      const std::size_t hash = line.find('#');
      if (hash != std::string_view::npos) line = line.substr(0, hash);
      split_tokens(line, tokens_);
      if (tokens_.empty()) continue;
      const std::string_view key = tokens_[0];
      if (key == "v") {
        read_position();
      } else if (key == "vt") {
        read_uv();
      } else if (key == "vn") {
        read_normal();
      } else if (key == "f") {
        read_face();
      } else if (key == "g" || key == "o") {
        set_group();
      }
    }
    return finish();
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(path_ + ": line " + std::to_string(lines_.line_number()) + ": " + what);
  }

  double number(std::size_t i) const {
    double v = 0.0;
    if (!parse_double(tokens_[i], v)) fail("'" + std::string(tokens_[i]) + "' is not a number");
    if (!std::isfinite(v))
      fail(std::string(tokens_[0]) + " " + std::to_string(element_index()) + " has a non-finite value");
    return v;
  }

  std::size_t element_index() const {
    const std::string_view key = tokens_[0];
    return key == "v"    ? positions_.size()
           : key == "vt" ? uvs_.size()
           : key == "vn" ? normals_.size()
                         : faces_;
  }

  void read_position() {
    const std::size_t n = tokens_.size() - 1;
    if (n < 3)
      fail("vertex " + std::to_string(positions_.size()) + " has " + std::to_string(n) +
           " coordinates, expected 3");
    glm::dvec3 p(number(1), number(2), number(3));
    if (n == 4) {
      // Homogeneous weight: only w = 1 keeps the coordinates exact, which is what files write.
      const double w = number(4);
      if (w == 0.0) fail("vertex " + std::to_string(positions_.size()) + " has weight 0");
      if (w != 1.0) p /= w;
    }
    if (n >= 6) {
      glm::vec4 c(float(number(4)), float(number(5)), float(number(6)), n >= 7 ? float(number(7)) : 1.0f);
      if (n >= 7) colors_have_alpha_ = true;
      colors_.resize(positions_.size(), glm::vec4(1.0f));
      colors_.push_back(c);
    }
    positions_.push_back(p);
  }

  void read_uv() {
    if (tokens_.size() < 2) fail("texture coordinate " + std::to_string(uvs_.size()) + " has no values");
    uvs_.emplace_back(float(number(1)), tokens_.size() >= 3 ? float(number(2)) : 0.0f);
  }

  void read_normal() {
    if (tokens_.size() < 4) fail("normal " + std::to_string(normals_.size()) + " has fewer than 3 values");
    normals_.emplace_back(float(number(1)), float(number(2)), float(number(3)));
  }

  void set_group() {
    std::string name;
    for (std::size_t i = 1; i < tokens_.size(); ++i) {
      if (i > 1) name += ' ';
      name += tokens_[i];
    }
    auto [it, inserted] = group_index_.emplace(name, uint32_t(group_names_.size()));
    if (inserted) group_names_.push_back(name);
    current_group_ = it->second;
    have_groups_ = true;
  }

  // OBJ indices are 1-based; negative ones count back from the end of what has been read so far.
  int64_t resolve(std::string_view token, std::size_t count, const char* what) const {
    int64_t i = 0;
    if (!parse_int(token, i))
      fail("face " + std::to_string(faces_) + ": '" + std::string(token) + "' is not an index");
    const int64_t resolved = i > 0 ? i - 1 : int64_t(count) + i;
    if (i == 0 || resolved < 0 || resolved >= int64_t(count))
      fail("face " + std::to_string(faces_) + ": " + what + " index " + std::to_string(i) +
           " is out of range (" + std::to_string(count) + " defined)");
    return resolved;
  }

  void read_face() {
    if (tokens_.size() < 4) fail("face " + std::to_string(faces_) + " has fewer than 3 vertices");
    polygon_.clear();
    for (std::size_t i = 1; i < tokens_.size(); ++i) {
      const std::string_view token = tokens_[i];
      const std::size_t s1 = token.find('/');
      const std::size_t s2 = s1 == std::string_view::npos ? s1 : token.find('/', s1 + 1);
      Corner c;
      c.v = resolve(token.substr(0, s1), positions_.size(), "vertex");
      if (s1 != std::string_view::npos) {
        const std::string_view vt = token.substr(s1 + 1, s2 == std::string_view::npos ? s2 : s2 - s1 - 1);
        if (!vt.empty()) c.vt = resolve(vt, uvs_.size(), "texture coordinate");
        if (s2 != std::string_view::npos) c.vn = resolve(token.substr(s2 + 1), normals_.size(), "normal");
      }
      all_have_uv_ = all_have_uv_ && c.vt >= 0;
      all_have_normal_ = all_have_normal_ && c.vn >= 0;
      auto [it, inserted] = corner_index_.emplace(c, uint32_t(corners_.size()));
      if (inserted) corners_.push_back(c);
      polygon_.push_back(it->second);
    }
    const std::size_t before = out_.mesh.triangles.size();
    add_polygon(out_, polygon_, uint32_t(faces_++));
    triangle_group_.insert(triangle_group_.end(), out_.mesh.triangles.size() - before, current_group_);
  }

  LoadedMesh finish() {
    Mesh& mesh = out_.mesh;
    const bool has_colors = !colors_.empty();
    colors_.resize(positions_.size(), glm::vec4(1.0f));
    mesh.positions.reserve(corners_.size());
    for (const Corner& c : corners_) {
      mesh.positions.push_back(positions_[std::size_t(c.v)]);
      if (has_colors) mesh.colors.push_back(colors_[std::size_t(c.v)]);
      if (all_have_uv_) mesh.uvs.push_back(uvs_[std::size_t(c.vt)]);
      if (all_have_normal_) mesh.normals.push_back(normals_[std::size_t(c.vn)]);
    }
    if (has_colors) normalize_file_colors(mesh.colors);
    out_.colors_have_alpha = colors_have_alpha_;
    if (have_groups_) {
      // Faces before the first g/o line belong to an unnamed group.
      if (std::find(triangle_group_.begin(), triangle_group_.end(), kNoGroup) != triangle_group_.end()) {
        auto [it, inserted] = group_index_.emplace("", uint32_t(group_names_.size()));
        if (inserted) group_names_.push_back("");
        std::replace(triangle_group_.begin(), triangle_group_.end(), kNoGroup, it->second);
      }
      mesh.triangle_group = std::move(triangle_group_);
      mesh.group_names = std::move(group_names_);
    }
    return std::move(out_);
  }

  static constexpr uint32_t kNoGroup = ~uint32_t(0);

  const std::string& path_;
  LineReader lines_;
  std::vector<std::string_view> tokens_;
  std::vector<glm::dvec3> positions_;
  std::vector<glm::vec4> colors_;
  std::vector<glm::vec2> uvs_;
  std::vector<glm::vec3> normals_;
  std::vector<Corner> corners_;
  std::unordered_map<Corner, uint32_t, CornerHash> corner_index_;
  std::vector<uint32_t> polygon_;
  std::vector<uint32_t> triangle_group_;
  std::vector<std::string> group_names_;
  std::unordered_map<std::string, uint32_t> group_index_;
  uint32_t current_group_ = kNoGroup;
  bool have_groups_ = false;
  bool all_have_uv_ = true, all_have_normal_ = true;
  bool colors_have_alpha_ = false;
  std::size_t faces_ = 0;
  LoadedMesh out_;
};

}  // namespace

LoadedMesh read_obj(const std::string& path, std::string_view text) {
  return ObjParser(path, text).parse();
}

}  // namespace lucent::detail
