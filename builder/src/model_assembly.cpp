// Scene objects to BspModel arrays: attribute defaults, float positions relative to the origin, RGBA8.
#include "model_assembly.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "huge_pages.hpp"
#include "lucent/build.hpp"

namespace lucent::detail {
namespace {

uint8_t to_unorm8(float x) {
  float c = std::min(1.0f, std::max(0.0f, x));
  return static_cast<uint8_t>(std::lround(c * 255.0f));
}

}  // namespace

std::vector<VertexAttributes> object_attributes(const Mesh& mesh) {
  const std::size_t n = mesh.positions.size();
  std::vector<VertexAttributes> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!mesh.colors.empty()) out[i].color = mesh.colors[i];
    if (!mesh.uvs.empty()) out[i].uv = mesh.uvs[i];
    if (!mesh.normals.empty()) out[i].normal = mesh.normals[i];
  }
  if (!mesh.normals.empty()) return out;

  // Smooth normals: accumulate face normals (area weighted) per position, so that vertices duplicated at
  // colour or UV seams still share one normal.
  std::map<std::array<double, 3>, glm::dvec3> sum;
  for (const auto& t : mesh.triangles) {
    const glm::dvec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
    glm::dvec3 fn = glm::cross(b - a, c - a);
    for (uint32_t v : t) sum[{mesh.positions[v].x, mesh.positions[v].y, mesh.positions[v].z}] += fn;
  }
  for (std::size_t i = 0; i < n; ++i) {
    glm::dvec3 s = sum[{mesh.positions[i].x, mesh.positions[i].y, mesh.positions[i].z}];
    double len = glm::length(s);
    out[i].normal = len > 0.0 ? glm::vec3(s / len) : glm::vec3(0.0f, 0.0f, 1.0f);
  }
  return out;
}

ModelAssembler::ModelAssembler(const Scene& scene, BspModel& model) : model_(model) {
  Bounds b = scene.bounds();
  if (b.empty()) b = Bounds{glm::dvec3(0.0), glm::dvec3(0.0)};
  glm::dvec3 c = b.center();
  for (int k = 0; k < 3; ++k) {
    model_.origin[k] = c[k];
    model_.bounds_min[k] = b.min[k];
    model_.bounds_max[k] = b.max[k];
  }
  model_.objects.clear();
  for (const Object& o : scene.objects) {
    BspObject bo;
    bo.name = o.name;
    for (int k = 0; k < 4; ++k) bo.base_rgba[k] = o.material.base_rgba[k];
    bo.blend = static_cast<uint8_t>(o.material.blend);
    bo.translucent = o.translucent;
    bo.texture = o.material.texture;
    model_.objects.push_back(bo);
  }
}

VertexAttributes interpolate_attributes(const glm::dvec3& pos, const glm::dvec3& p0, const glm::dvec3& p1,
                                        const glm::dvec3& p2, const VertexAttributes& a0,
                                        const VertexAttributes& a1, const VertexAttributes& a2) {
  const glm::dvec3 n = glm::cross(p1 - p0, p2 - p0);
  const double nn = glm::dot(n, n);
  const double w1 = glm::dot(glm::cross(pos - p0, p2 - p0), n) / nn;
  const double w2 = glm::dot(glm::cross(p1 - p0, pos - p0), n) / nn;
  const double w0 = 1.0 - w1 - w2;
  auto blend = [&](auto x0, auto x1, auto x2) { return x0 * float(w0) + x1 * float(w1) + x2 * float(w2); };
  VertexAttributes va;
  va.normal = blend(a0.normal, a1.normal, a2.normal);
  va.color = glm::clamp(blend(a0.color, a1.color, a2.color), 0.0f, 1.0f);
  va.uv = blend(a0.uv, a1.uv, a2.uv);
  return va;
}

void ModelAssembler::reserve(std::size_t vertices, std::size_t triangles) {
  const std::size_t v = model_.vertex_count() + vertices, t = model_.indices.size() / 3 + triangles;
  reserve_huge(model_.positions, 3 * v);
  reserve_huge(model_.normals, 3 * v);
  reserve_huge(model_.colors, 4 * v);
  reserve_huge(model_.uvs, 2 * v);
  reserve_huge(model_.indices, 3 * t);
  reserve_huge(model_.triangle_object, t);
  reserve_huge(model_.triangle_source, t);
}

uint32_t ModelAssembler::add_vertex(const glm::dvec3& world, const VertexAttributes& a) {
  auto index = static_cast<uint32_t>(model_.positions.size() / 3);
  for (int k = 0; k < 3; ++k) model_.positions.push_back(static_cast<float>(world[k] - model_.origin[k]));
  model_.normals.insert(model_.normals.end(), {a.normal.x, a.normal.y, a.normal.z});
  model_.colors.insert(model_.colors.end(), {to_unorm8(a.color.r), to_unorm8(a.color.g), to_unorm8(a.color.b),
                                             to_unorm8(a.color.a)});
  model_.uvs.insert(model_.uvs.end(), {a.uv.x, a.uv.y});
  return index;
}

void ModelAssembler::add_triangle(uint32_t a, uint32_t b, uint32_t c, uint32_t object, uint32_t source) {
  model_.indices.insert(model_.indices.end(), {a, b, c});
  model_.triangle_object.push_back(object);
  model_.triangle_source.push_back(source);
}

void ModelAssembler::append_opaque_objects(const Scene& scene) {
  uint32_t source = 0;
  for (std::size_t oi = 0; oi < scene.objects.size(); ++oi) {
    const Object& o = scene.objects[oi];
    if (o.translucent) continue;
    std::vector<VertexAttributes> attrs = object_attributes(o.mesh);
    std::vector<uint32_t> remap(o.mesh.positions.size());
    for (std::size_t v = 0; v < o.mesh.positions.size(); ++v)
      remap[v] = add_vertex(o.mesh.positions[v], attrs[v]);
    for (const auto& t : o.mesh.triangles)
      add_triangle(remap[t[0]], remap[t[1]], remap[t[2]], static_cast<uint32_t>(oi), source++);
  }
}

std::vector<glm::dvec3> ModelAssembler::finish_with_opaque_objects(const Scene& scene) {
  model_.translucent_triangles = static_cast<uint32_t>(model_.indices.size() / 3);
  const std::size_t first = model_.vertex_count();
  append_opaque_objects(scene);
  std::vector<glm::dvec3> out;
  out.reserve(model_.vertex_count() - first);
  for (std::size_t v = first; v < model_.vertex_count(); ++v) {
    double w[3];
    world_position(model_, v, w);
    out.emplace_back(w[0], w[1], w[2]);
  }
  return out;
}

}  // namespace lucent::detail

namespace lucent {

BspModel flat_model(const Scene& scene) {
  BspModel model;
  detail::ModelAssembler assembler(scene, model);
  uint32_t source = 0;
  for (std::size_t oi = 0; oi < scene.objects.size(); ++oi) {
    const Object& o = scene.objects[oi];
    if (!o.translucent) continue;
    std::vector<detail::VertexAttributes> attrs = detail::object_attributes(o.mesh);
    std::vector<uint32_t> remap(o.mesh.positions.size());
    for (std::size_t v = 0; v < o.mesh.positions.size(); ++v)
      remap[v] = assembler.add_vertex(o.mesh.positions[v], attrs[v]);
    for (const auto& t : o.mesh.triangles)
      assembler.add_triangle(remap[t[0]], remap[t[1]], remap[t[2]], static_cast<uint32_t>(oi), source++);
  }
  assembler.finish_with_opaque_objects(scene);
  model.info.input_triangles = model.translucent_triangles;
  model.info.dropped_degenerate = scene.stats.dropped_degenerate;
  return model;
}

}  // namespace lucent
