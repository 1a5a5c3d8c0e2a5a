// load_scene: scene files, bare meshes, transforms, colouring rules, group splitting, and errors.
#include <set>

#include "geometry_test_util.hpp"

namespace lucent {
namespace {

using test::expect_input_error;
using test::mesh_path;
using test::TempDir;

const char* kQuadOff = "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n";
// Two separate triangles (two parts) plus a quad (one part of two faces).
const char* kThreePartsOff =
    "OFF\n10 3 0\n0 0 0\n1 0 0\n0 1 0\n5 0 0\n6 0 0\n5 1 0\n0 0 3\n1 0 3\n1 1 3\n0 1 3\n"
    "3 0 1 2\n3 3 4 5\n4 6 7 8 9\n";

std::size_t distinct_colors(const Mesh& m) {
  std::set<std::array<float, 4>> s;
  for (const glm::vec4& c : m.colors) s.insert({c.r, c.g, c.b, c.a});
  return s.size();
}

TEST(SceneJson, RepositoryScenesLoad) {
  for (const char* name : {"pinwheel", "crossing", "nested-shells", "soup", "stack", "showcase"}) {
    SCOPED_TRACE(name);
    const Scene scene = load_scene(test::data_path("scenes/" + std::string(name) + ".json"));
    test::check_scene_invariants(scene);
    EXPECT_GT(scene.translucent_triangle_count(), 0u);
  }
}

TEST(SceneJson, ShowcaseHoldsThreeGeneratorsSideBySide) {
  const Scene scene = load_scene(test::data_path("scenes/showcase.json"));
  std::set<std::string> prefixes;
  for (const Object& o : scene.objects) prefixes.insert(o.name.substr(0, o.name.find('/')));
  EXPECT_EQ(prefixes, (std::set<std::string>{"pinwheel", "crossing", "shells"}));
  for (std::size_t i = 0; i < scene.objects.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_NE(scene.objects[i].material.base_rgba, scene.objects[j].material.base_rgba)
          << scene.objects[i].name << " and " << scene.objects[j].name;
}

TEST(SceneJson, BareMeshIsOneTranslucentObjectNamedAfterFile) {
  TempDir dir;
  const Scene scene = load_scene(dir.write("quad.off", kQuadOff));
  ASSERT_EQ(scene.objects.size(), 1u);
  EXPECT_EQ(scene.objects[0].name, "quad");
  EXPECT_TRUE(scene.objects[0].translucent);
  EXPECT_EQ(scene.cameras.size(), 3u);
  test::check_scene_invariants(scene);
}

TEST(SceneJson, ColorByModes) {
  TempDir dir;
  const std::string path = dir.write("parts.off", kThreePartsOff);
  LoadOptions options;
  options.default_alpha = 0.25f;

  options.color_by = ColorBy::Part;
  const Scene parts = load_scene(path, options);
  EXPECT_EQ(distinct_colors(parts.objects[0].mesh), 3u);
  EXPECT_EQ(parts.objects[0].mesh.colors[0].a, 0.25f);

  options.color_by = ColorBy::Face;  // the quad is one input face: 3 faces, 4 triangles
  const Scene faces = load_scene(path, options);
  EXPECT_EQ(faces.objects[0].mesh.triangles.size(), 4u);
  EXPECT_EQ(distinct_colors(faces.objects[0].mesh), 3u);

  options.color_by = ColorBy::None;
  const Scene none = load_scene(path, options);
  EXPECT_TRUE(none.objects[0].mesh.colors.empty());
  EXPECT_EQ(none.objects[0].material.base_rgba.a, 0.25f);
}

TEST(SceneJson, PartsConnectThroughEqualPositions) {
  TempDir dir;
  // Two triangles that share an edge by position only (unwelded vertices): one part.
  const Scene scene = load_scene(dir.write("unwelded.off",
                                           "OFF\n6 2 0\n0 0 0\n1 0 0\n0 1 0\n1 0 0\n1 1 0\n0 1 0\n"
                                           "3 0 1 2\n3 3 4 5\n"));
  EXPECT_EQ(distinct_colors(scene.objects[0].mesh), 1u);
}

TEST(SceneJson, FileColoursAreKept) {
  TempDir dir;
  const Scene scene = load_scene(dir.write("c.off",
                                           "COFF\n3 1 0\n0 0 0 1 0 0 0.5\n1 0 0 1 0 0 0.5\n"
                                           "0 1 0 1 0 0 0.5\n3 0 1 2\n"));
  EXPECT_EQ(scene.objects[0].mesh.colors[0], glm::vec4(1, 0, 0, 0.5f));
  EXPECT_EQ(scene.objects[0].material.base_rgba, glm::vec4(1.0f));
}

TEST(SceneJson, TransformsApplyScaleRotateTranslateAndInverseTransposeNormals) {
  TempDir dir;
  dir.write("n.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0.70710678 0.70710678 0\nf 1//1 2//1 3//1\n");
  const std::string scene_path = dir.write("t.json", R"({"objects": [
      {"mesh": "n.obj", "transform": {"scale": [2, 1, 1], "rotate": [0, 0, 1, 90], "translate": [10, 20, 30]}},
      {"mesh": "n.obj", "name": "m", "transform": {"matrix": [1,0,0,5, 0,1,0,0, 0,0,1,0, 0,0,0,1]}}]})");
  const Scene scene = load_scene(scene_path);
  const Mesh& m = scene.objects[0].mesh;
  // (1,0,0) -> scale (2,0,0) -> rotate 90 about Z (0,2,0) -> translate; quarter turns are exact.
  EXPECT_EQ(m.positions[1], glm::dvec3(10, 22, 30));
  EXPECT_EQ(m.positions[2], glm::dvec3(9, 20, 30));
  // Normal (1,1,0)/sqrt2 under scale x2 goes by the inverse transpose to (0.5,1,0), then rotates.
  const glm::vec3 expected = glm::normalize(glm::vec3(-1.0f, 0.5f, 0.0f));
  EXPECT_NEAR(m.normals[0].x, expected.x, 1e-6);
  EXPECT_NEAR(m.normals[0].y, expected.y, 1e-6);
  EXPECT_EQ(scene.objects[1].mesh.positions[1], glm::dvec3(6, 0, 0));
  EXPECT_EQ(scene.objects[1].name, "m");
}

TEST(SceneJson, MirrorTransformFlipsWinding) {
  TempDir dir;
  dir.write("q.off", kQuadOff);
  const Scene plain = load_scene(dir.write("a.json", R"({"objects": [{"mesh": "q.off"}]})"));
  const Scene mirrored = load_scene(dir.write("b.json", R"({"objects": [{"mesh": "q.off",
      "transform": {"scale": [-1, 1, 1]}}]})"));
  auto normal_z = [](const Mesh& m) {
    const auto& t = m.triangles[0];
    return glm::cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]).z;
  };
  EXPECT_GT(normal_z(plain.objects[0].mesh), 0.0);
  EXPECT_GT(normal_z(mirrored.objects[0].mesh), 0.0);
}

TEST(SceneJson, MaterialFieldsAndCameras) {
  TempDir dir;
  dir.write("q.off", kQuadOff);
  dir.write("tex.png", "not really a png, existence is what load checks");
  const Scene scene = load_scene(dir.write("m.json", R"({"description": "test", "objects": [
      {"mesh": "q.off", "color": [0.2, 0.4, 0.6, 0.3], "blend": "transmit", "texture": "tex.png"},
      {"mesh": "q.off", "name": "wall", "translucent": false, "color": [1, 1, 1]}],
      "cameras": [{"name": "c", "eye": [0, 0, 5], "target": [0.5, 0.5, 0], "up": [0, 1, 0], "fov": 30},
                  {"eye": [0, 0, 5], "orthographic": true}]})"));
  ASSERT_EQ(scene.objects.size(), 2u);
  EXPECT_EQ(scene.objects[0].material.base_rgba, glm::vec4(0.2f, 0.4f, 0.6f, 0.3f));
  EXPECT_EQ(scene.objects[0].material.blend, BlendMode::Transmit);
  EXPECT_EQ(scene.objects[0].material.texture, dir.path("tex.png"));
  EXPECT_TRUE(scene.objects[0].mesh.colors.empty());
  EXPECT_FALSE(scene.objects[1].translucent);
  EXPECT_EQ(scene.translucent_triangle_count(), 2u);
  ASSERT_EQ(scene.cameras.size(), 2u);
  EXPECT_EQ(scene.cameras[0].name, "c");
  EXPECT_EQ(scene.cameras[0].fov_deg, 30.0);
  EXPECT_TRUE(scene.cameras[1].orthographic);
}

TEST(SceneJson, GeneratorObjectsTakeTransformAndName) {
  TempDir dir;
  const Scene scene = load_scene(dir.write("g.json", R"({"objects": [
      {"name": "s", "generator": "stack", "params": {"layers": 3}, "transform": {"translate": [100, 0, 0]}},
      {"generator": "soup", "params": {"n": 5}, "color": [1, 0, 0, 0.5]}]})"));
  ASSERT_EQ(scene.objects.size(), 4u);
  EXPECT_EQ(scene.objects[0].name, "s/layer0");
  EXPECT_EQ(scene.objects[3].name, "soup");
  EXPECT_GE(scene.objects[0].mesh.positions[0].x, 99.0);
  EXPECT_TRUE(scene.objects[3].mesh.colors.empty());
  EXPECT_EQ(scene.objects[3].material.base_rgba, glm::vec4(1, 0, 0, 0.5f));
}

// The repository's scene file for the helmet; the only test that loads the 94,722 triangles.
TEST(SceneJson, FlightHelmetSplitsLensesFromOpaque) {
  const Scene scene = load_scene(test::data_path("scenes/flight-helmet.json"));
  test::check_scene_invariants(scene);
  ASSERT_EQ(scene.objects.size(), 2u);
  EXPECT_EQ(scene.objects[0].name, "helmet");
  EXPECT_TRUE(scene.objects[0].translucent);
  EXPECT_EQ(scene.objects[1].name, "helmet/opaque");
  EXPECT_FALSE(scene.objects[1].translucent);
  EXPECT_EQ(scene.objects[1].material.base_rgba.a, 1.0f);
  EXPECT_EQ(scene.stats.input_triangles, 94722u);
  // 736 lens triangles and 93,986 opaque ones, less whatever zero-area triangles were dropped.
  const std::size_t lenses = scene.objects[0].mesh.triangles.size(),
                    rest = scene.objects[1].mesh.triangles.size();
  EXPECT_EQ(lenses + rest + scene.stats.dropped_degenerate, 94722u);
  EXPECT_LE(lenses, 736u);
  EXPECT_GE(lenses + scene.stats.dropped_degenerate, 736u);
  EXPECT_LE(rest, 93986u);
}

TEST(SceneJson, ErrorsNameFileElementAndProblem) {
  TempDir dir;
  dir.write("q.off", kQuadOff);
  dir.write("bad.off", "OFF\n3 1 0\n0 0 0\n");
  struct Case {
    const char* file;
    const char* content;
    std::vector<std::string> parts;
  };
  const Case cases[] = {
      {"syntax.json", R"({"objects": [)", {"invalid JSON"}},
      {"empty.json", "", {"empty"}},
      {"top.json", R"({"objects": [{"mesh": "q.off"}], "lights": []})", {"lights", "unknown key"}},
      {"key.json",
       R"({"objects": [{"mesh": "q.off", "colour": [1, 0, 0]}]})",
       {"objects[0].colour", "unknown key"}},
      {"color.json",
       R"({"objects": [{"mesh": "q.off"}, {"mesh": "q.off", "color": [1, 2, 0]}]})",
       {"objects[1].color[1]", "outside [0, 1]"}},
      {"color3.json",
       R"({"objects": [{"mesh": "q.off", "color": "red"}]})",
       {"objects[0].color", "expected"}},
      {"blend.json",
       R"({"objects": [{"mesh": "q.off", "blend": "multiply"}]})",
       {"objects[0].blend", "multiply"}},
      {"both.json",
       R"({"objects": [{"mesh": "q.off", "generator": "soup"}]})",
       {"objects[0]", "exactly one"}},
      {"missing.json",
       R"({"objects": [{"mesh": "nope.off"}]})",
       {"objects[0].mesh", "nope.off", "cannot open"}},
      {"badmesh.json", R"({"objects": [{"mesh": "bad.off"}]})", {"objects[0].mesh", "bad.off", "truncated"}},
      {"param.json",
       R"({"objects": [{"generator": "soup", "params": {"count": 3}}]})",
       {"objects[0].params", "count", "unknown parameter"}},
      {"gen.json",
       R"({"objects": [{"generator": "teapot"}]})",
       {"objects[0].generator", "unknown generator"}},
      {"singular.json",
       R"({"objects": [{"mesh": "q.off", "transform": {"scale": 0}}]})",
       {"objects[0].transform", "singular"}},
      {"tkey.json",
       R"({"objects": [{"mesh": "q.off", "transform": {"shear": 1}}]})",
       {"objects[0].transform.shear"}},
      {"camera.json",
       R"({"objects": [{"mesh": "q.off"}], "cameras": [{"eye": [0, 0, 0]}]})",
       {"cameras[0]", "same point"}},
      {"groups.json",
       R"({"objects": [{"mesh": "q.off", "translucent_groups": "X"}]})",
       {"objects[0].translucent_groups", "no groups"}},
      {"noobjects.json", R"({"cameras": []})", {"objects"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.file);
    std::vector<std::string> parts = c.parts;
    parts.push_back(c.file);
    expect_input_error([&] { load_scene(dir.write(c.file, c.content)); }, parts);
    // The message starts with the scene file's name.
    try {
      load_scene(dir.path(c.file));
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(dir.path(c.file) + ": ", 0), 0u) << e.what();
    }
  }
}

}  // namespace
}  // namespace lucent
