// load_scene: a JSON scene file (format in data/scenes/README.md) or a bare mesh file, into a Scene.
//
// Every problem is an InputError "<file>: <element>: <problem>", the element written as a JSON path
// (`objects[2].color`), so that a user can find it in the file. nlohmann-json stays in this file (and
// generators.cpp, which parses generator parameters).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "lucent/geometry.hpp"
#include "mesh_ops.hpp"
#include "mesh_readers.hpp"
#include "palette.hpp"

namespace lucent {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

// What an object entry (or a bare mesh) asks for, beyond its geometry.
struct ObjectSettings {
  std::string name;
  glm::dmat4 transform{1.0};
  std::optional<glm::vec4> color;
  std::optional<ColorBy> color_by;
  std::optional<bool> translucent;
  std::optional<BlendMode> blend;
  std::string texture;             // resolved path, empty = none
  std::string translucent_groups;  // group-name suffix, empty = not split
};

class SceneFileReader {
 public:
  SceneFileReader(const std::string& path, const LoadOptions& options) : path_(path), options_(options) {}

  Scene read() {
    const json root = parse_file();
    if (!root.is_object()) fail("(top level)", "expected a JSON object");
    for (const auto& item : root.items())
      if (item.key() != "objects" && item.key() != "cameras" && item.key() != "mirrors" &&
          item.key() != "description")
        fail(item.key(), "unknown key (expected objects, cameras, mirrors, description)");
    if (!root.contains("objects") || !root["objects"].is_array() || root["objects"].empty())
      fail("objects", "expected a non-empty array of objects");

    scene_.source = path_;
    const json& objects = root["objects"];
    for (std::size_t i = 0; i < objects.size(); ++i)
      read_object(objects[i], "objects[" + std::to_string(i) + "]");
    if (root.contains("cameras")) {
      const json& cameras = root["cameras"];
      if (!cameras.is_array()) fail("cameras", "expected an array");
      for (std::size_t i = 0; i < cameras.size(); ++i)
        scene_.cameras.push_back(read_camera(cameras[i], "cameras[" + std::to_string(i) + "]", i));
    }
    if (root.contains("mirrors")) {
      const json& mirrors = root["mirrors"];
      if (!mirrors.is_array()) fail("mirrors", "expected an array");
      for (std::size_t i = 0; i < mirrors.size(); ++i)
        scene_.mirrors.push_back(read_mirror(mirrors[i], "mirrors[" + std::to_string(i) + "]", i));
      if (!options_.mirrors) scene_.mirrors.clear();
    }
    validate_scene(scene_);
    if (scene_.cameras.empty()) {
      scene_.cameras = default_cameras(scene_.bounds());
      scene_.cameras.insert(scene_.cameras.end(), generator_cameras_.begin(), generator_cameras_.end());
    }
    return std::move(scene_);
  }

 private:
  [[noreturn]] void fail(const std::string& element, const std::string& problem) const {
    throw InputError(path_ + ": " + element + ": " + problem);
  }

  json parse_file() const {
    std::ifstream in(path_, std::ios::binary);
    if (!in) throw InputError(path_ + ": cannot open file");
    std::ostringstream text;
    text << in.rdbuf();
    if (text.str().empty()) throw InputError(path_ + ": file is empty");
    try {
      return json::parse(text.str());
    } catch (const json::exception& e) {
      throw InputError(path_ + ": invalid JSON: " + e.what());
    }
  }

  std::string resolve(const std::string& relative) const {
    const fs::path p(relative);
    if (p.is_absolute()) return relative;
    const fs::path dir = fs::path(path_).parent_path();
    return dir.empty() ? relative : (dir / p).string();
  }

  // ---- typed field readers ----

  double number(const json& j, const std::string& element) const {
    if (!j.is_number()) fail(element, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(element, "expected a finite number");
    return v;
  }

  glm::dvec3 vec3(const json& j, const std::string& element) const {
    if (!j.is_array() || j.size() != 3) fail(element, "expected an array of 3 numbers");
    return {number(j[0], element + "[0]"), number(j[1], element + "[1]"), number(j[2], element + "[2]")};
  }

  std::string string(const json& j, const std::string& element) const {
    if (!j.is_string()) fail(element, "expected a string");
    return j.get<std::string>();
  }

  bool boolean(const json& j, const std::string& element) const {
    if (!j.is_boolean()) fail(element, "expected true or false");
    return j.get<bool>();
  }

  glm::vec4 color(const json& j, const std::string& element) const {
    if (!j.is_array() || (j.size() != 3 && j.size() != 4))
      fail(element, "expected [r, g, b] or [r, g, b, a] with components in [0, 1]");
    glm::vec4 c(1.0f);
    for (std::size_t k = 0; k < j.size(); ++k) {
      const std::string e = element + "[" + std::to_string(k) + "]";
      const double v = number(j[k], e);
      if (v < 0.0 || v > 1.0) fail(e, "colour component " + json(v).dump() + " is outside [0, 1]");
      c[int(k)] = float(v);
    }
    if (j.size() == 3) c.a = options_.default_alpha;
    return c;
  }

  BlendMode blend(const json& j, const std::string& element) const {
    const std::string s = string(j, element);
    if (s == "over") return BlendMode::Over;
    if (s == "premultiplied") return BlendMode::Premultiplied;
    if (s == "transmit") return BlendMode::Transmit;
    if (s == "additive") return BlendMode::Additive;
    fail(element, "unknown blend mode '" + s + "' (expected over, premultiplied, transmit or additive)");
  }

  ColorBy color_by(const json& j, const std::string& element) const {
    const std::string s = string(j, element);
    if (s == "part") return ColorBy::Part;
    if (s == "face") return ColorBy::Face;
    if (s == "none") return ColorBy::None;
    fail(element, "unknown colouring '" + s + "' (expected part, face or none)");
  }

  // Rotation about a unit axis (Rodrigues); quarter turns use exact sines so that they stay exact.
  static glm::dmat4 rotation(glm::dvec3 axis, double degrees) {
    axis = glm::normalize(axis);
    double c = std::cos(glm::radians(degrees)), s = std::sin(glm::radians(degrees));
    const double quarters = degrees / 90.0;
    if (quarters == std::floor(quarters)) {
      const int q = int(std::fmod(std::fmod(quarters, 4.0) + 4.0, 4.0));
      const double kCos[4] = {1.0, 0.0, -1.0, 0.0}, kSin[4] = {0.0, 1.0, 0.0, -1.0};
      c = kCos[q];
      s = kSin[q];
    }
    glm::dmat3 r(c);
    const glm::dmat3 cross(0.0, axis.z, -axis.y, -axis.z, 0.0, axis.x, axis.y, -axis.x, 0.0);  // columns
    r += s * cross + (1.0 - c) * glm::outerProduct(axis, axis);
    return glm::dmat4(r);
  }

  glm::dmat4 transform(const json& j, const std::string& element) const {
    if (!j.is_object()) fail(element, "expected an object with translate/rotate/scale or matrix");
    glm::dmat4 m(1.0);
    if (j.contains("matrix")) {
      for (const auto& item : j.items())
        if (item.key() != "matrix") fail(element + "." + item.key(), "cannot be combined with matrix");
      const json& a = j["matrix"];
      if (!a.is_array() || a.size() != 16) fail(element + ".matrix", "expected 16 numbers (row-major)");
      for (int row = 0; row < 4; ++row)
        for (int col = 0; col < 4; ++col)
          m[col][row] = number(a[std::size_t(row * 4 + col)],
                               element + ".matrix[" + std::to_string(row * 4 + col) + "]");
      if (m[0][3] != 0.0 || m[1][3] != 0.0 || m[2][3] != 0.0 || m[3][3] != 1.0)
        fail(element + ".matrix", "last row must be 0 0 0 1 (affine transforms only)");
    } else {
      glm::dmat4 scale(1.0), rotate(1.0), translate(1.0);
      for (const auto& item : j.items()) {
        const std::string e = element + "." + item.key();
        if (item.key() == "translate") {
          translate[3] = glm::dvec4(vec3(item.value(), e), 1.0);
        } else if (item.key() == "rotate") {
          const json& r = item.value();
          if (!r.is_array() || r.size() != 4) fail(e, "expected [axis_x, axis_y, axis_z, degrees]");
          const glm::dvec3 axis(number(r[0], e + "[0]"), number(r[1], e + "[1]"), number(r[2], e + "[2]"));
          if (axis == glm::dvec3(0.0)) fail(e, "rotation axis is zero");
          rotate = rotation(axis, number(r[3], e + "[3]"));
        } else if (item.key() == "scale") {
          const glm::dvec3 s =
              item.value().is_array() ? vec3(item.value(), e) : glm::dvec3(number(item.value(), e));
          scale = glm::dmat4(glm::dmat3(s.x, 0.0, 0.0, 0.0, s.y, 0.0, 0.0, 0.0, s.z));
        } else {
          fail(e, "unknown key (expected translate, rotate, scale or matrix)");
        }
      }
      m = translate * rotate * scale;  // scale first, then rotate, then translate
    }
    if (glm::determinant(glm::dmat3(m)) == 0.0) fail(element, "transform is singular (flattens the object)");
    return m;
  }

  Camera read_camera(const json& j, const std::string& element, std::size_t index) const {
    if (!j.is_object()) fail(element, "expected an object");
    Camera cam;
    cam.name = "camera" + std::to_string(index);
    for (const auto& item : j.items()) {
      const std::string e = element + "." + item.key();
      if (item.key() == "name")
        cam.name = string(item.value(), e);
      else if (item.key() == "eye")
        cam.eye = vec3(item.value(), e);
      else if (item.key() == "target")
        cam.target = vec3(item.value(), e);
      else if (item.key() == "up")
        cam.up = vec3(item.value(), e);
      else if (item.key() == "fov")
        cam.fov_deg = number(item.value(), e);
      else if (item.key() == "orthographic")
        cam.orthographic = boolean(item.value(), e);
      else
        fail(e, "unknown key (expected name, eye, target, up, fov, orthographic)");
    }
    return cam;
  }

  Mirror read_mirror(const json& j, const std::string& element, std::size_t index) const {
    if (!j.is_object()) fail(element, "expected an object");
    std::string name = "mirror" + std::to_string(index);
    std::vector<glm::dvec3> polygon;
    glm::vec4 rgba(0.0f);
    for (const auto& item : j.items()) {
      const std::string e = element + "." + item.key();
      if (item.key() == "name") {
        name = string(item.value(), e);
      } else if (item.key() == "polygon") {
        if (!item.value().is_array()) fail(e, "expected an array of [x, y, z] corners");
        for (std::size_t k = 0; k < item.value().size(); ++k)
          polygon.push_back(vec3(item.value()[k], e + "[" + std::to_string(k) + "]"));
      } else if (item.key() == "color") {
        rgba = color(item.value(), e);
        if (item.value().size() == 3) rgba.a = 0.0f;
      } else {
        fail(e, "unknown key (expected name, polygon, color)");
      }
    }
    try {
      return make_mirror(name, polygon, rgba);
    } catch (const InputError& err) {
      fail(element, err.what());
    }
  }

  // ---- objects ----

  void read_object(const json& j, const std::string& element) {
    if (!j.is_object()) fail(element, "expected an object");
    ObjectSettings settings;
    std::string mesh_path, generator;
    json params = json::object();
    for (const auto& item : j.items()) {
      const std::string& key = item.key();
      const json& v = item.value();
      const std::string e = element + "." + key;
      if (key == "name")
        settings.name = string(v, e);
      else if (key == "mesh")
        mesh_path = string(v, e);
      else if (key == "generator")
        generator = string(v, e);
      else if (key == "params") {
        if (!v.is_object()) fail(e, "expected an object");
        params = v;
      } else if (key == "transform")
        settings.transform = transform(v, e);
      else if (key == "color")
        settings.color = color(v, e);
      else if (key == "translucent")
        settings.translucent = boolean(v, e);
      else if (key == "texture") {
        settings.texture = resolve(string(v, e));
        if (!std::ifstream(settings.texture)) fail(e, "cannot open '" + settings.texture + "'");
      } else if (key == "blend")
        settings.blend = blend(v, e);
      else if (key == "color_by")
        settings.color_by = color_by(v, e);
      else if (key == "translucent_groups") {
        settings.translucent_groups = string(v, e);
        if (settings.translucent_groups.empty()) fail(e, "expected a non-empty group-name suffix");
      } else {
        fail(e,
             "unknown key (expected name, mesh, generator, params, transform, color, translucent, texture, "
             "blend, color_by, translucent_groups)");
      }
    }
    if (mesh_path.empty() == generator.empty()) fail(element, "needs exactly one of mesh and generator");
    if (!generator.empty()) {
      if (settings.name.empty()) settings.name = generator;
      if (!settings.translucent_groups.empty())
        fail(element + ".translucent_groups", "only applies to mesh files with groups");
      add_generated(generator, params, settings, element);
      return;
    }
    if (j.contains("params")) fail(element + ".params", "only applies to generators");
    if (is_gltf_path(mesh_path)) {
      if (!settings.translucent_groups.empty())
        fail(element + ".translucent_groups", "does not apply to glTF files (their materials say)");
      detail::GltfContent content;
      try {
        content = detail::read_gltf(resolve(mesh_path), options_.strict);
      } catch (const InputError& e) {
        fail(element + ".mesh", e.what());
      }
      add_gltf(std::move(content), settings);
      return;
    }
    if (settings.name.empty()) settings.name = fs::path(mesh_path).stem().string();
    detail::LoadedMesh loaded;
    try {
      loaded = detail::load_mesh_detailed(resolve(mesh_path));
    } catch (const InputError& e) {
      fail(element + ".mesh", e.what());
    }
    add_mesh(std::move(loaded), settings, element);
  }

  void add_generated(const std::string& generator, const json& params, const ObjectSettings& settings,
                     const std::string& element) {
    Scene generated;
    try {
      generated = generate_scene(generator, params.dump());
    } catch (const InputError& e) {
      fail(element + (params.empty() ? ".generator" : ".params"), e.what());
    }
    scene_.stats.dropped_degenerate += generated.stats.dropped_degenerate;
    for (Object& o : generated.objects) {
      detail::transform_mesh(o.mesh, settings.transform);
      o.name = generated.objects.size() == 1 ? settings.name : settings.name + "/" + o.name;
      if (settings.translucent) o.translucent = *settings.translucent;
      const float alpha = o.translucent ? options_.default_alpha : 1.0f;
      if (settings.color_by) {
        detail::LoadedMesh loaded;
        loaded.mesh = std::move(o.mesh);
        loaded.mesh.colors.clear();
        next_color_ += detail::color_mesh(loaded, *settings.color_by, alpha, next_color_);
        o.mesh = std::move(loaded.mesh);
        const glm::vec4 fallback = *settings.color_by == ColorBy::None
                                       ? detail::palette_color(next_color_++, alpha)
                                       : glm::vec4(1.0f);
        o.material.base_rgba = settings.color.value_or(fallback);
      } else if (settings.color) {
        o.mesh.colors.clear();
        o.material.base_rgba = *settings.color;
      } else if (o.mesh.colors.empty()) {
        // Each generator numbers its colours from 0; renumber so objects stay distinct scene-wide.
        o.material.base_rgba = detail::palette_color(next_color_++, o.material.base_rgba.a);
      }
      o.material.blend = settings.blend.value_or(BlendMode::Over);
      o.material.texture = settings.texture;
      scene_.objects.push_back(std::move(o));
    }
    for (Camera cam : generated.cameras) {
      cam.name = settings.name + "/" + cam.name;
      cam.eye = glm::dvec3(settings.transform * glm::dvec4(cam.eye, 1.0));
      cam.target = glm::dvec3(settings.transform * glm::dvec4(cam.target, 1.0));
      cam.up = glm::dmat3(settings.transform) * cam.up;
      generator_cameras_.push_back(cam);
    }
  }

 public:
  // The objects of a glTF file, each with its mapped material; what the scene file sets replaces it
  // (colour, colouring, translucent, blend, texture), and its transform applies after the file's nodes.
  // With a name, objects are called `name/node/mesh/material`. glTF cameras count as default cameras.
  void add_gltf(detail::GltfContent content, const ObjectSettings& settings) {
    for (detail::GltfPart& part : content.parts) {
      detail::transform_mesh(part.mesh.mesh, settings.transform);
      Object o;
      o.name = settings.name.empty() ? part.name : settings.name + "/" + part.name;
      o.translucent = settings.translucent.value_or(part.translucent);
      o.material = part.material;
      if (settings.blend) o.material.blend = *settings.blend;
      if (!settings.texture.empty()) o.material.texture = settings.texture;
      const float alpha = o.translucent ? options_.default_alpha : 1.0f;
      if (settings.color_by) {
        part.mesh.mesh.colors.clear();
        if (*settings.color_by == ColorBy::None)
          o.material.base_rgba = settings.color.value_or(detail::palette_color(next_color_++, alpha));
        else {
          next_color_ += detail::color_mesh(part.mesh, *settings.color_by, alpha, next_color_);
          o.material.base_rgba = settings.color.value_or(glm::vec4(1.0f));
        }
      } else if (settings.color) {
        part.mesh.mesh.colors.clear();
        o.material.base_rgba = *settings.color;
      }
      o.mesh = std::move(part.mesh.mesh);
      scene_.objects.push_back(std::move(o));
    }
    for (Camera cam : content.cameras) {
      cam.eye = glm::dvec3(settings.transform * glm::dvec4(cam.eye, 1.0));
      cam.target = glm::dvec3(settings.transform * glm::dvec4(cam.target, 1.0));
      cam.up = glm::dmat3(settings.transform) * cam.up;
      generator_cameras_.push_back(cam);
    }
    scene_.warnings.insert(scene_.warnings.end(), content.warnings.begin(), content.warnings.end());
  }

  // Also the whole job for a bare mesh file (load_bare_mesh).
  void add_mesh(detail::LoadedMesh loaded, const ObjectSettings& settings, const std::string& element) {
    detail::transform_mesh(loaded.mesh, settings.transform);
    if (settings.translucent_groups.empty()) {
      finish_object(std::move(loaded), settings.name, settings.translucent.value_or(true), settings);
      return;
    }
    // One mesh, two objects: the groups whose name ends in the suffix are translucent, the rest opaque.
    const std::string e = element + ".translucent_groups";
    if (settings.translucent) fail(e, "cannot be combined with translucent");
    const Mesh& mesh = loaded.mesh;
    if (mesh.triangle_group.empty()) fail(e, "the mesh has no groups (OBJ g/o lines)");
    const std::string& suffix = settings.translucent_groups;
    std::vector<bool> group_matches(mesh.group_names.size());
    bool any = false;
    for (std::size_t g = 0; g < mesh.group_names.size(); ++g) {
      const std::string& n = mesh.group_names[g];
      group_matches[g] =
          n.size() >= suffix.size() && n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0;
      any = any || group_matches[g];
    }
    if (!any) fail(e, "no group name ends with '" + suffix + "'");
    std::vector<bool> keep(mesh.triangles.size()), keep_opaque(mesh.triangles.size());
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      keep[t] = group_matches[mesh.triangle_group[t]];
      keep_opaque[t] = !keep[t];
    }
    detail::LoadedMesh translucent = detail::extract_triangles(loaded, keep);
    detail::LoadedMesh opaque = detail::extract_triangles(loaded, keep_opaque);
    finish_object(std::move(translucent), settings.name, true, settings);
    if (!opaque.mesh.triangles.empty())
      finish_object(std::move(opaque), settings.name + "/opaque", false, settings);
  }

  Scene take_scene() { return std::move(scene_); }
  std::vector<Camera> take_cameras() { return std::move(generator_cameras_); }

 private:
  // Material and colours (the rules are in data/scenes/README.md, "Colours").
  void finish_object(detail::LoadedMesh loaded, const std::string& name, bool translucent,
                     const ObjectSettings& settings) {
    Object o;
    o.name = name;
    o.translucent = translucent;
    o.material.blend = settings.blend.value_or(BlendMode::Over);
    o.material.texture = settings.texture;
    const float alpha = translucent ? options_.default_alpha : 1.0f;
    if (!loaded.mesh.colors.empty()) {
      o.material.base_rgba =
          settings.color.value_or(glm::vec4(1.0f, 1.0f, 1.0f, loaded.colors_have_alpha ? 1.0f : alpha));
    } else if (settings.color && !settings.color_by) {
      o.material.base_rgba = *settings.color;
    } else {
      const ColorBy mode = settings.color_by.value_or(options_.color_by);
      if (mode == ColorBy::None) {
        o.material.base_rgba = settings.color.value_or(detail::palette_color(next_color_++, alpha));
      } else {
        next_color_ += detail::color_mesh(loaded, mode, alpha, next_color_);
        o.material.base_rgba = settings.color.value_or(glm::vec4(1.0f));
      }
    }
    o.mesh = std::move(loaded.mesh);
    scene_.objects.push_back(std::move(o));
  }

  const std::string& path_;
  const LoadOptions& options_;
  Scene scene_;
  std::vector<Camera> generator_cameras_;
  uint32_t next_color_ = 0;
};

// A bare glTF file: its objects, materials and cameras (default cameras when it has none).
Scene load_bare_gltf(const std::string& path, const LoadOptions& options) {
  SceneFileReader reader(path, options);
  reader.add_gltf(detail::read_gltf(path, options.strict), ObjectSettings{});
  Scene scene = reader.take_scene();
  scene.source = path;
  validate_scene(scene);
  if (scene.cameras.empty()) scene.cameras = reader.take_cameras();
  if (scene.cameras.empty()) scene.cameras = default_cameras(scene.bounds());
  return scene;
}

Scene load_bare_mesh(const std::string& path, const LoadOptions& options) {
  SceneFileReader reader(path, options);
  ObjectSettings settings;
  settings.name = fs::path(path).stem().string();
  reader.add_mesh(detail::load_mesh_detailed(path), settings, "mesh");
  Scene scene = reader.take_scene();
  scene.source = path;
  validate_scene(scene);
  scene.cameras = default_cameras(scene.bounds());
  return scene;
}

}  // namespace

Mirror make_mirror(const std::string& name, const std::vector<glm::dvec3>& polygon, const glm::vec4& color) {
  auto fail = [&](const std::string& problem) { throw InputError("mirror '" + name + "': " + problem); };
  const std::size_t n = polygon.size();
  if (n < 3) fail("a polygon needs at least 3 corners, it has " + std::to_string(n));
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(polygon[i].x) || !std::isfinite(polygon[i].y) || !std::isfinite(polygon[i].z))
      fail("corner " + std::to_string(i) + " is not finite");
  for (int k = 0; k < 4; ++k)
    if (!(color[k] >= 0.0f && color[k] <= 1.0f))
      fail("colour component " + std::to_string(k) + " is outside [0, 1]");
  // Newell's normal: exact for a planar polygon, the best-fit direction otherwise.
  glm::dvec3 normal(0.0), centre(0.0);
  double size = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec3 &a = polygon[i], &b = polygon[(i + 1) % n];
    normal += glm::dvec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
    centre += a / double(n);
    size = std::max(size, glm::length(b - a));
  }
  const double length = glm::length(normal);
  if (!(length > 1e-12 * size * size) || !(size > 0.0)) fail("the polygon has no area");
  Mirror m;
  m.name = name;
  m.polygon = polygon;
  m.color = color;
  m.normal = normal / length;
  m.offset = -glm::dot(m.normal, centre);
  for (std::size_t i = 0; i < n; ++i)
    if (std::abs(m.side(polygon[i])) > 1e-9 * size)
      fail("corner " + std::to_string(i) + " is off the polygon's plane by " +
           std::to_string(std::abs(m.side(polygon[i]))) + ": the polygon is not planar");
  // Convex: every turn is to the left about the normal, and the turns add up to one full turn.
  double turning = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec3 e0 = polygon[(i + 1) % n] - polygon[i], e1 = polygon[(i + 2) % n] - polygon[(i + 1) % n];
    const double cross = glm::dot(glm::cross(e0, e1), m.normal);
    if (cross < -1e-12 * size * size || glm::length(e0) == 0.0)
      fail("the polygon is not convex at corner " + std::to_string((i + 1) % n));
    turning += std::atan2(cross, glm::dot(e0, e1));
  }
  if (std::abs(turning - 6.283185307179586) > 1e-6)
    fail("the polygon is not convex (it winds more than once)");
  return m;
}

Scene load_scene(const std::string& path, const LoadOptions& options) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".json") return SceneFileReader(path, options).read();
  if (is_gltf_path(path)) return load_bare_gltf(path, options);
  return load_bare_mesh(path, options);
}

}  // namespace lucent
