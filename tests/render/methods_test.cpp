// The methods against the exact CPU reference (ray_cast): the ray cast equals a hand-computed composite
// on a stack in every blend mode and counts a surface once on the edges its triangles share; peel and
// peel-dual match it on the generated scenes (peel-dual in about half the passes), and with abuffer on
// the data meshes; abuffer reports overflow when its pool is too small and the error shows; wboit is
// approximate (it fails the comparison on pinwheel and nested shells) and depends on the scene's scale.
#include <gtest/gtest.h>

#include <cmath>

#include "lucent/build.hpp"
#include "lucent/render.hpp"
#include "support/data.hpp"
#include "test_models.hpp"

namespace lucent {
namespace {

using test::ModelBuilder;

constexpr int kSize = 96;

Camera first_camera(const Scene& scene) {
  return scene.cameras.empty() ? default_cameras(scene.bounds()).front() : scene.cameras.front();
}

// Three squares at z = 0, 0.5, 1 (far to near) over an opaque square at z = -0.5, all covering the
// centre pixel.
BspModel stack_model(BlendMode mode, double scale = 1.0) {
  ModelBuilder b;
  const glm::vec4 colours[3] = {{1.0f, 0.2f, 0.1f, 0.5f}, {0.1f, 0.9f, 0.3f, 0.4f}, {0.2f, 0.3f, 1.0f, 0.7f}};
  for (int k = 0; k < 3; ++k) b.square(b.object(colours[k], mode), 0.0, 0.0, scale * 0.5 * k, scale * 1.0);
  b.square(b.object({0.6f, 0.6f, 0.2f, 1.0f}, BlendMode::Over, false), 0.0, 0.0, -0.5 * scale, 2.0 * scale);
  return b.build();
}

TEST(RayCast, EqualsAHandComputedCompositeInEveryBlendMode) {
  const glm::dvec4 colours[3] = {{1.0, 0.2, 0.1, 0.5}, {0.1, 0.9, 0.3, 0.4}, {0.2, 0.3, 1.0, 0.7}};
  for (BlendMode mode :
       {BlendMode::Over, BlendMode::Premultiplied, BlendMode::Transmit, BlendMode::Additive}) {
    const BspModel model = stack_model(mode);
    const RenderSettings s = test::small_settings(64);
    const Image image = ray_cast(model, test::front_camera(), s).image;
    // The centre ray looks straight down the axis: |n.v| = 1.
    glm::dvec3 dst(0.6, 0.6, 0.2);
    for (const glm::dvec4& c : colours) {
      if (mode == BlendMode::Over || mode == BlendMode::Premultiplied)
        dst = c.a * glm::dvec3(c) + (1 - c.a) * dst;
      if (mode == BlendMode::Transmit) dst = glm::dvec3(c) + c.a * dst;
      if (mode == BlendMode::Additive) dst = c.a * glm::dvec3(c) + dst;
      dst = glm::min(dst, 1.0);  // the RGBA8 target clamps every step
    }
    const uint8_t* p = image.pixel(32, 32);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(p[k], dst[k] * 255.0, 1.0) << blend_name(mode) << " channel " << k;
    EXPECT_EQ(p[3], 255);
    // The GL reference agrees within 1 wherever it covers (it rounds after every layer).
    Renderer renderer;
    const ImageMetrics m =
        compare_images(renderer.peel_back_to_front(model, test::front_camera(), s).image, image);
    EXPECT_LE(m.max_abs, 2) << blend_name(mode);
    // And the comparison can fail: a wrong order is far off.
    const Image wrong =
        renderer.draw_sorted(model, test::front_camera(), test::reversed(test::iota_order(6)), s).image;
    if (mode != BlendMode::Additive) {
      EXPECT_GT(compare_images(wrong, image).max_abs, 8) << blend_name(mode);
    }
  }
}

TEST(RayCast, SupersamplingAveragesEdges) {
  const BspModel model = stack_model(BlendMode::Over);
  const RenderSettings s = test::small_settings(32);
  const Image one = ray_cast(model, test::front_camera(), s, 1).image;
  const Image four = ray_cast(model, test::front_camera(), s, 4).image;
  const ImageMetrics m = compare_images(one, four);
  EXPECT_GT(m.max_abs, 8);      // edge pixels are blends of inside and outside
  EXPECT_LT(m.frac_gt2, 0.25);  // the interior is the same
  EXPECT_THROW(ray_cast(model, test::front_camera(), s, 17), std::invalid_argument);
}

// A fan of translucent triangles around the centre pixel of a 63 x 63 image, its spokes along lattice
// directions (p, q) at exactly representable lengths: each spoke, an edge two triangles share, passes
// through the pixel centres (31.5 + n p, 31.5 + n q) in exact arithmetic, and its projected ends are
// rounded, so those samples lie within rounding of the edge (where the rounded edge functions of the
// two triangles can both be positive, or both negative, for about 1% of such samples).
TEST(RayCast, CountsEachSurfaceOnceOnSharedEdges) {
  constexpr int kFan = 63;
  const glm::ivec2 spokes[] = {{1, 0},   {3, 1},   {2, 1},  {1, 1},  {1, 2},  {1, 3},   {0, 1},   {-1, 3},
                               {-1, 2},  {-1, 1},  {-2, 1}, {-3, 1}, {-1, 0}, {-3, -1}, {-2, -1}, {-1, -1},
                               {-1, -2}, {-1, -3}, {0, -1}, {1, -3}, {1, -2}, {1, -1},  {2, -1},  {3, -1}};
  const glm::vec4 colour(0.9f, 0.5f, 0.2f, 0.5f);
  ModelBuilder b;
  const uint32_t fan = b.object(colour);
  const std::size_t n = std::size(spokes);
  // Each spoke ends on the square |x|, |y| = 3 (past the image's edges), at a multiple of 1/8 of a unit:
  // exact in float, so the ends are exactly on the lattice lines before the projection.
  auto end = [&](std::size_t i) {
    const glm::ivec2 d = spokes[i % n];
    const double eighths = 24.0 / std::max(std::abs(d.x), std::abs(d.y));
    return glm::dvec3(0.125 * eighths * d.x, 0.125 * eighths * d.y, 0.0);
  };
  for (std::size_t i = 0; i < n; ++i) b.triangle(fan, {glm::dvec3(0.0)}, {end(i)}, {end(i + 1)});
  const BspModel model = b.build();
  const Image image = ray_cast(model, test::front_camera(), test::small_settings(kFan)).image;
  // Every sample on a spoke shows the fan once over the black background.
  const glm::dvec3 once = double(colour.a) * glm::dvec3(colour);
  const glm::dvec3 twice = double(colour.a) * glm::dvec3(colour) + (1.0 - colour.a) * once;
  std::size_t samples = 0, wrong = 0;
  for (const glm::ivec2& d : spokes)
    for (int k = 1;; ++k) {
      const int x = kFan / 2 + k * d.x, y = kFan / 2 + k * d.y;
      if (x < 0 || y < 0 || x >= kFan || y >= kFan) break;
      const uint8_t* p = image.pixel(x, kFan - 1 - y);
      ++samples;
      for (int c = 0; c < 3; ++c)
        if (std::abs(p[c] - once[c] * 255.0) > 1.0) {
          ++wrong;
          break;
        }
    }
  EXPECT_GT(samples, 300u);
  EXPECT_EQ(wrong, 0u);
  // A sample counted twice, or not at all, would be far off.
  EXPECT_GT(std::abs(twice.r - once.r) * 255.0, 8.0);
  EXPECT_GT(once.r * 255.0, 8.0);
}

struct Case {
  Scene scene;
  BspModel original;
  Camera camera;
  Image reference;
};

const Case& scene_case(const std::string& name) {
  static std::map<std::string, Case> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  Case c;
  c.scene = generate_scene(name);
  c.original = flat_model(c.scene);
  c.camera = first_camera(c.scene);
  c.reference = ray_cast(c.original, c.camera, test::small_settings(kSize)).image;
  return cache.emplace(name, std::move(c)).first->second;
}

const char* const kScenes[] = {"pinwheel", "crossing", "nested-shells", "soup", "stack"};

TEST(Methods, PeelAndDualPeelMatchTheRayCastDualInAboutHalfThePasses) {
  Renderer renderer;
  for (const char* name : kScenes) {
    const Case& c = scene_case(name);
    const RenderSettings s = test::small_settings(kSize);
    const RenderResult peel = renderer.peel_back_to_front(c.original, c.camera, s);
    const RenderResult dual = renderer.peel_dual(c.original, c.camera, s);
    EXPECT_LE(compare_images(peel.image, c.reference).frac_gt2, 0.001) << name;
    EXPECT_LE(compare_images(dual.image, c.reference).frac_gt2, 0.001) << name;
    EXPECT_LE(compare_images(dual.image, peel.image).frac_gt2, 0.001) << name;
    // peel: L + 1 passes; dual: 1 + ceil(L / 2) + 1.
    const int layers = peel.stats.passes - 1;
    EXPECT_EQ(dual.stats.passes, 2 + (layers + 1) / 2) << name;
  }
  // Stopped early, dual peeling misses layers and the comparison shows it.
  const Case& c = scene_case("stack");
  const Image cut = renderer.peel_dual(c.original, c.camera, test::small_settings(kSize), 2).image;
  EXPECT_GT(compare_images(cut, c.reference).frac_gt2, 0.05);
}

TEST(Methods, ABufferReportsOverflowAndTheErrorShows) {
  Renderer renderer;
  const Case& c = scene_case("stack");
  const RenderSettings s = test::small_settings(kSize);
  const RenderResult sized = renderer.abuffer(c.original, c.camera, s);
  EXPECT_EQ(sized.stats.overflow, 0u);
  EXPECT_GT(sized.stats.fragments, std::size_t(kSize * kSize));
  EXPECT_EQ(sized.stats.passes, 2);
  const RenderResult small = renderer.abuffer(c.original, c.camera, s, 0.5);
  EXPECT_EQ(small.stats.passes, 1);
  EXPECT_EQ(small.stats.fragments, std::size_t(kSize * kSize / 2));
  EXPECT_EQ(small.stats.fragments + small.stats.overflow, sized.stats.fragments);
  EXPECT_GT(compare_images(small.image, c.reference).frac_gt2, 0.05);
  EXPECT_GT(compare_images(small.image, sized.image).frac_gt2, 0.05);
}

// Every generated scene (at kSize) and every mesh of data/meshes coloured by face (at 256 x 256: the
// pixels where a rasterised edge and the ray disagree are a share of about 0.1 / size of the image here):
// the ray cast, abuffer, peel and peel-dual agree to 0.1% of pixels off by more than 2.
TEST(Methods, ABufferPeelAndDualPeelMatchTheRayCastOnScenesAndMeshes) {
  Renderer renderer;
  auto check = [&](const std::string& name, const BspModel& model, const Camera& camera,
                   const RenderSettings& s, const Image& reference) {
    const RenderResult abuffer = renderer.abuffer(model, camera, s);
    EXPECT_EQ(abuffer.stats.overflow, 0u) << name;
    EXPECT_LE(compare_images(abuffer.image, reference).frac_gt2, 0.001) << name;
    EXPECT_LE(compare_images(renderer.peel_back_to_front(model, camera, s).image, reference).frac_gt2, 0.001)
        << name;
    EXPECT_LE(compare_images(renderer.peel_dual(model, camera, s).image, reference).frac_gt2, 0.001) << name;
  };
  for (const char* name : kScenes) {
    const Case& c = scene_case(name);
    check(name, c.original, c.camera, test::small_settings(kSize), c.reference);
  }
  for (const char* mesh : {"bones.off", "elephant.off", "mask_cone.off", "pig.off", "spot.obj",
                           "teapot_npm.off", "tetra_intersected_by_triangle.off"}) {
    LoadOptions options;
    options.color_by = ColorBy::Face;
    const Scene scene = load_scene(test::mesh_path(mesh), options);
    const BspModel model = flat_model(scene);
    const Camera camera = first_camera(scene);
    const RenderSettings s = test::small_settings(256);
    const Image reference = ray_cast(model, camera, s).image;
    check(mesh, model, camera, s, reference);
    // The comparison can fail: with a pool of a tenth of a node per pixel (a third of what
    // the mesh needs), abuffer reports the fragments it
    // dropped, and they show.
    if (std::string(mesh) == "spot.obj") {
      const RenderResult small = renderer.abuffer(model, camera, s, 0.1);
      EXPECT_GT(small.stats.overflow, 0u);
      EXPECT_GT(compare_images(small.image, reference).frac_gt2, 0.01);
    }
  }
}

TEST(Methods, WeightedBlendedIsApproximateOnCyclicScenes) {
  Renderer renderer;
  for (const char* name : {"pinwheel", "nested-shells"}) {
    const Case& c = scene_case(name);
    const Image wboit = renderer.weighted_blended(c.original, c.camera, test::small_settings(kSize)).image;
    EXPECT_GT(compare_images(wboit, c.reference).frac_gt2, 0.01) << name;
  }
}

TEST(Methods, WeightedBlendedDependsOnTheScenesScale) {
  Renderer renderer;
  const RenderSettings s = test::small_settings(64);
  const BspModel unit = stack_model(BlendMode::Over), large = stack_model(BlendMode::Over, 100.0);
  const Camera near_camera = test::front_camera(5.0), far_camera = test::front_camera(500.0);
  // The exact methods draw the same picture at both scales.
  EXPECT_LE(
      compare_images(ray_cast(unit, near_camera, s).image, ray_cast(large, far_camera, s).image).max_abs, 1);
  const Image a = renderer.weighted_blended(unit, near_camera, s).image;
  const Image b = renderer.weighted_blended(large, far_camera, s).image;
  EXPECT_GT(compare_images(a, b).max_abs, 8);
}

TEST(Methods, EveryMethodRunsByName) {
  Renderer renderer;
  const Case& c = scene_case("crossing");
  for (const std::string& name : method_names()) {
    if (method_needs_bsp(name)) continue;
    const MethodResult r =
        render_method(renderer, name, c.original, nullptr, c.camera, test::small_settings(kSize));
    EXPECT_EQ(r.image.width, kSize) << name;
    EXPECT_GE(r.stats.passes, 1) << name;
  }
  EXPECT_THROW(check_method_name("abuffer:0"), std::invalid_argument);
  EXPECT_THROW(check_method_name("raycast:17"), std::invalid_argument);
  EXPECT_NO_THROW(check_method_name("abuffer:1.5"));
}

}  // namespace
}  // namespace lucent
