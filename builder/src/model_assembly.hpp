// Internal: turning scene objects into BspModel vertex and triangle arrays (shared by build_bsp and
// flat_model, so that both produce the same vertex layout, origin and attribute conversion).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "lucent/geometry.hpp"
#include "lucent/runtime.hpp"

namespace lucent::detail {

struct VertexAttributes {
  glm::vec3 normal{0.0f, 0.0f, 1.0f};
  glm::vec4 color{1.0f};
  glm::vec2 uv{0.0f};
};

/// The mesh's per-vertex attributes with defaults filled in: white where there is no colour, (0, 0)
/// where there are no UVs, area-weighted normals (over vertices at equal positions) where there are none.
std::vector<VertexAttributes> object_attributes(const Mesh& mesh);

/// Attributes at `pos`, a point in the plane of triangle p0 p1 p2 whose corners carry a0, a1, a2: linear
/// (barycentric) interpolation, as the rasteriser interpolates them; normals are not renormalised so
/// that lit shading of the pieces matches the whole, colours are clamped to [0, 1].
VertexAttributes interpolate_attributes(const glm::dvec3& pos, const glm::dvec3& p0, const glm::dvec3& p1,
                                        const glm::dvec3& p2, const VertexAttributes& a0,
                                        const VertexAttributes& a1, const VertexAttributes& a2);

/// Appends vertices and triangles to a model. The constructor sets the origin (centre of the scene's
/// bounds), the bounds and the object table.
class ModelAssembler {
 public:
  ModelAssembler(const Scene& scene, BspModel& model);
  /// Room for this many more vertices and triangles (estimates: the arrays still grow past them), in
  /// storage advised for huge pages (huge_pages.hpp).
  void reserve(std::size_t vertices, std::size_t triangles);
  uint32_t add_vertex(const glm::dvec3& world, const VertexAttributes& attributes);
  void add_triangle(uint32_t a, uint32_t b, uint32_t c, uint32_t object, uint32_t source);
  /// Copies every opaque object's triangles, unchanged, after whatever was added so far.
  void append_opaque_objects(const Scene& scene);
  /// For the builders: ends the translucent part (model.translucent_triangles = the triangles added so
  /// far), appends the opaque objects and returns their vertices' world positions (origin + stored
  /// float offset: exact, they are what the file holds).
  std::vector<glm::dvec3> finish_with_opaque_objects(const Scene& scene);

 private:
  BspModel& model_;
};

}  // namespace lucent::detail
