// Scene mirrors: the `mirrors` array of a scene file and make_mirror's checks (planar, convex, at
// least 3 finite corners), each error naming the file, the element and the mirror.
#include "geometry_test_util.hpp"

namespace lucent {
namespace {

using test::expect_input_error;
using test::TempDir;

std::string scene_with(const std::string& mirrors) {
  return R"({"objects": [{"generator": "pinwheel"}], "mirrors": )" + mirrors + "}";
}

TEST(Mirrors, TheMirrorSceneHasOneTintedMirrorFacingPlusZ) {
  const Scene scene = load_scene(test::data_path("scenes/mirror.json"));
  ASSERT_EQ(scene.mirrors.size(), 1u);
  const Mirror& m = scene.mirrors[0];
  EXPECT_EQ(m.name, "wall");
  EXPECT_EQ(m.polygon.size(), 4u);
  EXPECT_NEAR(m.normal.z, 1.0, 1e-12);
  EXPECT_NEAR(m.side(glm::dvec3(0.0, 0.0, -1.5)), 0.0, 1e-12);
  EXPECT_GT(m.color.a, 0.0f);
  LoadOptions off;
  off.mirrors = false;
  EXPECT_TRUE(load_scene(test::data_path("scenes/mirror.json"), off).mirrors.empty());
}

TEST(Mirrors, FrontIsTheCounterClockwiseSideAndThreeComponentsMeanAPerfectMirror) {
  TempDir dir;
  const Scene scene = load_scene(dir.write(
      "s.json", scene_with(R"([{"polygon": [[0, 0, 1], [0, 1, 1], [1, 0, 1]], "color": [1, 1, 1]}])")));
  ASSERT_EQ(scene.mirrors.size(), 1u);
  EXPECT_EQ(scene.mirrors[0].name, "mirror0");
  EXPECT_NEAR(scene.mirrors[0].normal.z, -1.0, 1e-12);  // clockwise seen from +Z
  EXPECT_GT(scene.mirrors[0].side(glm::dvec3(0, 0, 0)), 0.0);
  EXPECT_EQ(scene.mirrors[0].color.a, 0.0f);
}

TEST(Mirrors, BadMirrorsAreErrorsNamingTheMirror) {
  TempDir dir;
  const std::string path = dir.write(
      "bad.json", scene_with(R"([{"name": "bent", "polygon": [[0,0,0], [1,0,0], [1,1,0.1], [0,1,0]]}])"));
  expect_input_error([&] { load_scene(path); }, {"bad.json", "mirrors[0]", "mirror 'bent'", "not planar"});
  const std::string dart = dir.write(
      "dart.json",
      scene_with(R"([{"name": "dart", "polygon": [[0,0,0], [2,0,0], [1,0.5,0], [2,2,0], [0,2,0]]}])"));
  expect_input_error([&] { load_scene(dart); }, {"mirror 'dart'", "not convex"});
  const std::string star = dir.write(
      "star.json", scene_with(R"([{"name": "star", "polygon": [[0,1,0], [0.588,-0.809,0], [-0.951,0.309,0],
        [0.951,0.309,0], [-0.588,-0.809,0]]}])"));
  expect_input_error([&] { load_scene(star); }, {"mirror 'star'", "not convex"});
  const std::string two =
      dir.write("two.json", scene_with(R"([{"name": "two", "polygon": [[0,0,0], [1,0,0]]}])"));
  expect_input_error([&] { load_scene(two); }, {"mirror 'two'", "at least 3 corners"});
  const std::string line =
      dir.write("line.json", scene_with(R"([{"name": "line", "polygon": [[0,0,0], [1,0,0], [2,0,0]]}])"));
  expect_input_error([&] { load_scene(line); }, {"mirror 'line'", "no area"});
  const std::string key = dir.write("key.json", scene_with(R"([{"name": "k", "shape": 1}])"));
  expect_input_error([&] { load_scene(key); }, {"mirrors[0].shape", "unknown key"});
  const std::string colour = dir.write(
      "colour.json", scene_with(R"([{"polygon": [[0,0,0], [1,0,0], [0,1,0]], "color": [2, 0, 0, 0]}])"));
  expect_input_error([&] { load_scene(colour); }, {"mirrors[0].color[0]", "outside [0, 1]"});
}

}  // namespace
}  // namespace lucent
