// Planar mirrors (planar_mirror.cpp) against the ray-cast reference, which follows the reflection on
// the CPU. Each pitfall of the stencil-mirror recipe has a test that draws the scene with all steps (it
// must match the ray cast) and with the step under test turned off (MirrorSteps), where the pitfall
// must show: the tests can fail, and each says what the missing step does.
#include <gtest/gtest.h>

#include "lucent/build.hpp"
#include "lucent/render.hpp"
#include "support/data.hpp"
#include "test_models.hpp"

namespace lucent {
namespace {

using test::ModelBuilder;
using Steps = Renderer::MirrorSteps;

constexpr int kSize = 96;

// The mirror: the square |x|, |y| <= 1 in z = 0, front +Z.
Mirror wall() {
  return make_mirror("wall", {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}}, glm::vec4(0.0f));
}

// Looks obliquely at the mirror from the front (-X side); what is at x > 0 in front of it is seen in it.
Camera oblique_camera(double z = 3.0) {
  Camera c;
  c.name = "oblique";
  c.eye = {-2.5, 0.0, z};
  c.target = {0.0, 0.0, 0.0};
  return c;
}

// A square in z = `z` centred at (cx, cy), facing +Z or, with `facing_mirror`, -Z.
void square(ModelBuilder& b, uint32_t object, double cx, double cy, double z, double h, bool facing_mirror) {
  const glm::dvec3 p0(cx - h, cy - h, z), p1(cx + h, cy - h, z), p2(cx + h, cy + h, z), p3(cx - h, cy + h, z);
  if (facing_mirror)
    b.quad(object, p0, p3, p2, p1);
  else
    b.quad(object, p0, p1, p2, p3);
}

const glm::vec4 kGreen(0.0f, 1.0f, 0.0f, 1.0f), kRed(1.0f, 0.0f, 0.0f, 1.0f), kBlue(0.0f, 0.0f, 1.0f, 1.0f),
    kMagenta(1.0f, 0.0f, 1.0f, 1.0f);

// behind: a green square behind the mirror (its line of sight crosses the mirror); backdrop: a blue
// square in front of the mirror facing it, seen only in it, behind the green one's line of sight;
// facing: a red square facing the mirror (from the eye, its back); between: a magenta square in front
// of the mirror where the green square's unclipped reflection would be in front of it.
struct Parts {
  bool behind = false, backdrop = false, facing = false, between = false;
};
BspModel pitfall_model(const Parts& parts) {
  ModelBuilder b;
  b.square(b.object({0.5f, 0.5f, 0.5f, 0.3f}), -3.5, 0.0, -3.0, 0.2);  // one translucent triangle pair
  if (parts.behind) square(b, b.object(kGreen, BlendMode::Over, false), -0.6, 0.0, -0.5, 0.1, false);
  if (parts.backdrop) square(b, b.object(kBlue, BlendMode::Over, false), 1.0, 0.0, 2.0, 1.5, true);
  if (parts.facing) square(b, b.object(kRed, BlendMode::Over, false), 1.8, 0.0, 1.0, 0.3, true);
  if (parts.between) square(b, b.object(kMagenta, BlendMode::Over, false), -0.41, 0.0, 0.25, 0.15, false);
  return b.build();
}

RenderSettings mirror_settings(bool cull = false) {
  RenderSettings s = test::small_settings(kSize);
  s.mirrors = {wall()};
  s.cull_back_faces = cull;
  return s;
}

// The model has no tree: its few translucent triangles are drawn in submission order.
Image draw(const BspModel& model, const Camera& camera, const RenderSettings& settings, const Steps& steps) {
  static Renderer renderer;
  const std::vector<uint32_t> order = test::iota_order(model.translucent_triangles);
  return renderer.draw_sorted_mirrored(model, camera, order, {order}, settings, steps).image;
}

std::size_t count(const Image& image, glm::u8vec3 colour) {
  std::size_t n = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const uint8_t* p = image.pixel(x, y);
      n += p[0] == colour.r && p[1] == colour.g && p[2] == colour.b;
    }
  return n;
}

void expect_matches_ray_cast(const BspModel& model, const Camera& camera, const RenderSettings& s) {
  const ImageMetrics m = compare_images(draw(model, camera, s, Steps{}), ray_cast(model, camera, s).image);
  EXPECT_LE(m.frac_gt2, 0.001) << "max " << m.max_abs;
}

TEST(Mirror, AnObjectBehindTheMirrorIsNeverReflected) {
  const BspModel model = pitfall_model({true, true, false, false});
  const RenderSettings s = mirror_settings();
  expect_matches_ray_cast(model, oblique_camera(), s);
  EXPECT_EQ(count(draw(model, oblique_camera(), s, Steps{}), {0, 255, 0}), 0u);
  Steps no_clip;
  no_clip.clip_plane = false;  // the green square's reflection comes to the front and is seen
  EXPECT_GT(count(draw(model, oblique_camera(), s, no_clip), {0, 255, 0}), 10u);
}

TEST(Mirror, NoReflectedGeometryIsNearerThanTheMirror) {
  const BspModel model = pitfall_model({true, false, false, true});
  const RenderSettings s = mirror_settings();
  expect_matches_ray_cast(model, oblique_camera(), s);
  const std::size_t magenta = count(ray_cast(model, oblique_camera(), s).image, {255, 0, 255});
  ASSERT_GT(magenta, 20u);
  EXPECT_EQ(count(draw(model, oblique_camera(), s, Steps{}), {255, 0, 255}), magenta);
  Steps no_clip;
  no_clip.clip_plane = false;  // the unclipped reflection of the green square hides part of the magenta one
  EXPECT_LT(count(draw(model, oblique_camera(), s, no_clip), {255, 0, 255}) + 5, magenta);
}

TEST(Mirror, NothingIsReflectedWhenTheEyeIsBehindTheMirror) {
  const BspModel model = pitfall_model({true, true, false, false});
  const RenderSettings s = mirror_settings();
  const Camera behind = oblique_camera(-3.0);
  RenderSettings no_mirror = s;
  no_mirror.mirrors.clear();
  static Renderer renderer;
  const Image plain =
      renderer.draw_sorted(model, behind, test::iota_order(model.translucent_triangles), no_mirror).image;
  EXPECT_EQ(compare_images(draw(model, behind, s, Steps{}), plain).max_abs, 0);
  EXPECT_EQ(
      compare_images(ray_cast(model, behind, s).image, ray_cast(model, behind, no_mirror).image).max_abs, 0);
  Steps no_check;
  no_check.eye_side_check = false;  // the reflection pass runs and changes the picture
  EXPECT_GT(compare_images(draw(model, behind, s, no_check), plain).frac_gt8, 0.005);
}

TEST(Mirror, AReflectionNeverAppearsOutsideTheMirrorsOutline) {
  const BspModel model = pitfall_model({false, true, true, false});
  const RenderSettings s = mirror_settings();
  expect_matches_ray_cast(model, oblique_camera(), s);
  // The outline: the mirror polygon alone, white, ray cast.
  ModelBuilder outline_builder;
  outline_builder.quad(outline_builder.object({1, 1, 1, 1}, BlendMode::Over, false), {-1, -1, 0}, {1, -1, 0},
                       {1, 1, 0}, {-1, 1, 0});
  const Image outline =
      ray_cast(outline_builder.build(), oblique_camera(), test::small_settings(kSize)).image;
  RenderSettings no_mirror = s;
  no_mirror.mirrors.clear();
  const Image plain = ray_cast(model, oblique_camera(), no_mirror).image;
  auto changed_outside = [&](const Image& image) {
    std::size_t n = 0;
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x)
        if (outline.pixel(x, y)[0] == 0)
          for (int k = 0; k < 3; ++k)
            if (std::abs(int(image.pixel(x, y)[k]) - int(plain.pixel(x, y)[k])) > 2) {
              ++n;
              break;
            }
    return n;
  };
  EXPECT_LE(changed_outside(draw(model, oblique_camera(), s, Steps{})), 4u);
  Steps no_stencil;
  no_stencil.stencil = false;  // the reflected squares are drawn wherever they project
  EXPECT_GT(changed_outside(draw(model, oblique_camera(), s, no_stencil)), 50u);
}

TEST(Mirror, CullingIsRightAfterTheFrontFaceFlip) {
  const BspModel model = pitfall_model({false, false, true, false});
  const RenderSettings s = mirror_settings(true);
  expect_matches_ray_cast(model, oblique_camera(), s);
  // The red square faces the mirror: culled from the eye, seen in the reflection.
  EXPECT_GT(count(draw(model, oblique_camera(), s, Steps{}), {255, 0, 0}), 20u);
  Steps no_flip;
  no_flip.flip_front_face = false;  // the reflection reverses the winding: its front face is culled
  EXPECT_EQ(count(draw(model, oblique_camera(), s, no_flip), {255, 0, 0}), 0u);
}

TEST(Mirror, ObjectsBehindTheMirrorAreHiddenByItsDepthInFrontOfAReflection) {
  const BspModel model = pitfall_model({true, true, false, false});
  const RenderSettings s = mirror_settings();
  expect_matches_ray_cast(model, oblique_camera(), s);
  const Image image = draw(model, oblique_camera(), s, Steps{});
  EXPECT_GT(count(image, {0, 0, 255}), 50u);  // the reflected backdrop, behind the green square's sight line
  EXPECT_EQ(count(image, {0, 255, 0}), 0u);
  Steps no_depth;
  no_depth.mirror_depth = false;  // the green square is nearer than the reflected backdrop: it shows
  EXPECT_GT(count(draw(model, oblique_camera(), s, no_depth), {0, 255, 0}), 10u);
}

// The pinwheel over a mirror in z = -1, seen obliquely: the mirrored eye sees it from below, where its
// cyclic overlaps run the other way.
struct PinwheelCase {
  Scene scene;
  BspModel bsp;
  Camera camera;
  RenderSettings settings;
};
const PinwheelCase& pinwheel_case() {
  static const PinwheelCase c = [] {
    PinwheelCase p;
    p.scene = generate_scene("pinwheel", R"({"tilt": 0.3})");
    BuildOptions options;
    options.exact_vertices = false;
    p.bsp = build_bsp(p.scene, options).model;
    p.camera.eye = {-2.5, 0.4, 3.0};
    p.camera.target = {0.6, 0.0, -1.0};
    p.settings = test::small_settings(kSize);
    p.settings.mirrors = {
        make_mirror("floor", {{-3, -3, -1}, {3, -3, -1}, {3, 3, -1}, {-3, 3, -1}}, glm::vec4(0.0f))};
    return p;
  }();
  return c;
}

TEST(Mirror, TranslucentReflectionsNeedTheMirroredEyesOrder) {
  const PinwheelCase& c = pinwheel_case();
  Renderer renderer;
  std::vector<uint32_t> real, mirrored;
  back_to_front_triangles(c.bsp, view_of(c.camera), OrderMethod::Bsp, real);
  back_to_front_triangles(c.bsp, view_of(mirrored_camera(c.camera, c.settings.mirrors[0])), OrderMethod::Bsp,
                          mirrored);
  ASSERT_NE(real, mirrored);
  const Image reference = ray_cast(c.bsp, c.camera, c.settings).image;
  const ImageMetrics right = compare_images(
      renderer.draw_sorted_mirrored(c.bsp, c.camera, real, {mirrored}, c.settings).image, reference);
  EXPECT_LE(right.frac_gt2, 0.001) << "max " << right.max_abs;
  const ImageMetrics wrong = compare_images(
      renderer.draw_sorted_mirrored(c.bsp, c.camera, real, {real}, c.settings).image, reference);
  EXPECT_GT(wrong.max_abs, 32);
  // render_method draws the bsp method with the mirrored eye's order.
  EXPECT_LE(
      compare_images(render_method(renderer, "bsp", flat_model(c.scene), &c.bsp, c.camera, c.settings).image,
                     reference)
          .frac_gt2,
      0.001);
}

TEST(Mirror, MethodsThatDoNotDrawMirrorsSaySo) {
  const PinwheelCase& c = pinwheel_case();
  Renderer renderer;
  EXPECT_THROW(renderer.peel_back_to_front(c.bsp, c.camera, c.settings), std::invalid_argument);
  EXPECT_THROW(renderer.draw_sorted(c.bsp, c.camera, {}, c.settings), std::invalid_argument);
  try {
    render_method(renderer, "peel-dual", flat_model(c.scene), &c.bsp, c.camera, c.settings);
    ADD_FAILURE() << "peel-dual drew mirrors";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("method peel-dual does not draw mirrors"), std::string::npos)
        << e.what();
  }
}

TEST(Mirror, TheMirrorSceneMatchesTheRayCastFromEveryCamera) {
  const Scene scene = load_scene(test::data_path("scenes/mirror.json"));
  ASSERT_EQ(scene.mirrors.size(), 1u);
  ASSERT_EQ(scene.cameras.size(), 3u);
  BuildOptions options;
  options.exact_vertices = false;
  const BspModel bsp = build_bsp(scene, options).model;
  const BspModel original = flat_model(scene);
  RenderSettings s = test::small_settings(kSize);
  s.mirrors = scene.mirrors;
  Renderer renderer;
  for (const Camera& camera : scene.cameras) {
    const Image reference = ray_cast(original, camera, s).image;
    const ImageMetrics m =
        compare_images(render_method(renderer, "bsp", original, &bsp, camera, s).image, reference);
    EXPECT_LE(m.frac_gt2, 0.001) << camera.name << " max " << m.max_abs;
  }
}

// Culling per object (glTF doubleSided false): only the objects marked lose their back faces, in the
// raster path and in the ray cast alike; without the marks both squares are drawn.
TEST(Culling, OnlyTheObjectsMarkedLoseTheirBackFaces) {
  ModelBuilder b;
  b.square(b.object({0.5f, 0.5f, 0.5f, 0.3f}), -3.5, 0.0, -3.0, 0.2);  // one translucent triangle pair
  square(b, b.object(kRed, BlendMode::Over, false), -0.5, 0.0, 0.0, 0.3, true);  // back to the eye
  square(b, b.object(kBlue, BlendMode::Over, false), 0.5, 0.0, 0.0, 0.3, true);  // back to the eye
  const BspModel model = b.build();
  Camera camera;
  camera.eye = {0.0, 0.0, 3.0};
  camera.target = {0.0, 0.0, 0.0};
  RenderSettings s = test::small_settings(kSize);
  static Renderer renderer;
  const std::vector<uint32_t> order = test::iota_order(model.translucent_triangles);
  const Image both = renderer.draw_sorted(model, camera, order, s).image;
  EXPECT_GT(count(both, {255, 0, 0}), 100u);
  EXPECT_GT(count(both, {0, 0, 255}), 100u);
  s.cull_back_objects = {0, 1, 0};
  const Image culled = renderer.draw_sorted(model, camera, order, s).image;
  EXPECT_EQ(count(culled, {255, 0, 0}), 0u);
  EXPECT_EQ(count(culled, {0, 0, 255}), count(both, {0, 0, 255}));
  const Image reference = ray_cast(model, camera, s).image;
  EXPECT_EQ(count(reference, {255, 0, 0}), 0u);
  EXPECT_LE(compare_images(culled, reference).frac_gt2, 0.001);
}

}  // namespace
}  // namespace lucent
