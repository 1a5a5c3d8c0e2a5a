// validate_scene, Scene queries and default cameras.
#include "geometry_test_util.hpp"

namespace lucent {
namespace {

using test::expect_input_error;
using test::TempDir;

Scene one_triangle_scene() {
  Scene scene;
  scene.source = "unit";
  Object o;
  o.name = "tri";
  o.mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  o.mesh.triangles = {{0, 1, 2}};
  scene.objects.push_back(o);
  return scene;
}

TEST(Validate, DropsZeroAreaTrianglesAndCountsThem) {
  Scene scene = one_triangle_scene();
  Mesh& m = scene.objects[0].mesh;
  m.positions.push_back({2, 0, 0});  // collinear with 0 and 1
  m.triangles.push_back({0, 1, 3});  // zero area
  m.triangles.push_back({1, 1, 2});  // repeated index
  validate_scene(scene);
  EXPECT_EQ(scene.objects[0].mesh.triangles.size(), 1u);
  EXPECT_EQ(scene.stats.input_triangles, 3u);
  EXPECT_EQ(scene.stats.dropped_degenerate, 2u);
  validate_scene(scene);  // idempotent: nothing counted twice
  EXPECT_EQ(scene.stats.input_triangles, 3u);
  EXPECT_EQ(scene.stats.dropped_degenerate, 2u);
}

TEST(Validate, DegenerateTrianglesInFilesAreDropped) {
  TempDir dir;
  const Scene scene = load_scene(dir.write("d.off",
                                           "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n"
                                           "1e7 1e7 0\n3 0 1 2\n3 0 2 2\n"));
  EXPECT_EQ(scene.stats.input_triangles, 2u);
  EXPECT_EQ(scene.stats.dropped_degenerate, 1u);
  EXPECT_EQ(scene.triangle_count(), 1u);
}

TEST(Validate, NearlyDegenerateFarFromOriginIsKept) {
  Scene scene = one_triangle_scene();
  // Off the line by one unit in the last place at 1e7: not zero area, and must survive.
  const double far = 1e7;
  scene.objects[0].mesh.positions = {
      {far, far, 0}, {far + 1, far + 1, 0}, {far + 2, std::nextafter(far + 2, 1e300), 0}};
  validate_scene(scene);
  EXPECT_EQ(scene.triangle_count(), 1u);
}

TEST(Validate, Errors) {
  {
    Scene s = one_triangle_scene();
    s.objects[0].mesh.positions[1].y = std::nan("");
    expect_input_error([&] { validate_scene(s); }, {"unit: objects[0] (tri): vertex 1", "non-finite"});
  }
  {
    Scene s = one_triangle_scene();
    s.objects[0].mesh.triangles[0][2] = 9;
    expect_input_error([&] { validate_scene(s); }, {"unit", "face 0", "out of range"});
  }
  {
    Scene s = one_triangle_scene();
    s.objects[0].mesh.normals.resize(2);
    expect_input_error([&] { validate_scene(s); }, {"unit", "normal array has 2 entries for 3 vertices"});
  }
  {
    Scene s = one_triangle_scene();
    s.objects[0].mesh.colors.assign(3, glm::vec4(1.5f));
    expect_input_error([&] { validate_scene(s); }, {"unit", "colour"});
  }
  {
    Scene s = one_triangle_scene();
    s.objects[0].mesh.triangle_group = {3};
    expect_input_error([&] { validate_scene(s); }, {"unit", "group"});
  }
  {
    Scene s = one_triangle_scene();
    s.objects[0].mesh.triangles.clear();
    expect_input_error([&] { validate_scene(s); }, {"unit", "no triangles"});
  }
  {
    Scene s = one_triangle_scene();
    s.objects[0].mesh.positions[2] = {2, 0, 0};
    expect_input_error([&] { validate_scene(s); }, {"unit", "no triangles", "zero area"});
  }
  {
    Scene s = one_triangle_scene();
    Camera c;
    c.up = glm::dvec3(0, 0, 1);  // parallel to the default view direction
    s.cameras.push_back(c);
    expect_input_error([&] { validate_scene(s); }, {"unit", "cameras[0]", "parallel"});
  }
}

TEST(Validate, BoundsAndCounts) {
  Scene scene = one_triangle_scene();
  EXPECT_TRUE(Scene().bounds().empty());
  scene.objects.push_back(scene.objects[0]);
  scene.objects[1].translucent = false;
  scene.objects[1].mesh.positions[0] = {-3, -4, -5};
  const Bounds b = scene.bounds();
  EXPECT_EQ(b.min, glm::dvec3(-3, -4, -5));
  EXPECT_EQ(b.max, glm::dvec3(1, 1, 0));
  EXPECT_EQ(scene.triangle_count(), 2u);
  EXPECT_EQ(scene.translucent_triangle_count(), 1u);
}

TEST(Validate, DefaultCamerasOnTheBoundingSphereOffAxis) {
  const Bounds b{glm::dvec3(1e7 - 1, -2, -3), glm::dvec3(1e7 + 1, 2, 3)};
  const std::vector<Camera> cams = default_cameras(b);
  ASSERT_EQ(cams.size(), 3u);
  const double radius = 0.5 * b.diagonal();
  for (std::size_t i = 0; i < cams.size(); ++i) {
    const glm::dvec3 d = cams[i].eye - b.center();
    EXPECT_NEAR(glm::length(d), 2.5 * radius, 1e-6 * radius);
    EXPECT_EQ(cams[i].target, b.center());
    for (int k = 0; k < 3; ++k) EXPECT_GT(std::abs(d[k]), 0.1 * radius) << "camera " << i << " axis " << k;
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_LT(glm::dot(glm::normalize(d), glm::normalize(cams[j].eye - b.center())), 0.9);
  }
  // A scene of one camera-ready triangle passes its own camera check.
  Scene scene = one_triangle_scene();
  scene.cameras = default_cameras(scene.bounds());
  validate_scene(scene);
}

}  // namespace
}  // namespace lucent
