// load_mesh: OBJ, PLY, OFF and STL into lucent's Mesh (double positions, optional RGBA, normals, UVs).
//
// Precision: lucent's exact BSP builder takes the file's coordinates as the exact input, and scenes far
// from the origin (offset to 1e7) only survive if those coordinates are kept as double. OpenMesh 9.0
// does not do that: its readers go through Vec3f even with a Vec3d point type, so ASCII OFF, OBJ and
// PLY (double properties too) come back rounded to float (checked: 10000000.1 reads as 10000000). So
// ASCII OFF (off_reader.cpp), OBJ (obj_reader.cpp) and PLY, ASCII and binary (ply_reader.cpp), are read
// by our own parsers (std::from_chars: correctly rounded, locale independent). OpenMesh remains the
// path for STL only (a float format, so nothing is lost); binary OFF is read here (read_off_binary).
// OpenMesh stays in this file only.
// GCC 12 warns inside OpenMesh's PropertyT::push_back (a value-initialised VectorT it thinks may be
// uninitialised): a false positive in a header we do not own, silenced for this file only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include "mesh_readers.hpp"

namespace lucent {
namespace detail {
namespace {

struct OpenMeshTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  using Color = OpenMesh::Vec4uc;
  using TexCoord2D = OpenMesh::Vec2f;
  VertexAttributes(OpenMesh::Attributes::Normal | OpenMesh::Attributes::Color |
                   OpenMesh::Attributes::TexCoord2D);
  FaceAttributes(OpenMesh::Attributes::Color);
};
using OpenMeshPolyMesh = OpenMesh::PolyMesh_ArrayKernelT<OpenMeshTraits>;

glm::vec4 to_rgba(const OpenMesh::Vec4uc& c) {
  return glm::vec4(c[0], c[1], c[2], c[3]) / 255.0f;
}

// Polygons are kept by OpenMesh (PolyMesh) and fan-triangulated here, like the own readers do. Faces
// OpenMesh rejects (repeated vertices) are lost before we see them; they have zero area anyway.
LoadedMesh read_with_openmesh(const std::string& path) {
  OpenMeshPolyMesh om;
  OpenMesh::IO::Options opt = OpenMesh::IO::Options::VertexColor | OpenMesh::IO::Options::FaceColor |
                              OpenMesh::IO::Options::ColorAlpha | OpenMesh::IO::Options::VertexNormal |
                              OpenMesh::IO::Options::VertexTexCoord;
  if (!OpenMesh::IO::read_mesh(om, path, opt)) throw InputError(path + ": OpenMesh could not read the file");

  LoadedMesh out;
  Mesh& mesh = out.mesh;
  const std::size_t nv = om.n_vertices();
  mesh.positions.reserve(nv);
  for (const auto vh : om.vertices()) {
    const auto& p = om.point(vh);
    mesh.positions.emplace_back(p[0], p[1], p[2]);
  }
  if (opt.vertex_has_normal()) {
    for (const auto vh : om.vertices()) {
      const auto& n = om.normal(vh);
      mesh.normals.emplace_back(float(n[0]), float(n[1]), float(n[2]));
    }
  }
  if (opt.vertex_has_texcoord()) {
    for (const auto vh : om.vertices()) {
      const auto& t = om.texcoord2D(vh);
      mesh.uvs.emplace_back(t[0], t[1]);
    }
  }
  if (opt.vertex_has_color()) {
    for (const auto vh : om.vertices()) mesh.colors.push_back(to_rgba(om.color(vh)));
    out.colors_have_alpha = opt.color_has_alpha();
  }
  std::vector<glm::vec4> face_colors;
  std::vector<uint32_t> polygon;
  uint32_t face = 0;
  for (const auto fh : om.faces()) {
    polygon.clear();
    for (const auto vh : om.fv_range(fh)) polygon.push_back(uint32_t(vh.idx()));
    const std::size_t before = mesh.triangles.size();
    add_polygon(out, polygon, face++);
    if (opt.face_has_color())
      face_colors.insert(face_colors.end(), mesh.triangles.size() - before, to_rgba(om.color(fh)));
  }
  if (opt.face_has_color() && !opt.vertex_has_color()) {
    unweld_with_triangle_colors(mesh, face_colors);
    out.colors_have_alpha = opt.color_has_alpha();
  }
  return out;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path + ": read error");
  return buffer.str();
}

std::string lower_extension(const std::string& path) {
  const std::size_t slash = path.find_last_of("/\\");
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

// "OFF BINARY" (Geomview) is the only OFF variant the own reader leaves to OpenMesh.
bool is_binary_off(std::string_view text) {
  const std::size_t end = std::min(text.find('\n'), text.size());
  return text.substr(0, end).find("BINARY") != std::string_view::npos;
}

// Binary OFF is read here too: OpenMesh's reader trusts every count it reads (a header claiming 2^30
// vertices reserves tens of GB; a face claiming 10^9 corners loops for minutes past the end of the
// file). Only plain "OFF BINARY" is accepted, laid out as Geomview specifies, in the native
// (little-endian) byte order OpenMesh uses: int32 vertex, face and edge counts; three float32 per
// vertex; per face an int32 corner count, the int32 indices, an int32 colour count and that many
// float32 (colours are skipped). Every count is checked against the bytes left before it is used.
LoadedMesh read_off_binary(const std::string& path, std::string_view bytes) {
  const std::size_t line_end = bytes.find('\n');
  const std::string_view keyword = bytes.substr(0, line_end);
  if (keyword.substr(0, 10) != "OFF BINARY")
    throw InputError(path + ": binary OFF variant '" + std::string(keyword.substr(0, 20)) +
                     "' is not supported (only plain OFF BINARY; use ASCII OFF or PLY)");
  std::size_t pos = line_end == std::string_view::npos ? bytes.size() : line_end + 1;
  auto fail = [&](const std::string& what) -> void { throw InputError(path + ": binary OFF: " + what); };
  auto int32 = [&](const char* what) {
    if (bytes.size() - pos < 4) fail(std::string("file ends before ") + what);
    int32_t v;
    std::memcpy(&v, bytes.data() + pos, 4);
    pos += 4;
    if (v < 0) fail(std::string("negative ") + what);
    return uint64_t(v);
  };
  const uint64_t nv = int32("vertex count"), nf = int32("face count");
  int32("edge count");
  // A vertex takes 12 bytes and a face at least 8: larger counts cannot be in the file.
  if (12 * nv + 8 * nf > bytes.size() - pos)
    fail("header claims " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
         " faces, more than the file's " + std::to_string(bytes.size()) + " bytes can hold");
  LoadedMesh out;
  out.mesh.positions.reserve(nv);
  for (uint64_t v = 0; v < nv; ++v) {
    float xyz[3];
    std::memcpy(xyz, bytes.data() + pos, sizeof xyz);
    pos += sizeof xyz;
    out.mesh.positions.emplace_back(xyz[0], xyz[1], xyz[2]);
  }
  std::vector<uint32_t> polygon;
  for (uint64_t f = 0; f < nf; ++f) {
    const std::string face = "face " + std::to_string(f);
    const uint64_t n = int32((face + " corner count").c_str());
    if (n > (bytes.size() - pos) / 4)
      fail(face + " claims " + std::to_string(n) + " corners past the end of the file");
    polygon.clear();
    for (uint64_t k = 0; k < n; ++k) {
      const uint64_t index = int32((face + " index").c_str());
      if (index >= nv) fail(face + ": vertex index " + std::to_string(index) + " out of range");
      polygon.push_back(uint32_t(index));
    }
    const uint64_t colors = int32((face + " colour count").c_str());
    if (colors > 4 || 4 * colors > bytes.size() - pos)
      fail(face + ": bad colour count " + std::to_string(colors));
    pos += 4 * colors;
    add_polygon(out, polygon, uint32_t(f));
  }
  return out;
}

}  // namespace

void add_polygon(LoadedMesh& out, const std::vector<uint32_t>& polygon, uint32_t face) {
  for (std::size_t i = 1; i + 1 < polygon.size(); ++i) {
    out.mesh.triangles.push_back({polygon[0], polygon[i], polygon[i + 1]});
    out.triangle_face.push_back(face);
  }
}

void unweld_with_triangle_colors(Mesh& mesh, const std::vector<glm::vec4>& triangle_colors) {
  Mesh result;
  const std::size_t corners = mesh.triangles.size() * 3;
  result.positions.reserve(corners);
  result.colors.reserve(corners);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    std::array<uint32_t, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = mesh.triangles[t][k];
      tri[k] = uint32_t(result.positions.size());
      result.positions.push_back(mesh.positions[v]);
      if (!mesh.normals.empty()) result.normals.push_back(mesh.normals[v]);
      if (!mesh.uvs.empty()) result.uvs.push_back(mesh.uvs[v]);
      result.colors.push_back(triangle_colors[t]);
    }
    result.triangles.push_back(tri);
  }
  result.triangle_group = std::move(mesh.triangle_group);
  result.group_names = std::move(mesh.group_names);
  mesh = std::move(result);
}

void normalize_file_colors(std::vector<glm::vec4>& colors) {
  float max_component = 0.0f;
  for (const glm::vec4& c : colors) max_component = std::max({max_component, c.r, c.g, c.b, c.a});
  if (max_component > 1.0f)
    for (glm::vec4& c : colors) c /= 255.0f;
}

LoadedMesh load_mesh_detailed(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext != ".obj" && ext != ".off" && ext != ".ply" && ext != ".stl")
    throw InputError(path + ": unknown mesh format '" + ext + "' (expected .obj, .ply, .off or .stl)");
  const std::string bytes = read_file(path);
  if (bytes.empty()) throw InputError(path + ": file is empty");

  if (ext == ".obj") return read_obj(path, bytes);
  if (ext == ".ply") return read_ply(path, bytes);
  if (ext == ".off" && !is_binary_off(bytes)) return read_off_ascii(path, bytes);
  if (ext == ".off") return read_off_binary(path, bytes);
  return read_with_openmesh(path);
}

}  // namespace detail

Mesh load_mesh(const std::string& path) {
  return detail::load_mesh_detailed(path).mesh;
}

}  // namespace lucent
