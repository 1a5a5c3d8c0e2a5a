// cli/mesh_writer.cpp — ASCII PLY / COFF / OBJ with %.17g coordinates (exact round trip of doubles).
#include "mesh_writer.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>

#include "commands.hpp"
#include "output_file.hpp"

namespace lucent::cli {

MeshFormat mesh_format_for(const std::string& path) {
  auto dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == "ply") return MeshFormat::Ply;
  if (ext == "off") return MeshFormat::Off;
  if (ext == "obj") return MeshFormat::Obj;
  throw CliError(kExitUsage, path + ": unknown mesh format (use .ply, .off or .obj)");
}

namespace {

// "x y z[ r g b a]" per vertex: the same lines in PLY and OFF, at full double precision.
void write_vertex_lines(const OutputMesh& m, std::FILE* f, bool colors) {
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    const auto& p = m.positions[v];
    std::fprintf(f, "%.17g %.17g %.17g", p.x, p.y, p.z);
    if (colors) {
      const auto& c = m.colors[v];
      std::fprintf(f, " %u %u %u %u", c[0], c[1], c[2], c[3]);
    }
    std::fputc('\n', f);
  }
}

void write_ply(const OutputMesh& m, std::FILE* f, const std::vector<std::string>& comments) {
  const bool colors = !m.colors.empty();
  const bool object = !m.face_object.empty();
  const bool source = !m.face_source.empty();
  std::fprintf(f, "ply\nformat ascii 1.0\n");
  for (const auto& c : comments) std::fprintf(f, "comment %s\n", c.c_str());
  std::fprintf(f, "element vertex %zu\n", m.positions.size());
  std::fprintf(f, "property double x\nproperty double y\nproperty double z\n");
  if (colors) {
    std::fprintf(f, "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n");
  }
  std::fprintf(f, "element face %zu\nproperty list uchar uint vertex_indices\n", m.triangles.size());
  if (object) std::fprintf(f, "property uint object\n");
  if (source) std::fprintf(f, "property uint source\n");
  std::fprintf(f, "end_header\n");
  write_vertex_lines(m, f, colors);
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& tri = m.triangles[t];
    std::fprintf(f, "3 %u %u %u", tri[0], tri[1], tri[2]);
    if (object) std::fprintf(f, " %u", m.face_object[t]);
    if (source) std::fprintf(f, " %u", m.face_source[t]);
    std::fputc('\n', f);
  }
}

void write_off(const OutputMesh& m, std::FILE* f, const std::vector<std::string>& comments) {
  const bool colors = !m.colors.empty();
  std::fprintf(f, "%s\n", colors ? "COFF" : "OFF");
  for (const auto& c : comments) std::fprintf(f, "# %s\n", c.c_str());
  std::fprintf(f, "%zu %zu 0\n", m.positions.size(), m.triangles.size());
  write_vertex_lines(m, f, colors);
  for (const auto& tri : m.triangles) std::fprintf(f, "3 %u %u %u\n", tri[0], tri[1], tri[2]);
}

void write_obj(const OutputMesh& m, std::FILE* f, const std::vector<std::string>& comments) {
  for (const auto& c : comments) std::fprintf(f, "# %s\n", c.c_str());
  std::fprintf(f, "# OBJ carries no alpha: colours are not written (use .ply or .off for RGBA)\n");
  for (const auto& p : m.positions) std::fprintf(f, "v %.17g %.17g %.17g\n", p.x, p.y, p.z);
  for (const auto& tri : m.triangles) std::fprintf(f, "f %u %u %u\n", tri[0] + 1, tri[1] + 1, tri[2] + 1);
}

}  // namespace

void write_mesh(const OutputMesh& mesh, const std::string& path, const std::vector<std::string>& comments) {
  MeshFormat format = mesh_format_for(path);
  try {
    AtomicFile out(path);
    switch (format) {
      case MeshFormat::Ply:
        write_ply(mesh, out.stream(), comments);
        break;
      case MeshFormat::Off:
        write_off(mesh, out.stream(), comments);
        break;
      case MeshFormat::Obj:
        write_obj(mesh, out.stream(), comments);
        break;
    }
    out.commit();
  } catch (const AtomicFileError& e) {
    throw_output_error(e);
  }
}

}  // namespace lucent::cli
