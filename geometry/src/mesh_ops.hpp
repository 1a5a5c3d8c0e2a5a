// Internal: what scene loading does to a mesh after reading it (transform, colouring, splitting).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "mesh_readers.hpp"

namespace lucent::detail {

/// Applies an affine transform: positions by `m`, normals by the inverse transpose (renormalised). A
/// mirroring transform (negative determinant) also reverses each triangle's winding, so that winding
/// and normals keep agreeing. The identity leaves the mesh bit for bit untouched.
void transform_mesh(Mesh& mesh, const glm::dmat4& m);

/// Connected part of each triangle (triangles connect through shared vertices or vertices at the exact
/// same position), numbered in order of first appearance. Returns the part count.
uint32_t connected_parts(const Mesh& mesh, std::vector<uint32_t>& triangle_part);

/// Gives each connected part (ColorBy::Part) or input face (ColorBy::Face) its own palette colour,
/// starting at palette index `first_color`; returns the number of colours used.
uint32_t color_mesh(LoadedMesh& loaded, ColorBy mode, float alpha, uint32_t first_color);

/// The triangles for which `keep[t]` is true, with only the vertices they use (in first-use order).
LoadedMesh extract_triangles(const LoadedMesh& loaded, const std::vector<bool>& keep);

}  // namespace lucent::detail
