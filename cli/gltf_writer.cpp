// cli/gltf_writer.cpp — a .lbsp's split model as glTF 2.0 (.glb or .gltf with the buffer embedded).
//
// One node per object, translated to BspModel::origin (positions are stored relative to it as float,
// so the file keeps the .lbsp's precision), one mesh with one TRIANGLES primitive, and one material:
// baseColorFactor = the object's base RGBA, alphaMode BLEND for translucent objects and OPAQUE for the
// rest, doubleSided (lucent draws both sides), and the object's texture, if any, referenced by its path
// relative to the output's folder. A translucent object's triangles are its BSP fragments in the
// .lbsp's node order: that order is not a draw order (back_to_front() makes one per eye), so viewers
// that sort by primitive or draw in file order show the split, not a correct blend.
#include "gltf_writer.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <sstream>

#include <tiny_gltf.h>

#include "commands.hpp"
#include "lucent/atomic_file.hpp"

namespace lucent::cli {

namespace {

namespace fs = std::filesystem;

// Appends `bytes` to buffer 0 (4-byte aligned) as a new buffer view; returns its index.
int add_view(tinygltf::Model& m, const void* bytes, std::size_t size, int target) {
  std::vector<unsigned char>& data = m.buffers[0].data;
  while (data.size() % 4) data.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = data.size();
  view.byteLength = size;
  view.target = target;
  const auto* b = static_cast<const unsigned char*>(bytes);
  data.insert(data.end(), b, b + size);
  m.bufferViews.push_back(view);
  return int(m.bufferViews.size() - 1);
}

int add_accessor(tinygltf::Model& m, int view, int component, int type, std::size_t count,
                 bool normalized = false) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.componentType = component;
  a.type = type;
  a.count = count;
  a.normalized = normalized;
  m.accessors.push_back(a);
  return int(m.accessors.size() - 1);
}

// Images are referenced by the uri set above, never encoded: the texture files stay where they are.
bool keep_image_uri(const std::string*, const std::string*, const tinygltf::Image*, bool, std::string*,
                    void*) {
  return false;
}

}  // namespace

void write_gltf(const BspModel& model, const std::string& path) {
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "lucent export";
  m.buffers.resize(1);
  m.scenes.resize(1);
  m.defaultScene = 0;
  const std::size_t nv = model.vertex_count();
  const bool normals = model.normals.size() == nv * 3, colors = model.colors.size() == nv * 4,
             uvs = model.uvs.size() == nv * 2;
  const fs::path folder = fs::absolute(fs::path(path)).parent_path();

  for (std::size_t oi = 0; oi < model.objects.size(); ++oi) {
    const BspObject& o = model.objects[oi];
    // The object's triangles and the vertices they use, renumbered from 0.
    std::vector<uint32_t> indices, vertex_of, remap(nv, ~0u);
    for (std::size_t t = 0; t < model.triangle_count(); ++t) {
      if (model.triangle_object[t] != oi) continue;
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = model.indices[3 * t + std::size_t(k)];
        if (remap[v] == ~0u) {
          remap[v] = uint32_t(vertex_of.size());
          vertex_of.push_back(v);
        }
        indices.push_back(remap[v]);
      }
    }
    if (indices.empty()) continue;

    tinygltf::Material mat;
    mat.name = o.name;
    mat.pbrMetallicRoughness.baseColorFactor = {o.base_rgba[0], o.base_rgba[1], o.base_rgba[2],
                                                o.translucent ? o.base_rgba[3] : 1.0};
    mat.alphaMode = o.translucent ? "BLEND" : "OPAQUE";
    mat.doubleSided = true;
    if (!o.texture.empty()) {
      tinygltf::Image image;
      image.uri = fs::absolute(o.texture).lexically_relative(folder).generic_string();
      image.mimeType = "image/png";
      m.images.push_back(image);
      if (m.samplers.empty()) {
        tinygltf::Sampler s;
        s.wrapS = s.wrapT = TINYGLTF_TEXTURE_WRAP_REPEAT;
        s.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
        s.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
        m.samplers.push_back(s);
      }
      tinygltf::Texture tex;
      tex.source = int(m.images.size() - 1);
      tex.sampler = 0;
      m.textures.push_back(tex);
      mat.pbrMetallicRoughness.baseColorTexture.index = int(m.textures.size() - 1);
    }
    m.materials.push_back(mat);

    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.material = int(m.materials.size() - 1);
    std::vector<float> pos, nrm, uv;
    std::vector<uint8_t> rgba;
    std::vector<double> lo(3, 1e300), hi(3, -1e300);
    for (uint32_t v : vertex_of) {
      for (int k = 0; k < 3; ++k) {
        const float p = model.positions[3 * v + std::size_t(k)];
        pos.push_back(p);
        lo[std::size_t(k)] = std::min(lo[std::size_t(k)], double(p));
        hi[std::size_t(k)] = std::max(hi[std::size_t(k)], double(p));
      }
      if (normals) {
        float n[3] = {model.normals[3 * v], model.normals[3 * v + 1], model.normals[3 * v + 2]};
        const float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int k = 0; k < 3; ++k) nrm.push_back(len > 0.0f ? n[k] / len : (k == 2 ? 1.0f : 0.0f));
      }
      if (colors) rgba.insert(rgba.end(), model.colors.begin() + 4 * v, model.colors.begin() + 4 * v + 4);
      if (uvs) uv.insert(uv.end(), model.uvs.begin() + 2 * v, model.uvs.begin() + 2 * v + 2);
    }
    const std::size_t n = vertex_of.size();
    prim.attributes["POSITION"] =
        add_accessor(m, add_view(m, pos.data(), pos.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                     TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
    m.accessors.back().minValues = lo;
    m.accessors.back().maxValues = hi;
    if (normals)
      prim.attributes["NORMAL"] =
          add_accessor(m, add_view(m, nrm.data(), nrm.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                       TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
    if (colors)
      prim.attributes["COLOR_0"] =
          add_accessor(m, add_view(m, rgba.data(), rgba.size(), TINYGLTF_TARGET_ARRAY_BUFFER),
                       TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_VEC4, n, true);
    if (uvs)
      prim.attributes["TEXCOORD_0"] =
          add_accessor(m, add_view(m, uv.data(), uv.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                       TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, n);
    prim.indices =
        add_accessor(m, add_view(m, indices.data(), indices.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                     TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, indices.size());

    tinygltf::Mesh mesh;
    mesh.name = o.translucent ? "fragments" : "opaque";
    mesh.primitives.push_back(prim);
    m.meshes.push_back(mesh);
    tinygltf::Node node;
    node.name = o.name;
    node.mesh = int(m.meshes.size() - 1);
    node.translation = {model.origin[0], model.origin[1], model.origin[2]};
    m.nodes.push_back(node);
    m.scenes[0].nodes.push_back(int(m.nodes.size() - 1));
  }
  m.buffers[0].data.resize((m.buffers[0].data.size() + 3) / 4 * 4, 0);

  const bool binary = fs::path(path).extension() != ".gltf" && fs::path(path).extension() != ".GLTF";
  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  writer.SetImageWriter(keep_image_uri, nullptr);
  if (!writer.WriteGltfSceneToStream(&m, out, !binary, binary))
    throw CliError(kExitIo, path + ": tinygltf could not write the model");
  const std::string bytes = out.str();
  try {
    write_file_atomically(path, bytes.data(), bytes.size());
  } catch (const std::exception& e) {
    throw CliError(kExitIo, e.what());
  }
}

}  // namespace lucent::cli
