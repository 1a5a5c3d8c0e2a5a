// glTF 2.0 reader (.gltf with .bin and images beside it, .glb), through tinygltf.
//
// tinygltf parses the JSON, loads buffers and hands over image bytes; everything it does not check is
// checked here before use: every accessor, buffer view and index range, the node hierarchy (no cycles),
// finite positions. Node transforms (matrix, or translation x rotation x scale) are composed in double
// and applied to the float (or quantised, KHR_mesh_quantization) attributes in double, so world
// positions are what the file's numbers give. Primitives of mode TRIANGLES, TRIANGLE_STRIP and
// TRIANGLE_FAN are read (strips and fans become triangles); points and lines are refused.
//
// Material mapping (docs/architecture.md, "glTF materials"): BLEND -> translucent, "over"; MASK ->
// opaque with alpha_cutoff; OPAQUE -> opaque; KHR_materials_transmission -> translucent, "transmit",
// alpha = transmissionFactor. base_rgba = baseColorFactor; COLOR_0 becomes the vertex colours; a PNG
// baseColorTexture becomes the object's texture (embedded images are written once, by content hash,
// to a folder under the system temporary folder, because the renderer loads textures by path).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include <tiny_gltf.h>

#include "mesh_readers.hpp"

namespace lucent::detail {
namespace {

namespace fs = std::filesystem;

// Keeps the image bytes as they are in the file: only PNG is used (the renderer reads PNG), and
// nothing needs decoding here.
bool keep_image_bytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void*) {
  image->image.assign(bytes, bytes + size);
  image->width = image->height = image->component = image->bits = 0;
  return true;
}

bool is_png(const std::vector<unsigned char>& bytes) {
  static const unsigned char kMagic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  return bytes.size() >= 8 && std::memcmp(bytes.data(), kMagic, 8) == 0;
}

std::string hex64(uint64_t v) {
  static const char* kDigits = "0123456789abcdef";
  std::string s(16, '0');
  for (int i = 15; i >= 0; --i, v >>= 4) s[std::size_t(i)] = kDigits[v & 15];
  return s;
}

class GltfReader {
 public:
  GltfReader(const std::string& path, bool strict) : path_(path), strict_(strict) {}

  GltfContent read() {
    parse();
    if (model_.scenes.empty()) fail("scenes", "the file has no scene");
    const int scene = model_.defaultScene >= 0 ? model_.defaultScene : 0;
    if (scene >= int(model_.scenes.size()))
      fail("scene", "default scene " + std::to_string(scene) + " does not exist");
    const auto& roots = model_.scenes[std::size_t(scene)].nodes;
    for (std::size_t i = 0; i < roots.size(); ++i)
      visit(roots[i], glm::dmat4(1.0),
            "scenes[" + std::to_string(scene) + "].nodes[" + std::to_string(i) + "]");
    return std::move(out_);
  }

 private:
  [[noreturn]] void fail(const std::string& element, const std::string& problem) const {
    throw InputError(path_ + ": " + element + ": " + problem);
  }

  void warn(const std::string& element, const std::string& problem) {
    const std::string message = path_ + ": " + element + ": " + problem;
    if (strict_) throw InputError(message + " (--strict)");
    out_.warnings.push_back(message);
  }

  void parse() {
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(keep_image_bytes, nullptr);
    std::string err, warn;
    std::string ext = fs::path(path_).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    const bool ok = ext == ".glb" ? loader.LoadBinaryFromFile(&model_, &err, &warn, path_)
                                  : loader.LoadASCIIFromFile(&model_, &err, &warn, path_);
    if (!ok) {
      while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
      std::replace(err.begin(), err.end(), '\n', ';');
      throw InputError(path_ + ": " + (err.empty() ? std::string("not a valid glTF file") : err));
    }
    // tinygltf's own warnings, except those about missing images: texture_path() reports the images
    // a base colour uses, naming that use; the others (normal, occlusion maps) are not read.
    std::set<std::string> image_messages = {"Failed to load external 'uri' for image"};
    for (const tinygltf::Image& image : model_.images) image_messages.insert("File not found : " + image.uri);
    std::istringstream lines(warn);
    for (std::string line; std::getline(lines, line);) {
      bool about_image = false;
      for (const std::string& m : image_messages) about_image = about_image || line.rfind(m, 0) == 0;
      if (!line.empty() && !about_image) this->warn("(tinygltf)", line);
    }
  }

  // ---- accessors ----

  static int components(int type) {
    switch (type) {
      case TINYGLTF_TYPE_SCALAR:
        return 1;
      case TINYGLTF_TYPE_VEC2:
        return 2;
      case TINYGLTF_TYPE_VEC3:
        return 3;
      case TINYGLTF_TYPE_VEC4:
        return 4;
      default:
        return 0;
    }
  }

  static int component_bytes(int type) {
    switch (type) {
      case TINYGLTF_COMPONENT_TYPE_BYTE:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return 1;
      case TINYGLTF_COMPONENT_TYPE_SHORT:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
        return 2;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      case TINYGLTF_COMPONENT_TYPE_FLOAT:
        return 4;
      default:
        return 0;
    }
  }

  // One component as a double; normalised integers map to [0, 1] or [-1, 1] as the glTF spec says.
  static double component(const unsigned char* p, int type, bool normalized) {
    switch (type) {
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const double v = double(int8_t(*p));
        return normalized ? std::max(v / 127.0, -1.0) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return normalized ? double(*p) / 255.0 : double(*p);
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        int16_t s;
        std::memcpy(&s, p, 2);
        return normalized ? std::max(double(s) / 32767.0, -1.0) : double(s);
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t s;
        std::memcpy(&s, p, 2);
        return normalized ? double(s) / 65535.0 : double(s);
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        uint32_t s;
        std::memcpy(&s, p, 4);
        return normalized ? double(s) / 4294967295.0 : double(s);
      }
      default: {
        float f;
        std::memcpy(&f, p, 4);
        return double(f);
      }
    }
  }

  // The bytes of buffer view `index` as [data, data + size), checked against its buffer.
  const unsigned char* view_bytes(int index, std::size_t& size, std::size_t& stride,
                                  const std::string& element) const {
    if (index < 0 || std::size_t(index) >= model_.bufferViews.size())
      fail(element, "buffer view " + std::to_string(index) + " does not exist");
    const tinygltf::BufferView& v = model_.bufferViews[std::size_t(index)];
    const std::string e = "bufferViews[" + std::to_string(index) + "]";
    if (v.buffer < 0 || std::size_t(v.buffer) >= model_.buffers.size())
      fail(e, "buffer " + std::to_string(v.buffer) + " does not exist");
    const std::vector<unsigned char>& data = model_.buffers[std::size_t(v.buffer)].data;
    if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset)
      fail(e, "bytes " + std::to_string(v.byteOffset) + " + " + std::to_string(v.byteLength) +
                  " run past the end of buffer " + std::to_string(v.buffer) + " (" +
                  std::to_string(data.size()) + " bytes)");
    size = v.byteLength;
    stride = v.byteStride;
    return data.data() + v.byteOffset;
  }

  // Every element of accessor `index` as `n` doubles each (n = its component count), sparse
  // substitutions applied. `want` lists the accepted component counts.
  std::vector<double> read_accessor(int index, std::initializer_list<int> want, int& n,
                                    const std::string& use) const {
    if (index < 0 || std::size_t(index) >= model_.accessors.size())
      fail(use, "accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& a = model_.accessors[std::size_t(index)];
    const std::string e = "accessors[" + std::to_string(index) + "] (" + use + ")";
    n = components(a.type);
    if (std::find(want.begin(), want.end(), n) == want.end()) fail(e, "has an unsupported element type");
    const int cbytes = component_bytes(a.componentType);
    if (cbytes == 0) fail(e, "has an unsupported component type " + std::to_string(a.componentType));
    const std::size_t elem = std::size_t(n) * std::size_t(cbytes);
    if (a.count > (std::size_t(1) << 28)) fail(e, "count " + std::to_string(a.count) + " is too large");
    std::vector<double> values(a.count * std::size_t(n), 0.0);
    if (a.bufferView >= 0) {
      std::size_t size = 0, stride = 0;
      const unsigned char* base = view_bytes(a.bufferView, size, stride, e);
      if (stride == 0) stride = elem;
      if (stride < elem) fail(e, "byte stride " + std::to_string(stride) + " is smaller than an element");
      if (a.count > 0 && (a.byteOffset > size || (a.count - 1) * stride + elem > size - a.byteOffset))
        fail(e, std::to_string(a.count) + " elements from byte " + std::to_string(a.byteOffset) +
                    " run past the end of its buffer view (" + std::to_string(size) + " bytes)");
      for (std::size_t i = 0; i < a.count; ++i)
        for (int k = 0; k < n; ++k)
          values[i * std::size_t(n) + std::size_t(k)] = component(
              base + a.byteOffset + i * stride + std::size_t(k * cbytes), a.componentType, a.normalized);
    }
    if (a.sparse.isSparse) {
      const std::size_t count = std::size_t(std::max(a.sparse.count, 0));
      if (a.sparse.count <= 0 || count > a.count)
        fail(e, "sparse count " + std::to_string(a.sparse.count) + " is out of range");
      const int ibytes = component_bytes(a.sparse.indices.componentType);
      if (ibytes == 0 || a.sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
          a.sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_BYTE ||
          a.sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_SHORT)
        fail(e, "sparse indices have an unsupported component type");
      std::size_t isize = 0, vsize = 0, unused = 0;
      const unsigned char* ibase =
          view_bytes(a.sparse.indices.bufferView, isize, unused, e + ".sparse.indices");
      const unsigned char* vbase =
          view_bytes(a.sparse.values.bufferView, vsize, unused, e + ".sparse.values");
      const std::size_t ioff = std::size_t(std::max(a.sparse.indices.byteOffset, 0));
      const std::size_t voff = std::size_t(std::max(a.sparse.values.byteOffset, 0));
      if (ioff > isize || count * std::size_t(ibytes) > isize - ioff)
        fail(e, "sparse indices run past their buffer view");
      if (voff > vsize || count * elem > vsize - voff) fail(e, "sparse values run past their buffer view");
      for (std::size_t s = 0; s < count; ++s) {
        const double target =
            component(ibase + ioff + s * std::size_t(ibytes), a.sparse.indices.componentType, false);
        if (!(target < double(a.count)))
          fail(e, "sparse index " + std::to_string(uint64_t(target)) + " is out of range");
        for (int k = 0; k < n; ++k)
          values[std::size_t(target) * std::size_t(n) + std::size_t(k)] =
              component(vbase + voff + s * elem + std::size_t(k * cbytes), a.componentType, a.normalized);
      }
    }
    return values;
  }

  // ---- nodes ----

  static glm::dmat4 local_matrix(const tinygltf::Node& node) {
    if (node.matrix.size() == 16) {
      glm::dmat4 m;
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) m[c][r] = node.matrix[std::size_t(c * 4 + r)];  // column-major
      return m;
    }
    glm::dmat4 t(1.0), r(1.0), s(1.0);
    if (node.translation.size() == 3)
      t[3] = glm::dvec4(node.translation[0], node.translation[1], node.translation[2], 1.0);
    if (node.rotation.size() == 4) {
      const double x = node.rotation[0], y = node.rotation[1], z = node.rotation[2], w = node.rotation[3];
      r = glm::dmat4(glm::dmat3(1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w),  //
                                2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w),  //
                                2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y)));
    }
    if (node.scale.size() == 3)
      s = glm::dmat4(glm::dmat3(node.scale[0], 0, 0, 0, node.scale[1], 0, 0, 0, node.scale[2]));
    return t * r * s;
  }

  void visit(int index, const glm::dmat4& parent, const std::string& element) {
    if (index < 0 || std::size_t(index) >= model_.nodes.size())
      fail(element, "node " + std::to_string(index) + " does not exist");
    if (!visiting_.insert(index).second)
      fail("nodes[" + std::to_string(index) + "]", "is its own ancestor (a cycle)");
    if (visiting_.size() > 1024)
      fail("nodes[" + std::to_string(index) + "]", "the hierarchy is deeper than 1024");
    const tinygltf::Node& node = model_.nodes[std::size_t(index)];
    const std::string e = "nodes[" + std::to_string(index) + "]";
    const glm::dmat4 world = parent * local_matrix(node);
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        if (!std::isfinite(world[c][r])) fail(e, "transform is not finite");
    const std::string node_name = node.name.empty() ? "node" + std::to_string(index) : node.name;
    if (node.mesh >= 0) add_mesh(node.mesh, world, node_name, e);
    if (node.camera >= 0) add_camera(node.camera, world, e);
    for (int child : node.children) visit(child, world, e + ".children");
    visiting_.erase(index);
  }

  void add_camera(int index, const glm::dmat4& world, const std::string& element) {
    if (std::size_t(index) >= model_.cameras.size())
      fail(element, "camera " + std::to_string(index) + " does not exist");
    const tinygltf::Camera& c = model_.cameras[std::size_t(index)];
    Camera cam;
    cam.name = c.name.empty() ? "camera" + std::to_string(index) : c.name;
    cam.eye = glm::dvec3(world[3]);
    const glm::dvec3 forward = glm::dmat3(world) * glm::dvec3(0.0, 0.0, -1.0);
    const glm::dvec3 up = glm::dmat3(world) * glm::dvec3(0.0, 1.0, 0.0);
    if (!(glm::length(forward) > 0.0) || !(glm::length(up) > 0.0))
      fail(element, "camera transform is singular");
    cam.up = glm::normalize(up);
    double distance = 1.0;
    if (c.type == "orthographic") {
      // lucent frames an orthographic view as 2 |target - eye| tan(fov/2) high; ymag is half that.
      cam.orthographic = true;
      cam.fov_deg = 45.0;
      if (!(std::fabs(c.orthographic.ymag) > 0.0) || !std::isfinite(c.orthographic.ymag))
        fail("cameras[" + std::to_string(index) + "]", "orthographic ymag must be non-zero");
      distance = std::fabs(c.orthographic.ymag) / std::tan(glm::radians(22.5));
    } else {
      const double yfov = glm::degrees(c.perspective.yfov);
      if (!(yfov > 0.0 && yfov < 180.0))
        fail("cameras[" + std::to_string(index) + "]", "yfov must be in (0, pi)");
      cam.fov_deg = yfov;
    }
    cam.target = cam.eye + distance * glm::normalize(forward);
    out_.cameras.push_back(cam);
  }

  // ---- meshes and materials ----

  void add_mesh(int index, const glm::dmat4& world, const std::string& node_name,
                const std::string& element) {
    if (std::size_t(index) >= model_.meshes.size())
      fail(element, "mesh " + std::to_string(index) + " does not exist");
    const tinygltf::Mesh& mesh = model_.meshes[std::size_t(index)];
    const std::string mesh_name = mesh.name.empty() ? "mesh" + std::to_string(index) : mesh.name;
    const glm::dmat3 normal_matrix = glm::transpose(glm::inverse(glm::dmat3(world)));
    const bool mirrored = glm::determinant(glm::dmat3(world)) < 0.0;
    std::map<int, std::size_t> part_of_material;  // one object per material of this mesh instance
    for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
      const tinygltf::Primitive& prim = mesh.primitives[p];
      const std::string e = "meshes[" + std::to_string(index) + "].primitives[" + std::to_string(p) + "]";
      auto found = part_of_material.find(prim.material);
      if (found == part_of_material.end()) {
        GltfPart part;
        part.name = node_name + "/" + mesh_name + "/" + material_name(prim.material, e);
        read_material(prim.material, part);
        found = part_of_material.emplace(prim.material, out_.parts.size()).first;
        out_.parts.push_back(std::move(part));
      }
      add_primitive(prim, e, world, normal_matrix, mirrored, out_.parts[found->second].mesh);
    }
  }

  std::string material_name(int index, const std::string& element) const {
    if (index < 0) return "default";
    if (std::size_t(index) >= model_.materials.size())
      fail(element, "material " + std::to_string(index) + " does not exist");
    const std::string& n = model_.materials[std::size_t(index)].name;
    return n.empty() ? "material" + std::to_string(index) : n;
  }

  void read_material(int index, GltfPart& part) {
    Material& m = part.material;
    m.base_rgba = glm::vec4(1.0f);
    m.double_sided = false;  // the glTF default
    if (index < 0) return;
    const tinygltf::Material& mat = model_.materials[std::size_t(index)];
    const std::string e = "materials[" + std::to_string(index) + "]";
    const std::vector<double>& f = mat.pbrMetallicRoughness.baseColorFactor;
    if (f.size() == 4)
      for (int k = 0; k < 4; ++k) {
        if (!(f[std::size_t(k)] >= 0.0 && f[std::size_t(k)] <= 1.0))
          fail(e, "baseColorFactor must be in [0, 1]");
        m.base_rgba[k] = float(f[std::size_t(k)]);
      }
    m.double_sided = mat.doubleSided;
    const auto transmission = mat.extensions.find("KHR_materials_transmission");
    if (transmission != mat.extensions.end()) {
      double t = 0.0;
      if (transmission->second.Has("transmissionFactor"))
        t = transmission->second.Get("transmissionFactor").GetNumberAsDouble();
      if (!(t >= 0.0 && t <= 1.0))
        fail(e + ".extensions.KHR_materials_transmission", "transmissionFactor must be in [0, 1]");
      part.translucent = true;
      m.blend = BlendMode::Transmit;
      m.base_rgba.a = float(t);
    } else if (mat.alphaMode == "BLEND") {
      part.translucent = true;
    } else if (mat.alphaMode == "MASK") {
      if (!(mat.alphaCutoff >= 0.0) || !std::isfinite(mat.alphaCutoff)) fail(e, "alphaCutoff must be >= 0");
      m.alpha_cutoff = float(mat.alphaCutoff);
    } else if (mat.alphaMode == "OPAQUE") {
      m.base_rgba.a = 1.0f;
    } else {
      fail(e, "unknown alphaMode '" + mat.alphaMode + "' (expected OPAQUE, MASK or BLEND)");
    }
    const int tex = mat.pbrMetallicRoughness.baseColorTexture.index;
    if (tex >= 0) {
      const std::string te = e + ".pbrMetallicRoughness.baseColorTexture";
      m.texture = texture_path(tex, te);
      sampler_wraps(tex, m);
    }
  }

  // The wrap modes of texture `index`'s sampler (none: repeat, as glTF says).
  void sampler_wraps(int index, Material& m) {
    const int sampler = model_.textures[std::size_t(index)].sampler;
    if (sampler < 0) return;
    if (std::size_t(sampler) >= model_.samplers.size())
      fail("textures[" + std::to_string(index) + "]",
           "sampler " + std::to_string(sampler) + " does not exist");
    const tinygltf::Sampler& s = model_.samplers[std::size_t(sampler)];
    const std::string e = "samplers[" + std::to_string(sampler) + "]";
    m.wrap_s = wrap_mode(s.wrapS, e + ".wrapS");
    m.wrap_t = wrap_mode(s.wrapT, e + ".wrapT");
  }

  TextureWrap wrap_mode(int gl_enum, const std::string& element) {
    switch (gl_enum) {
      case TINYGLTF_TEXTURE_WRAP_REPEAT:
        return TextureWrap::Repeat;
      case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE:
        return TextureWrap::ClampToEdge;
      case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT:
        return TextureWrap::MirroredRepeat;
      default:
        fail(element, "unknown wrap mode " + std::to_string(gl_enum) + " (expected 10497, 33071 or 33648)");
    }
  }

  // The PNG file of texture `index`, or "" (with a warning) when its image is missing or not PNG.
  std::string texture_path(int index, const std::string& element) {
    if (std::size_t(index) >= model_.textures.size())
      fail(element, "texture " + std::to_string(index) + " does not exist");
    const int source = model_.textures[std::size_t(index)].source;
    if (source < 0 || std::size_t(source) >= model_.images.size())
      fail("textures[" + std::to_string(index) + "]", "image " + std::to_string(source) + " does not exist");
    const tinygltf::Image& image = model_.images[std::size_t(source)];
    const std::string e = "images[" + std::to_string(source) + "]";
    const std::string what = image.uri.empty() ? e : e + " '" + image.uri + "'";
    if (image.image.empty()) {
      warn(what, "cannot be read; " + element + " falls back to the material's factors");
      return "";
    }
    if (!is_png(image.image)) {
      warn(what, "is not a PNG image; " + element + " falls back to the material's factors");
      return "";
    }
    if (!image.uri.empty() && image.uri.rfind("data:", 0) != 0) {
      const fs::path file = fs::path(path_).parent_path() / image.uri;
      if (std::ifstream(file, std::ios::binary)) return file.string();
    }
    return write_embedded(image.image);
  }

  static std::string write_embedded(const std::vector<unsigned char>& bytes) {
    uint64_t h = 1469598103934665603ull;  // FNV-1a
    for (unsigned char b : bytes) h = (h ^ b) * 1099511628211ull;
    const fs::path folder = fs::temp_directory_path() / "lucent-gltf-images";
    const fs::path file = folder / (hex64(h) + "-" + std::to_string(bytes.size()) + ".png");
    std::error_code ec;
    if (fs::file_size(file, ec) == bytes.size() && !ec) return file.string();
    fs::create_directories(folder, ec);
    const fs::path temp =
        folder / (file.filename().string() + "." + std::to_string(uint64_t(&bytes)) + ".tmp");
    {
      std::ofstream out(temp, std::ios::binary);
      out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
      if (!out) throw InputError(temp.string() + ": cannot write an embedded image");
    }
    fs::rename(temp, file, ec);
    if (ec) throw InputError(file.string() + ": cannot write an embedded image: " + ec.message());
    return file.string();
  }

  void add_primitive(const tinygltf::Primitive& prim, const std::string& e, const glm::dmat4& world,
                     const glm::dmat3& normal_matrix, bool mirrored, LoadedMesh& out) {
    if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        prim.mode != TINYGLTF_MODE_TRIANGLE_FAN)
      fail(e, "mode " + std::to_string(prim.mode) +
                  " (points or lines) is not supported: lucent reads triangles, strips and fans");
    const auto pos = prim.attributes.find("POSITION");
    if (pos == prim.attributes.end()) fail(e, "has no POSITION attribute");
    int n = 0;
    const std::vector<double> p = read_accessor(pos->second, {3}, n, e + ".attributes.POSITION");
    const std::size_t count = p.size() / 3;
    const uint32_t base = uint32_t(out.mesh.positions.size());
    if (count > (std::size_t(1) << 31) - base) fail(e, "too many vertices");
    for (std::size_t i = 0; i < count; ++i) {
      const glm::dvec3 v(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
      if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
        fail(e + ".attributes.POSITION", "vertex " + std::to_string(i) + " is not finite");
      out.mesh.positions.push_back(glm::dvec3(world * glm::dvec4(v, 1.0)));
    }
    // Attributes: kept for the whole part only when every primitive of it has them.
    auto attribute = [&](const char* name, std::initializer_list<int> want, int& comps) {
      const auto it = prim.attributes.find(name);
      if (it == prim.attributes.end()) return std::vector<double>();
      std::vector<double> values = read_accessor(it->second, want, comps, e + ".attributes." + name);
      if (values.size() / std::size_t(comps) != count)
        fail(e + ".attributes." + name, "count differs from POSITION's");
      return values;
    };
    int nc = 0, cc = 0, tc = 0;
    const std::vector<double> normals = attribute("NORMAL", {3}, nc);
    const std::vector<double> colors = attribute("COLOR_0", {3, 4}, cc);
    const std::vector<double> uvs = attribute("TEXCOORD_0", {2}, tc);
    const bool first = base == 0;
    merge_attribute(out.mesh.normals, first, base, count, !normals.empty(), [&](std::size_t i) {
      const glm::dvec3 v = normal_matrix * glm::dvec3(normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]);
      const double len = glm::length(v);
      return glm::vec3(len > 0.0 && std::isfinite(len) ? v / len : glm::dvec3(0.0, 0.0, 1.0));
    });
    merge_attribute(out.mesh.colors, first, base, count, !colors.empty(), [&](std::size_t i) {
      glm::vec4 c(1.0f);
      for (int k = 0; k < cc; ++k)
        c[k] = float(std::clamp(colors[i * std::size_t(cc) + std::size_t(k)], 0.0, 1.0));
      return c;
    });
    if (!colors.empty() && cc == 4) out.colors_have_alpha = true;
    merge_attribute(out.mesh.uvs, first, base, count, !uvs.empty(),
                    [&](std::size_t i) { return glm::vec2(float(uvs[2 * i]), float(uvs[2 * i + 1])); });

    std::vector<uint32_t> indices;
    if (prim.indices >= 0) {
      int ni = 0;
      const std::vector<double> idx = read_accessor(prim.indices, {1}, ni, e + ".indices");
      indices.reserve(idx.size());
      for (std::size_t i = 0; i < idx.size(); ++i) {
        if (!(idx[i] >= 0.0 && idx[i] < double(count)))
          fail(e + ".indices", "index " + std::to_string(i) + " (" + std::to_string(int64_t(idx[i])) +
                                   ") is out of range (" + std::to_string(count) + " vertices)");
        indices.push_back(uint32_t(idx[i]));
      }
    } else {
      for (std::size_t i = 0; i < count; ++i) indices.push_back(uint32_t(i));
    }
    auto add = [&](uint32_t a, uint32_t b, uint32_t c) {
      if (mirrored) std::swap(b, c);  // a mirroring transform flips the winding (glTF spec)
      out.mesh.triangles.push_back({base + a, base + b, base + c});
      out.triangle_face.push_back(uint32_t(out.triangle_face.size()));
    };
    if (prim.mode == TINYGLTF_MODE_TRIANGLES) {
      if (indices.size() % 3 != 0)
        fail(e, std::to_string(indices.size()) + " indices is not a multiple of 3");
      for (std::size_t i = 0; i + 2 < indices.size(); i += 3) add(indices[i], indices[i + 1], indices[i + 2]);
    } else if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (std::size_t i = 0; i + 2 < indices.size(); ++i)
        if (i % 2 == 0)
          add(indices[i], indices[i + 1], indices[i + 2]);
        else
          add(indices[i + 1], indices[i], indices[i + 2]);
    } else {
      for (std::size_t i = 1; i + 1 < indices.size(); ++i) add(indices[0], indices[i], indices[i + 1]);
    }
  }

  // Appends `count` values of one attribute for a primitive starting at vertex `base`. A part keeps an
  // attribute only when all its primitives have it: the first primitive decides, a later one without
  // it drops the attribute for the whole part.
  template <typename T, typename F>
  void merge_attribute(std::vector<T>& values, bool first, uint32_t base, std::size_t count, bool present,
                       F value) {
    if (!present || (!first && values.size() != base)) {
      values.clear();
      return;
    }
    for (std::size_t i = 0; i < count; ++i) values.push_back(value(i));
  }

  const std::string& path_;
  const bool strict_;
  tinygltf::Model model_;
  std::set<int> visiting_;
  GltfContent out_;
};

}  // namespace

GltfContent read_gltf(const std::string& path, bool strict) {
  return GltfReader(path, strict).read();
}

}  // namespace lucent::detail

namespace lucent {

bool is_gltf_path(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext == ".gltf" || ext == ".glb";
}

}  // namespace lucent
