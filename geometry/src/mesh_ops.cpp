// Mesh operations used by scene loading: affine transform, connected parts and colouring, extraction.
#include "mesh_ops.hpp"

#include <cmath>
#include <cstring>
#include <numeric>
#include <unordered_map>

#include "palette.hpp"

namespace lucent::detail {
namespace {

struct PositionKey {
  uint64_t bits[3];
  bool operator==(const PositionKey& o) const {
    return bits[0] == o.bits[0] && bits[1] == o.bits[1] && bits[2] == o.bits[2];
  }
};

struct PositionKeyHash {
  std::size_t operator()(const PositionKey& k) const {
    uint64_t h = 0x9E3779B97F4A7C15ull;
    for (uint64_t b : k.bits) h = (h ^ b) * 0xBF58476D1CE4E5B9ull + (h >> 31);
    return std::size_t(h);
  }
};

PositionKey key_of(const glm::dvec3& p) {
  PositionKey k{};
  for (int i = 0; i < 3; ++i) {
    const double v = p[i] + 0.0;  // -0.0 and 0.0 are the same position
    std::memcpy(&k.bits[i], &v, sizeof v);
  }
  return k;
}

uint32_t find_root(std::vector<uint32_t>& parent, uint32_t v) {
  while (parent[v] != v) {
    parent[v] = parent[parent[v]];
    v = parent[v];
  }
  return v;
}

}  // namespace

void transform_mesh(Mesh& mesh, const glm::dmat4& m) {
  if (m == glm::dmat4(1.0)) return;
  for (glm::dvec3& p : mesh.positions) p = glm::dvec3(m * glm::dvec4(p, 1.0));
  const glm::dmat3 linear(m);
  const glm::dmat3 normal_matrix = glm::transpose(glm::inverse(linear));
  for (glm::vec3& n : mesh.normals) {
    const glm::dvec3 t = normal_matrix * glm::dvec3(n);
    const double length = glm::length(t);
    n = length > 0.0 ? glm::vec3(t / length) : glm::vec3(0.0f);
  }
  if (glm::determinant(linear) < 0.0)
    for (auto& tri : mesh.triangles) std::swap(tri[1], tri[2]);
}

uint32_t connected_parts(const Mesh& mesh, std::vector<uint32_t>& triangle_part) {
  const uint32_t nv = uint32_t(mesh.positions.size());
  std::vector<uint32_t> parent(nv);
  std::iota(parent.begin(), parent.end(), 0u);
  auto unite = [&](uint32_t a, uint32_t b) {
    a = find_root(parent, a);
    b = find_root(parent, b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  std::unordered_map<PositionKey, uint32_t, PositionKeyHash> first_at;
  first_at.reserve(nv);
  for (uint32_t v = 0; v < nv; ++v) {
    auto [it, inserted] = first_at.emplace(key_of(mesh.positions[v]), v);
    if (!inserted) unite(it->second, v);
  }
  for (const auto& tri : mesh.triangles) {
    unite(tri[0], tri[1]);
    unite(tri[0], tri[2]);
  }
  std::vector<uint32_t> part_of_root(nv, ~0u);
  uint32_t parts = 0;
  triangle_part.resize(mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    uint32_t& part = part_of_root[find_root(parent, mesh.triangles[t][0])];
    if (part == ~0u) part = parts++;
    triangle_part[t] = part;
  }
  return parts;
}

uint32_t color_mesh(LoadedMesh& loaded, ColorBy mode, float alpha, uint32_t first_color) {
  Mesh& mesh = loaded.mesh;
  if (mode == ColorBy::None) return 0;
  if (mode == ColorBy::Part) {
    std::vector<uint32_t> part;
    const uint32_t parts = connected_parts(mesh, part);
    // A vertex belongs to exactly one part, so part colours need no unwelding.
    mesh.colors.assign(mesh.positions.size(), glm::vec4(1.0f));
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
      for (uint32_t v : mesh.triangles[t]) mesh.colors[v] = palette_color(first_color + part[t], alpha);
    loaded.colors_have_alpha = true;
    return parts;
  }
  std::vector<glm::vec4> colors(mesh.triangles.size());
  uint32_t faces = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const uint32_t face = t < loaded.triangle_face.size() ? loaded.triangle_face[t] : uint32_t(t);
    colors[t] = palette_color(first_color + face, alpha);
    faces = std::max(faces, face + 1);
  }
  unweld_with_triangle_colors(mesh, colors);
  loaded.colors_have_alpha = true;
  return faces;
}

LoadedMesh extract_triangles(const LoadedMesh& loaded, const std::vector<bool>& keep) {
  const Mesh& in = loaded.mesh;
  LoadedMesh out;
  out.colors_have_alpha = loaded.colors_have_alpha;
  Mesh& mesh = out.mesh;
  std::vector<uint32_t> remap(in.positions.size(), ~0u);
  const bool grouped = !in.triangle_group.empty();
  if (grouped) mesh.group_names = in.group_names;
  for (std::size_t t = 0; t < in.triangles.size(); ++t) {
    if (!keep[t]) continue;
    std::array<uint32_t, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = in.triangles[t][k];
      if (remap[v] == ~0u) {
        remap[v] = uint32_t(mesh.positions.size());
        mesh.positions.push_back(in.positions[v]);
        if (!in.normals.empty()) mesh.normals.push_back(in.normals[v]);
        if (!in.colors.empty()) mesh.colors.push_back(in.colors[v]);
        if (!in.uvs.empty()) mesh.uvs.push_back(in.uvs[v]);
      }
      tri[k] = remap[v];
    }
    mesh.triangles.push_back(tri);
    if (grouped) mesh.triangle_group.push_back(in.triangle_group[t]);
    if (t < loaded.triangle_face.size()) out.triangle_face.push_back(loaded.triangle_face[t]);
  }
  return out;
}

}  // namespace lucent::detail
