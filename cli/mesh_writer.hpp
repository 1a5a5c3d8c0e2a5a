// cli/mesh_writer.hpp — PLY, OFF and OBJ output at full double precision.
//
// The project's own writer because OpenMesh's writers round coordinates to float. Coordinates are
// printed with %.17g, which round-trips every double exactly. Faces are written in the order given
// (for `lucent order`: first face drawn first).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace lucent::cli {

struct OutputMesh {
  std::vector<glm::dvec3> positions;
  std::vector<std::array<uint8_t, 4>> colors;  ///< per vertex RGBA8, or empty
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<uint32_t> face_object;  ///< per face, or empty (PLY only)
  std::vector<uint32_t> face_source;  ///< per face input triangle id, or empty (PLY only)
};

enum class MeshFormat { Ply, Off, Obj };

/// From the file extension (.ply, .off, .obj, any case). Throws CliError(kExitUsage) otherwise.
MeshFormat mesh_format_for(const std::string& path);

/// ASCII PLY (x y z double, red green blue alpha uchar; faces with `object` and `source` uint), COFF
/// with per-vertex RGBA 0-255, or OBJ (geometry only: OBJ has no alpha). `comment` lines go into the
/// header. Written atomically; throws CliError(kExitIo).
void write_mesh(const OutputMesh& mesh, const std::string& path, const std::vector<std::string>& comments);

}  // namespace lucent::cli
