// glTF 2.0 input: FlightHelmet against its flattened OBJ, the alpha-mode conformance scene, hand-made
// files for transforms, strips, sparse accessors and quantised attributes, and bad input.
#include <cmath>
#include <cstring>
#include <map>

#include "geometry_test_util.hpp"

namespace lucent {
namespace {

using test::expect_input_error;
using test::mesh_path;
using test::TempDir;

// Key of an OBJ group "node.mesh.pK.material.MODE" -> {"node/mesh/material", "MODE"}.
std::pair<std::string, std::string> obj_group_key(const std::string& group) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t dot; (dot = group.find('.', start)) != std::string::npos; start = dot + 1)
    parts.push_back(group.substr(start, dot - start));
  parts.push_back(group.substr(start));
  if (parts.size() < 5) return {group, ""};
  const std::string mode = parts.back();
  const std::string material = parts[parts.size() - 2];
  std::string node_mesh;
  for (std::size_t i = 0; i + 3 < parts.size(); ++i) node_mesh += (i ? "." : "") + parts[i];
  // node and mesh names contain no dots in these files: the first part is the node, the rest the mesh.
  const std::size_t dot = node_mesh.find('.');
  return {node_mesh.substr(0, dot) + "/" + node_mesh.substr(dot + 1) + "/" + material, mode};
}

struct Triangles {
  std::vector<std::array<glm::dvec3, 3>> corners;
};

// Triangles of each OBJ group, keyed as the glTF objects are named.
std::map<std::string, Triangles> obj_groups(const Mesh& obj, std::map<std::string, std::string>* modes) {
  std::map<std::string, Triangles> out;
  for (std::size_t t = 0; t < obj.triangles.size(); ++t) {
    const auto key = obj_group_key(obj.group_names[obj.triangle_group[t]]);
    if (modes) (*modes)[key.first] = key.second;
    const auto& tri = obj.triangles[t];
    out[key.first].corners.push_back({obj.positions[tri[0]], obj.positions[tri[1]], obj.positions[tri[2]]});
  }
  return out;
}

// Compares each glTF object with the OBJ group of its name: same triangles in the same order, world
// positions within `tolerance` relative to the scene's size. Returns the triangles compared.
std::size_t expect_same_triangles(const Scene& scene, const Mesh& obj, double tolerance) {
  const std::map<std::string, Triangles> groups = obj_groups(obj, nullptr);
  Bounds b = scene.bounds();
  const double scale = std::max(b.diagonal(), 1e-300);
  std::size_t compared = 0;
  double worst = 0.0;
  for (const Object& o : scene.objects) {
    const auto g = groups.find(o.name);
    if (g == groups.end()) {
      ADD_FAILURE() << "no OBJ group for " << o.name;
      continue;
    }
    EXPECT_EQ(o.mesh.triangles.size(), g->second.corners.size()) << o.name;
    for (std::size_t t = 0; t < std::min(o.mesh.triangles.size(), g->second.corners.size()); ++t)
      for (int k = 0; k < 3; ++k)
        worst = std::max(
            worst, glm::length(o.mesh.positions[o.mesh.triangles[t][k]] - g->second.corners[t][k]) / scale);
    compared += o.mesh.triangles.size();
  }
  EXPECT_LE(worst, tolerance);
  return compared;
}

TEST(Gltf, FlightHelmetMatchesTheFlattenedObj) {
  const Scene gltf = load_scene(mesh_path("FlightHelmet/FlightHelmet.gltf"));
  test::check_scene_invariants(gltf);
  const Mesh obj = load_mesh(mesh_path("FlightHelmet/FlightHelmet_world.obj"));
  EXPECT_EQ(gltf.triangle_count(), 94722u);
  EXPECT_EQ(gltf.triangle_count(), obj.triangles.size());
  EXPECT_EQ(expect_same_triangles(gltf, obj, 1e-6), obj.triangles.size());
  // The lenses are translucent from their BLEND material alone; everything else is opaque.
  EXPECT_EQ(gltf.translucent_triangle_count(), 736u);
  for (const Object& o : gltf.objects)
    EXPECT_EQ(o.translucent, o.name.find("LensesMat") != std::string::npos) << o.name;
  // The copy has no images: one warning per image a material uses, naming it.
  ASSERT_FALSE(gltf.warnings.empty());
  for (const std::string& w : gltf.warnings) {
    EXPECT_NE(w.find("FlightHelmet.gltf: images["), std::string::npos) << w;
    EXPECT_NE(w.find(".png': cannot be read"), std::string::npos) << w;
  }
  for (const Object& o : gltf.objects) EXPECT_TRUE(o.material.texture.empty()) << o.name;
}

TEST(Gltf, StrictMakesAMissingImageAnError) {
  LoadOptions strict;
  strict.strict = true;
  expect_input_error([&] { load_scene(mesh_path("FlightHelmet/FlightHelmet.gltf"), strict); },
                     {"FlightHelmet.gltf", "images[0] 'FlightHelmet_baseColor.png'", "--strict"});
}

TEST(Gltf, AlphaBlendModeTestClassifiesEveryMaterial) {
  const Scene gltf = load_scene(mesh_path("AlphaBlendModeTest/AlphaBlendModeTest.glb"));
  test::check_scene_invariants(gltf);
  // Its JPEG textures (the opaque bed and backdrop) are warnings: the renderer takes PNG only.
  for (const std::string& w : gltf.warnings) EXPECT_NE(w.find("is not a PNG image"), std::string::npos) << w;
  const Mesh obj = load_mesh(mesh_path("AlphaBlendModeTest/AlphaBlendModeTest_world.obj"));
  std::map<std::string, std::string> modes;
  obj_groups(obj, &modes);
  EXPECT_EQ(expect_same_triangles(gltf, obj, 1e-6), obj.triangles.size());
  std::map<std::string, int> counts;
  for (const Object& o : gltf.objects) {
    const std::string& mode = modes[o.name];
    ++counts[mode];
    EXPECT_EQ(o.translucent, mode == "BLEND") << o.name;
    EXPECT_EQ(o.material.alpha_cutoff > 0.0f, mode == "MASK") << o.name;
    if (mode == "OPAQUE") {
      EXPECT_EQ(o.material.base_rgba.a, 1.0f) << o.name;
    }
  }
  EXPECT_GT(counts["BLEND"], 0);
  EXPECT_GT(counts["MASK"], 0);
  EXPECT_GT(counts["OPAQUE"], 0);
  std::map<std::string, float> cutoff;
  for (const Object& o : gltf.objects) cutoff[o.name] = o.material.alpha_cutoff;
  EXPECT_FLOAT_EQ(cutoff["TestCutoff25/TestCutoff25Mesh/MatCutoff25"], 0.25f);
  EXPECT_FLOAT_EQ(cutoff["TestCutoffDefault/TestCutoffDefaultMesh/MatCutoffDefault"], 0.5f);
  EXPECT_FLOAT_EQ(cutoff["TestCutoff75/TestCutoff75Mesh/MatCutoff75"], 0.75f);
  // Embedded PNG textures reach the objects as files.
  std::size_t textured = 0;
  for (const Object& o : gltf.objects)
    if (!o.material.texture.empty()) {
      ++textured;
      EXPECT_TRUE(std::ifstream(o.material.texture).good()) << o.material.texture;
      EXPECT_FALSE(o.mesh.uvs.empty()) << o.name;
    }
  EXPECT_GT(textured, 0u);
}

// ---- hand-made files ----------------------------------------------------------------------------------

std::string bytes_of(const std::vector<float>& f) {
  return std::string(reinterpret_cast<const char*>(f.data()), f.size() * sizeof(float));
}

// A .gltf with buffer "b.bin" holding `bin`, and the given accessors / bufferViews / meshes / nodes JSON.
std::string write_gltf(const TempDir& dir, const std::string& name, const std::string& bin,
                       const std::string& body, bool write_bin = true) {
  if (write_bin) dir.write("b.bin", bin);
  return dir.write(name, R"({"asset": {"version": "2.0"}, "scene": 0,
    "buffers": [{"uri": "b.bin", "byteLength": )" +
                             std::to_string(bin.size()) + "}], " + body + "}");
}

const std::vector<float> kQuad = {0, 0, 0, 1, 0, 0,
                                  1, 1, 0, 0, 1, 0};  // 4 vertices, a strip makes 2 triangles

std::string one_primitive(int mode, const std::string& node = R"({"mesh": 0})",
                          const std::string& accessor_extra = "") {
  return R"("bufferViews": [{"buffer": 0, "byteLength": 48}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3")" +
         accessor_extra + R"(}],
    "meshes": [{"name": "m", "primitives": [{"attributes": {"POSITION": 0}, "mode": )" +
         std::to_string(mode) + R"(}]}],
    "nodes": [)" +
         node + R"(], "scenes": [{"nodes": [0]}])";
}

TEST(Gltf, StripsFansAndNodeTransformsInDouble) {
  TempDir dir;
  // Strip: triangles (0,1,2) and (2,1,3); a node translated by 10^7 + 0.5 keeps its half exactly.
  const Scene strip = load_scene(
      write_gltf(dir, "strip.gltf", bytes_of(kQuad),
                 one_primitive(5, R"({"name": "n", "mesh": 0, "translation": [10000000.5, 0, 0]})")));
  ASSERT_EQ(strip.objects.size(), 1u);
  EXPECT_EQ(strip.objects[0].name, "n/m/default");
  EXPECT_EQ(strip.objects[0].mesh.triangles.size(), 2u);
  EXPECT_EQ(strip.objects[0].mesh.positions[1].x, 10000001.5);
  EXPECT_FALSE(strip.objects[0].translucent);  // no material: OPAQUE
  // Fan with a parent rotated a quarter turn about z and a child scaled by 2.
  const Scene fan = load_scene(
      write_gltf(dir, "fan.gltf", bytes_of(kQuad), R"("bufferViews": [{"buffer": 0, "byteLength": 48}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 6}]}],
    "nodes": [{"rotation": [0, 0, 0.7071067811865476, 0.7071067811865476], "children": [1]}, {"mesh": 0, "scale": [2, 2, 2]}],
    "scenes": [{"nodes": [0]}])"));
  ASSERT_EQ(fan.objects.size(), 1u);
  EXPECT_EQ(fan.objects[0].mesh.triangles.size(), 2u);
  const glm::dvec3 p =
      fan.objects[0].mesh.positions[1];  // (1, 0, 0) scaled to (2, 0, 0), turned to (0, 2, 0)
  EXPECT_NEAR(p.x, 0.0, 1e-15);
  EXPECT_NEAR(p.y, 2.0, 1e-15);
}

TEST(Gltf, SparseAndQuantisedAccessors) {
  TempDir dir;
  // Positions as normalised unsigned bytes (KHR_mesh_quantization), then vertex 2 replaced sparsely.
  std::string bin;
  const unsigned char pos[12] = {0, 0, 0, 0, 255, 0, 0, 0, 0, 255, 0, 0};  // 3 x (x, y, z, pad)
  bin.append(reinterpret_cast<const char*>(pos), sizeof pos);
  const uint16_t sparse_index = 2;
  bin.append(reinterpret_cast<const char*>(&sparse_index), 2);
  bin.append("\0\0", 2);
  const unsigned char sparse_value[4] = {0, 0, 255, 0};
  bin.append(reinterpret_cast<const char*>(sparse_value), 4);
  const Scene s = load_scene(write_gltf(dir, "q.gltf", bin, R"("extensionsUsed": ["KHR_mesh_quantization"],
    "extensionsRequired": ["KHR_mesh_quantization"],
    "bufferViews": [{"buffer": 0, "byteLength": 12, "byteStride": 4}, {"buffer": 0, "byteOffset": 12, "byteLength": 2},
                    {"buffer": 0, "byteOffset": 16, "byteLength": 4}],
    "accessors": [{"bufferView": 0, "componentType": 5121, "normalized": true, "count": 3, "type": "VEC3",
                   "sparse": {"count": 1, "indices": {"bufferView": 1, "componentType": 5123},
                              "values": {"bufferView": 2}}}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
    "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}])"));
  ASSERT_EQ(s.objects.size(), 1u);
  const Mesh& m = s.objects[0].mesh;
  ASSERT_EQ(m.positions.size(), 3u);
  EXPECT_EQ(m.positions[1], glm::dvec3(1.0, 0.0, 0.0));
  EXPECT_EQ(m.positions[2], glm::dvec3(0.0, 0.0, 1.0));  // the sparse value, not (0, 1, 0)
}

TEST(Gltf, MaterialsMapToTheSceneModel) {
  TempDir dir;
  const std::string body = R"("bufferViews": [{"buffer": 0, "byteLength": 48}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"}],
    "materials": [{"name": "glass", "alphaMode": "BLEND", "pbrMetallicRoughness": {"baseColorFactor": [1, 0, 0, 0.25]}},
                  {"name": "leaf", "alphaMode": "MASK", "alphaCutoff": 0.3, "doubleSided": true},
                  {"name": "water", "extensions": {"KHR_materials_transmission": {"transmissionFactor": 0.8}}}],
    "meshes": [{"name": "m", "primitives": [{"attributes": {"POSITION": 0}, "mode": 5, "material": 0},
                                            {"attributes": {"POSITION": 0}, "mode": 5, "material": 1},
                                            {"attributes": {"POSITION": 0}, "mode": 5, "material": 2}]}],
    "nodes": [{"name": "n", "mesh": 0}], "scenes": [{"nodes": [0]}],
    "cameras": [{"type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.1}}])";
  const Scene s = load_scene(write_gltf(dir, "m.gltf", bytes_of(kQuad), body));
  ASSERT_EQ(s.objects.size(), 3u);
  EXPECT_EQ(s.objects[0].name, "n/m/glass");
  EXPECT_TRUE(s.objects[0].translucent);
  EXPECT_EQ(s.objects[0].material.base_rgba, glm::vec4(1, 0, 0, 0.25f));
  EXPECT_FALSE(s.objects[0].material.double_sided);
  EXPECT_FALSE(s.objects[1].translucent);
  EXPECT_FLOAT_EQ(s.objects[1].material.alpha_cutoff, 0.3f);
  EXPECT_TRUE(s.objects[1].material.double_sided);
  EXPECT_TRUE(s.objects[2].translucent);
  EXPECT_EQ(s.objects[2].material.blend, BlendMode::Transmit);
  EXPECT_FLOAT_EQ(s.objects[2].material.base_rgba.a, 0.8f);
  // No camera node: the file's camera is unused and the scene gets default cameras.
  EXPECT_EQ(s.cameras.size(), default_cameras(s.bounds()).size());
  // A scene file overrides the mapping per object, as for other meshes.
  const std::string scene =
      dir.write("s.json", R"({"objects": [{"name": "x", "mesh": "m.gltf", "translucent": true,
    "blend": "additive", "color": [0, 1, 0, 0.5]}]})");
  const Scene over = load_scene(scene);
  ASSERT_EQ(over.objects.size(), 3u);
  EXPECT_EQ(over.objects[1].name, "x/n/m/leaf");
  for (const Object& o : over.objects) {
    EXPECT_TRUE(o.translucent);
    EXPECT_EQ(o.material.blend, BlendMode::Additive);
    EXPECT_EQ(o.material.base_rgba, glm::vec4(0, 1, 0, 0.5f));
  }
}

TEST(Gltf, CameraNodes) {
  TempDir dir;
  const std::string body = R"("bufferViews": [{"buffer": 0, "byteLength": 48}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 5}]}],
    "nodes": [{"mesh": 0}, {"camera": 0, "translation": [0, 0, 5]},
              {"camera": 1, "translation": [3, 0, 0], "rotation": [0, 0.7071067811865476, 0, 0.7071067811865476]}],
    "scenes": [{"nodes": [0, 1, 2]}],
    "cameras": [{"name": "persp", "type": "perspective", "perspective": {"yfov": 0.7853981633974483, "znear": 0.1}},
                {"type": "orthographic", "orthographic": {"xmag": 2, "ymag": 2, "znear": 0.1, "zfar": 10}}])";
  const Scene s = load_scene(write_gltf(dir, "c.gltf", bytes_of(kQuad), body));
  ASSERT_EQ(s.cameras.size(), 2u);
  EXPECT_EQ(s.cameras[0].name, "persp");
  EXPECT_EQ(s.cameras[0].eye, glm::dvec3(0, 0, 5));
  EXPECT_NEAR(s.cameras[0].fov_deg, 45.0, 1e-12);
  EXPECT_FALSE(s.cameras[0].orthographic);
  EXPECT_NEAR(s.cameras[0].target.z, 4.0, 1e-12);  // looking down -z
  EXPECT_TRUE(s.cameras[1].orthographic);
  // Turned a quarter about +y, -z points to -x; the view is 2 x ymag high.
  const glm::dvec3 d = s.cameras[1].target - s.cameras[1].eye;
  EXPECT_NEAR(d.x / glm::length(d), -1.0, 1e-12);
  EXPECT_NEAR(2.0 * glm::length(d) * std::tan(glm::radians(s.cameras[1].fov_deg / 2.0)), 4.0, 1e-12);
}

TEST(Gltf, BadInputNamesTheFileAndTheElement) {
  TempDir dir;
  // Points and lines are refused, naming the primitive.
  expect_input_error([&] { load_scene(write_gltf(dir, "p.gltf", bytes_of(kQuad), one_primitive(0))); },
                     {"p.gltf", "meshes[0].primitives[0]", "points or lines"});
  // A missing .bin.
  expect_input_error(
      [&] {
        std::filesystem::remove(dir.path("b.bin"));
        load_scene(write_gltf(dir, "nobin.gltf", bytes_of(kQuad), one_primitive(5), false));
      },
      {"nobin.gltf", "b.bin"});
  // An accessor past the end of its buffer view.
  expect_input_error(
      [&] {
        load_scene(write_gltf(dir, "range.gltf", bytes_of(kQuad),
                              one_primitive(5, R"({"mesh": 0})", R"(, "byteOffset": 4)")));
      },
      {"range.gltf", "accessors[0]", "run past the end"});
  // NaN positions.
  std::vector<float> nan_quad = kQuad;
  nan_quad[4] = std::nanf("");
  expect_input_error([&] { load_scene(write_gltf(dir, "nan.gltf", bytes_of(nan_quad), one_primitive(5))); },
                     {"nan.gltf", "meshes[0].primitives[0].attributes.POSITION", "vertex 1 is not finite"});
  // An index out of range.
  std::string bin = bytes_of(kQuad);
  const uint16_t idx[4] = {0, 1, 9, 0};
  bin.append(reinterpret_cast<const char*>(idx), sizeof idx);
  expect_input_error(
      [&] {
        load_scene(write_gltf(
            dir, "idx.gltf", bin,
            R"("bufferViews": [{"buffer": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 6}],
          "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
                        {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}],
          "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
          "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}])"));
      },
      {"idx.gltf", "meshes[0].primitives[0].indices", "index 2 (9) is out of range"});
  // A node that is its own ancestor.
  expect_input_error(
      [&] {
        load_scene(write_gltf(dir, "cycle.gltf", bytes_of(kQuad),
                              one_primitive(5, R"({"mesh": 0, "children": [0]})")));
      },
      {"cycle.gltf", "nodes[0]", "cycle"});
  // A truncated .glb.
  std::ifstream in(mesh_path("AlphaBlendModeTest/AlphaBlendModeTest.glb"), std::ios::binary);
  std::string glb((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(glb.size(), 5000u);
  const std::string cut = dir.write("cut.glb", glb.substr(0, glb.size() / 2));
  expect_input_error([&] { load_scene(cut); }, {"cut.glb"});
  const std::string tiny = dir.write("tiny.glb", glb.substr(0, 10));
  expect_input_error([&] { load_scene(tiny); }, {"tiny.glb"});
}

}  // namespace
TEST(Gltf, SamplerWrapModesReachTheMaterial) {
  TempDir dir;
  auto body = [](const std::string& wrap_s) {
    return R"("bufferViews": [{"buffer": 0, "byteLength": 48}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"}],
    "images": [{"uri": "missing.png"}], "samplers": [{"wrapS": )" +
           wrap_s + R"(, "wrapT": 33648}], "textures": [{"source": 0, "sampler": 0}],
    "materials": [{"name": "tiles", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
    "meshes": [{"name": "m", "primitives": [{"attributes": {"POSITION": 0}, "mode": 5, "material": 0}]}],
    "nodes": [{"name": "n", "mesh": 0}], "scenes": [{"nodes": [0]}])";
  };
  const Scene s = load_scene(write_gltf(dir, "w.gltf", bytes_of(kQuad), body("33071")));
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_EQ(s.objects[0].material.wrap_s, TextureWrap::ClampToEdge);
  EXPECT_EQ(s.objects[0].material.wrap_t, TextureWrap::MirroredRepeat);
  expect_input_error([&] { load_scene(write_gltf(dir, "bad.gltf", bytes_of(kQuad), body("1234"))); },
                     {"bad.gltf", "samplers[0].wrapS"});
}

}  // namespace lucent
