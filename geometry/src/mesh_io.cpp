// load_mesh: OBJ, PLY, OFF and STL into lucent's Mesh (double positions, optional RGBA, normals, UVs).
//
// Precision: lucent's exact BSP builder takes the file's coordinates as the exact input, and scenes far
// from the origin (offset to 1e7) only survive if those coordinates are kept as double. OpenMesh 9.0
// does not do that: its readers go through Vec3f even with a Vec3d point type, so ASCII OFF, OBJ and
// PLY (double properties too) come back rounded to float (checked: 10000000.1 reads as 10000000). So
// ASCII OFF (off_reader.cpp), OBJ (obj_reader.cpp) and PLY, ASCII and binary (ply_reader.cpp), are read
// by our own parsers (std::from_chars: correctly rounded, locale independent). OpenMesh remains the
// path for what those do not read: STL (a float format, so nothing is lost) and binary OFF. OpenMesh
// stays in this file only.
// GCC 12 warns inside OpenMesh's PropertyT::push_back (a value-initialised VectorT it thinks may be
// uninitialised): a false positive in a header we do not own, silenced for this file only.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <algorithm>
#include <cctype>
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
    if (opt.face_has_color()) face_colors.insert(face_colors.end(), mesh.triangles.size() - before, to_rgba(om.color(fh)));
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
  return read_with_openmesh(path);
}

}  // namespace detail

Mesh load_mesh(const std::string& path) { return detail::load_mesh_detailed(path).mesh; }

}  // namespace lucent
