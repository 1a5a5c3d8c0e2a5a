// Internal to lucent_geometry: the mesh readers behind load_mesh, and what they hand to scene loading.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "lucent/geometry.hpp"

namespace lucent::detail {

/// A mesh as read, plus what scene loading needs to colour it and that Mesh does not keep.
struct LoadedMesh {
  Mesh mesh;
  std::vector<uint32_t> triangle_face;  ///< input face (polygon) of each triangle, for ColorBy::Face
  bool colors_have_alpha = false;       ///< the file gave alpha; otherwise colours were RGB, alpha 1
};

/// One object of a glTF file: the triangles of one mesh instance (node) with one material, in world
/// space (the node hierarchy applied), named `node/mesh/material`.
struct GltfPart {
  std::string name;
  LoadedMesh mesh;
  Material material;
  bool translucent = false;
};

/// What a glTF file gives a scene (gltf_reader.cpp; tinygltf stays in that file and the writer).
struct GltfContent {
  std::vector<GltfPart> parts;
  std::vector<Camera> cameras;  ///< the default scene's camera nodes
  std::vector<std::string> warnings;
};

/// Reads a .gltf (buffers and images resolved beside it) or .glb. A missing or non-PNG image is a
/// warning (its material keeps its factors), an InputError when `strict`. Throws InputError naming the
/// file and the element (`meshes[2].primitives[0]`, `accessors[7]`).
GltfContent read_gltf(const std::string& path, bool strict);

/// load_mesh with the extra information. `path` is used for opening and in every message.
LoadedMesh load_mesh_detailed(const std::string& path);

// Own double-precision readers (see mesh_io.cpp for why). `text` is the whole file.
LoadedMesh read_obj(const std::string& path, std::string_view text);
LoadedMesh read_off_ascii(const std::string& path, std::string_view text);
LoadedMesh read_ply(const std::string& path, std::string_view bytes);  // ASCII and binary

/// Adds a polygon as a triangle fan (v0, vi, vi+1), recording `face` for each triangle.
void add_polygon(LoadedMesh& out, const std::vector<uint32_t>& polygon, uint32_t face);

/// Gives every triangle its own three vertices coloured `triangle_colors[t]`: how per-face colours
/// become the per-vertex colours the Mesh model carries. Other attributes are copied.
void unweld_with_triangle_colors(Mesh& mesh, const std::vector<glm::vec4>& triangle_colors);

/// Scales colours read from a file to [0,1]: integer-style colours (any component above 1) are 0-255.
void normalize_file_colors(std::vector<glm::vec4>& colors);

}  // namespace lucent::detail
