// Hand-built BspModels for the renderer tests: quads and triangles with known colours, so expected
// pixels follow in closed form without the builder.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "lucent/render.hpp"

namespace lucent::test {

/// Collects triangles in world space (double), then lays them out as a BspModel: translucent
/// triangles first in the order added, then opaque ones. No BSP nodes (root = kNoChild).
class ModelBuilder {
 public:
  explicit ModelBuilder(glm::dvec3 origin = glm::dvec3(0.0)) : origin_(origin) {}

  uint32_t object(glm::vec4 base_rgba, BlendMode blend = BlendMode::Over, bool translucent = true,
                  std::string texture = "") {
    BspObject o;
    o.name = "object" + std::to_string(objects_.size());
    for (int k = 0; k < 4; ++k) o.base_rgba[k] = base_rgba[k];
    o.blend = uint8_t(blend);
    o.translucent = translucent;
    o.texture = std::move(texture);
    objects_.push_back(o);
    return uint32_t(objects_.size() - 1);
  }

  struct Corner {
    glm::dvec3 p;
    glm::vec2 uv{0.0f};
  };

  void triangle(uint32_t object, Corner a, Corner b, Corner c, glm::u8vec4 color = glm::u8vec4(255)) {
    tris_.push_back({object, {a, b, c}, color});
  }

  /// p0..p3 counter-clockwise; UVs (0,0), (1,0), (1,1), (0,1).
  void quad(uint32_t object, glm::dvec3 p0, glm::dvec3 p1, glm::dvec3 p2, glm::dvec3 p3,
            glm::u8vec4 color = glm::u8vec4(255)) {
    triangle(object, {p0, {0, 0}}, {p1, {1, 0}}, {p2, {1, 1}}, color);
    triangle(object, {p0, {0, 0}}, {p2, {1, 1}}, {p3, {0, 1}}, color);
  }

  /// Axis-aligned square in the plane z = `z`, centred at (cx, cy), half size h.
  void square(uint32_t object, double cx, double cy, double z, double h,
              glm::u8vec4 color = glm::u8vec4(255)) {
    quad(object, {cx - h, cy - h, z}, {cx + h, cy - h, z}, {cx + h, cy + h, z}, {cx - h, cy + h, z}, color);
  }

  BspModel build() const {
    BspModel m;
    for (int k = 0; k < 3; ++k) m.origin[k] = origin_[k];
    m.objects = objects_;
    std::vector<const Tri*> order;
    for (const Tri& t : tris_)
      if (objects_[t.object].translucent) order.push_back(&t);
    m.translucent_triangles = uint32_t(order.size());
    for (const Tri& t : tris_)
      if (!objects_[t.object].translucent) order.push_back(&t);
    bool first = true;
    for (const Tri* t : order) {
      const glm::dvec3 e1 = t->c[1].p - t->c[0].p, e2 = t->c[2].p - t->c[0].p;
      const glm::vec3 n = glm::vec3(glm::normalize(glm::cross(e1, e2)));
      for (const Corner& c : t->c) {
        m.indices.push_back(uint32_t(m.positions.size() / 3));
        for (int k = 0; k < 3; ++k) {
          m.positions.push_back(float(c.p[k] - origin_[k]));
          m.normals.push_back(n[k]);
          const double w = double(m.positions.back()) + origin_[k];
          m.bounds_min[k] = first ? w : std::min(m.bounds_min[k], w);
          m.bounds_max[k] = first ? w : std::max(m.bounds_max[k], w);
        }
        first = false;
        for (int k = 0; k < 4; ++k) m.colors.push_back(t->color[k]);
        m.uvs.push_back(c.uv.x);
        m.uvs.push_back(c.uv.y);
      }
      m.triangle_object.push_back(t->object);
      m.triangle_source.push_back(uint32_t(m.triangle_source.size()));
    }
    return m;
  }

 private:
  struct Tri {
    uint32_t object;
    std::array<Corner, 3> c;
    glm::u8vec4 color;
  };
  glm::dvec3 origin_;
  std::vector<BspObject> objects_;
  std::vector<Tri> tris_;
};

inline std::vector<uint32_t> iota_order(uint32_t n) {
  std::vector<uint32_t> v(n);
  for (uint32_t i = 0; i < n; ++i) v[i] = i;
  return v;
}

inline std::vector<uint32_t> reversed(std::vector<uint32_t> v) {
  std::reverse(v.begin(), v.end());
  return v;
}

/// Looks at the origin from +Z.
inline Camera front_camera(double distance = 5.0, bool orthographic = false) {
  Camera c;
  c.name = "front";
  c.eye = {0.0, 0.0, distance};
  c.target = {0.0, 0.0, 0.0};
  c.fov_deg = 45.0;
  c.orthographic = orthographic;
  return c;
}

inline RenderSettings small_settings(int size = 64, int blend = -1) {
  RenderSettings s;
  s.width = s.height = size;
  s.blend = blend;
  return s;
}

}  // namespace lucent::test
