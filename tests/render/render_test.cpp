// Renderer tests on hand-made models: context, coverage, closed-form blending, metrics, PNG, depth
// peeling (passes, exactness, its known coplanar limit), front-to-back convergence, the additive and
// alpha = 1 controls, alpha textures, far-from-origin scenes. Small images keep CI fast.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "test_models.hpp"

namespace lucent {
namespace {

using test::ModelBuilder;

const glm::u8vec4 kLayerColors[] = {{255, 40, 40, 255},  {40, 255, 40, 255},  {40, 40, 255, 255},
                                    {255, 255, 40, 255}, {40, 255, 255, 255}, {255, 40, 255, 255},
                                    {200, 120, 40, 255}, {120, 40, 200, 255}};

// N parallel squares, farthest first (so iota is back to front), each offset a little so that every
// pixel count from 1 to N occurs.
BspModel stack(int n, float alpha = 0.5f, BlendMode blend = BlendMode::Over,
               glm::dvec3 origin = glm::dvec3(0.0), float brightness = 1.0f) {
  ModelBuilder b(origin);
  const uint32_t o = b.object({brightness, brightness, brightness, alpha}, blend);
  for (int k = 0; k < n; ++k)
    b.square(o, origin.x + 0.08 * k, origin.y + 0.05 * k, origin.z - 1.0 + 0.3 * k, 0.9, kLayerColors[k % 8]);
  return b.build();
}

Camera offset_camera(const Camera& c, glm::dvec3 offset) {
  Camera out = c;
  out.eye += offset;
  out.target += offset;
  return out;
}

int pixel_diff(const Image& a, const Image& b, int x, int y) {
  int d = 0;
  for (int c = 0; c < 4; ++c) d = std::max(d, std::abs(int(a.pixel(x, y)[c]) - int(b.pixel(x, y)[c])));
  return d;
}

TEST(Renderer, ContextIsCoreProfileAndClearReadsBack) {
  Renderer r;
  EXPECT_NE(r.gl_version().find("4.5"), std::string::npos) << r.gl_version();
  EXPECT_NE(r.gl_version().find("Core"), std::string::npos) << r.gl_version();
  BspModel empty = ModelBuilder().build();
  empty.bounds_min[0] = empty.bounds_min[1] = empty.bounds_min[2] = -1;
  empty.bounds_max[0] = empty.bounds_max[1] = empty.bounds_max[2] = 1;
  RenderSettings s = test::small_settings(32);
  const float bg[4] = {51 / 255.0f, 102 / 255.0f, 204 / 255.0f, 1.0f};
  std::copy(bg, bg + 4, s.background);
  const Image image = r.draw_sorted(empty, test::front_camera(), {}, s).image;
  ASSERT_EQ(image.width, 32);
  ASSERT_EQ(image.height, 32);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const uint8_t* p = image.pixel(x, y);
      ASSERT_EQ(p[0], 51);
      ASSERT_EQ(p[1], 102);
      ASSERT_EQ(p[2], 204);
      ASSERT_EQ(p[3], 255);
    }
}

TEST(Renderer, OpaqueTriangleCoversTheExpectedPixels) {
  // An opaque triangle, and a translucent copy whose coverage the CPU rasteriser counts: the GL
  // pixels must be exactly the CPU's pixel-centre coverage.
  for (bool ortho : {false, true}) {
    ModelBuilder opaque_b, translucent_b;
    const uint32_t o = opaque_b.object({1, 1, 1, 1}, BlendMode::Over, false);
    const uint32_t t = translucent_b.object({1, 1, 1, 1}, BlendMode::Over, true);
    const ModelBuilder::Corner a{{-0.83, -0.61, 0.0}}, b{{0.77, -0.4, 0.1}}, c{{-0.1, 0.93, -0.2}};
    opaque_b.triangle(o, a, b, c, {200, 100, 50, 255});
    translucent_b.triangle(t, a, b, c);
    const BspModel opaque = opaque_b.build(), translucent = translucent_b.build();
    const Camera cam = test::front_camera(4.0, ortho);
    const RenderSettings s = test::small_settings(64);
    Renderer r;
    const Image image = r.draw_sorted(opaque, cam, {}, s).image;
    std::vector<uint32_t> coverage;
    EXPECT_EQ(depth_complexity(translucent, cam, s, &coverage), 1);
    int covered = 0, mismatched = 0;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        const uint8_t* p = image.pixel(x, y);
        const bool drawn = p[0] != 0;
        if (drawn) {
          covered += 1;
          EXPECT_EQ(p[0], 200);
          EXPECT_EQ(p[1], 100);
          EXPECT_EQ(p[2], 50);
        }
        mismatched += drawn != (coverage[std::size_t(y) * 64 + std::size_t(x)] == 1);
      }
    EXPECT_GT(covered, 300);
    EXPECT_EQ(mismatched, 0) << "orthographic " << ortho;
  }
}

TEST(Renderer, TwoQuadsBlendToTheClosedFormColour) {
  // Far red, near green, alpha 1/2 each, black background; orthographic so |n.v| = 1.
  const Camera cam = test::front_camera(4.0, true);
  struct Case {
    BlendMode mode;
    float expected[3];
  };
  const Case cases[] = {
      {BlendMode::Over, {0.25f, 0.5f, 0.0f}},           // g/2 + (r/2)/2
      {BlendMode::Premultiplied, {0.25f, 0.5f, 0.0f}},  // the same in premultiplied form
      {BlendMode::Transmit, {0.5f, 1.0f, 0.0f}},        // g + 1/2 * (r + 1/2 * 0)
      {BlendMode::Additive, {0.5f, 0.5f, 0.0f}},        // r/2 + g/2
  };
  Renderer r;
  for (const Case& c : cases) {
    ModelBuilder b;
    const uint32_t o = b.object({1, 1, 1, 0.5f}, c.mode);
    b.square(o, 0, 0, -0.5, 0.8, {255, 0, 0, 255});
    b.square(o, 0, 0, 0.5, 0.8, {0, 255, 0, 255});
    const BspModel m = b.build();
    const Image image = r.draw_sorted(m, cam, test::iota_order(4), test::small_settings(32)).image;
    const uint8_t* p = image.pixel(16, 16);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(p[k], 255.0 * c.expected[k], 1.0) << blend_name(c.mode) << " channel " << k;
    EXPECT_EQ(p[3], 255) << blend_name(c.mode);
    const uint8_t* corner = image.pixel(0, 0);
    EXPECT_EQ(corner[0] + corner[1] + corner[2], 0);
  }
}

TEST(Renderer, TransmitScalesTheBackgroundByCosine) {
  // One tilted transmit quad over a white-ish opaque wall: colour = a + alpha*|n.v|*wall. Orthographic
  // view along -Z and a quad normal at 60 degrees give |n.v| = 1/2 everywhere.
  ModelBuilder b;
  const uint32_t glass = b.object({1, 1, 1, 0.8f}, BlendMode::Transmit);
  const uint32_t wall = b.object({1, 1, 1, 1}, BlendMode::Over, false);
  const double s = std::sqrt(3.0) / 2;  // the quad's normal is (sin 60, 0, cos 60)
  b.quad(glass, {-0.5 * 0.5, -0.8, 0.5 * s}, {0.5 * 0.5, -0.8, -0.5 * s}, {0.5 * 0.5, 0.8, -0.5 * s},
         {-0.5 * 0.5, 0.8, 0.5 * s}, {0, 51, 0, 255});
  b.square(wall, 0, 0, -1.5, 1.0, {200, 200, 200, 255});
  const BspModel m = b.build();
  Renderer r;
  const Image image =
      r.draw_sorted(m, test::front_camera(4.0, true), test::iota_order(2), test::small_settings(32)).image;
  const uint8_t* p = image.pixel(16, 16);
  EXPECT_NEAR(p[0], 200 * 0.8 * 0.5, 1.0);
  EXPECT_NEAR(p[1], 51 + 200 * 0.8 * 0.5, 1.0);
  EXPECT_NEAR(p[2], 200 * 0.8 * 0.5, 1.0);
}

TEST(Renderer, LitShadingFollowsLambert) {
  ModelBuilder b;
  const uint32_t o = b.object({1, 1, 1, 1}, BlendMode::Over, false);
  b.square(o, 0, 0, 0, 1.0, {200, 200, 200, 255});
  const BspModel m = b.build();
  Renderer r;
  RenderSettings s = test::small_settings(16);
  s.shading = Shading::Lit;
  s.ambient = 0.2f;
  s.light_direction[0] = 0.0f;
  s.light_direction[1] = float(std::sqrt(3.0) / 2);
  s.light_direction[2] = 0.5f;  // 60 degrees from the normal: |n.l| = 1/2
  const Image image = r.draw_sorted(m, test::front_camera(3.0), {}, s).image;
  EXPECT_NEAR(image.pixel(8, 8)[0], 200 * (0.2 + 0.8 * 0.5), 1.0);
}

TEST(ImageMetrics, IdenticalImagesAreZeroWithInfinitePsnr) {
  Image a(10, 10);
  for (std::size_t i = 0; i < a.rgba.size(); ++i) a.rgba[i] = uint8_t(i * 7);
  const ImageMetrics m = compare_images(a, a);
  EXPECT_EQ(m.max_abs, 0);
  EXPECT_EQ(m.rmse, 0.0);
  EXPECT_TRUE(std::isinf(m.psnr) && m.psnr > 0);
  EXPECT_EQ(m.frac_gt1, 0.0);
  EXPECT_EQ(m.frac_gt8, 0.0);
  const Image heat = diff_heat_map(a, a);
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 10; ++x)
      EXPECT_EQ(heat.pixel(x, y)[0] + heat.pixel(x, y)[1] + heat.pixel(x, y)[2], 0);
}

TEST(ImageMetrics, OnePixelOffGivesExactFractions) {
  Image a(10, 10), b(10, 10);
  b.pixel(3, 4)[1] = 3;   // off by 3 in one channel: > 1, > 2, not > 8
  b.pixel(7, 1)[2] = 20;  // off by 20: > 8
  const ImageMetrics m = compare_images(a, b);
  EXPECT_EQ(m.max_abs, 20);
  EXPECT_DOUBLE_EQ(m.frac_gt1, 0.02);
  EXPECT_DOUBLE_EQ(m.frac_gt2, 0.02);
  EXPECT_DOUBLE_EQ(m.frac_gt8, 0.01);
  EXPECT_DOUBLE_EQ(m.rmse, std::sqrt((9.0 + 400.0) / 400.0));
  EXPECT_DOUBLE_EQ(m.psnr, 20.0 * std::log10(255.0 / m.rmse));
  const Image heat = diff_heat_map(a, b);
  EXPECT_GT(heat.pixel(3, 4)[1], 0);
  EXPECT_EQ(heat.pixel(0, 0)[0] + heat.pixel(0, 0)[1] + heat.pixel(0, 0)[2], 0);
  EXPECT_THROW(compare_images(a, Image(10, 9)), std::invalid_argument);
}

TEST(Png, RoundTripsAndWritesAtomically) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "lucent_render_png_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  Image a(7, 5);
  for (std::size_t i = 0; i < a.rgba.size(); ++i) a.rgba[i] = uint8_t(i * 37 + 11);
  const std::string path = (dir / "a.png").string();
  write_png(path, a);
  const Image b = read_png(path);
  EXPECT_EQ(b.width, 7);
  EXPECT_EQ(b.height, 5);
  EXPECT_EQ(b.rgba, a.rgba);
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += 1, (void)e;
  EXPECT_EQ(files, 1);  // no temporary left behind
  try {
    read_png((dir / "missing.png").string());
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.png"), std::string::npos);
  }
  std::filesystem::remove_all(dir);
}

TEST(ContactSheet, PlacesLabelledCells) {
  Image red(20, 10), blue(30, 12);
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 20; ++x) red.pixel(x, y)[0] = 255, red.pixel(x, y)[3] = 255;
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 30; ++x) blue.pixel(x, y)[2] = 255, blue.pixel(x, y)[3] = 255;
  const Image sheet = contact_sheet({red, blue, red}, {"bsp", "peel-front:4", "x"}, 2);
  // 2 columns of 30 + 3 pads of 4; 2 rows of (12 + label 15) + pad 4.
  EXPECT_EQ(sheet.width, 2 * 30 + 3 * 4);
  EXPECT_EQ(sheet.height, 2 * (12 + 15) + 4);
  EXPECT_EQ(sheet.pixel(4, 15)[0], 255);       // first image's top-left
  EXPECT_EQ(sheet.pixel(4 + 34, 15)[2], 255);  // second image's top-left
  int ink = 0;
  for (int y = 4; y < 11; ++y)
    for (int x = 4; x < 30; ++x) ink += sheet.pixel(x, y)[0] > 200;
  EXPECT_GT(ink, 10);  // the label is drawn
}

TEST(DepthPeel, StackPassesEqualDepthComplexityPlusOneAndMatchSortedDraw) {
  Renderer r;
  const Camera cam = test::front_camera(5.0);
  for (BlendMode mode : {BlendMode::Over, BlendMode::Transmit, BlendMode::Premultiplied}) {
    for (int n = 1; n <= 6; ++n) {
      const BspModel m = stack(n, 0.5f, mode);
      const RenderSettings s = test::small_settings(64);
      EXPECT_EQ(depth_complexity(m, cam, s), n);
      const RenderResult peel = r.peel_back_to_front(m, cam, s);
      EXPECT_EQ(peel.stats.passes, n + 1) << blend_name(mode) << " n=" << n;
      EXPECT_EQ(peel.stats.triangles, std::size_t(2 * n * (n + 1)));
      const RenderResult sorted = r.draw_sorted(m, cam, test::iota_order(2 * n), s);
      const ImageMetrics d = compare_images(peel.image, sorted.image);
      EXPECT_LE(d.max_abs, 1) << blend_name(mode) << " n=" << n;
      // A wrong order shows (n > 1): the test can fail.
      if (n > 1) {
        const ImageMetrics w = compare_images(
            peel.image, r.draw_sorted(m, cam, test::reversed(test::iota_order(2 * n)), s).image);
        EXPECT_GT(w.max_abs, 32) << blend_name(mode) << " n=" << n;
      }
    }
  }
}

TEST(DepthPeel, LayerCapStopsEarly) {
  Renderer r;
  const BspModel m = stack(5);
  const RenderResult capped = r.peel_back_to_front(m, test::front_camera(), test::small_settings(32), 3);
  EXPECT_EQ(capped.stats.passes, 3);
  EXPECT_THROW(r.peel_back_to_front(m, test::front_camera(), test::small_settings(32), 0),
               std::invalid_argument);
}

TEST(DepthPeel, OpaqueGeometryHidesWhatIsBehindIt) {
  // Translucent squares behind and in front of an opaque wall: only the front ones are peeled.
  ModelBuilder b;
  const uint32_t glass = b.object({1, 1, 1, 0.5f});
  const uint32_t wall = b.object({1, 1, 1, 1}, BlendMode::Over, false);
  b.square(glass, 0, 0, -1.0, 0.6, {255, 0, 0, 255});
  b.square(glass, 0, 0, 0.5, 0.6, {0, 0, 255, 255});
  b.square(glass, 0.1, 0, 0.8, 0.6, {0, 255, 0, 255});
  b.square(wall, 0, 0, -0.5, 1.0, {100, 100, 100, 255});
  const BspModel m = b.build();
  Renderer r;
  const Camera cam = test::front_camera();
  const RenderSettings s = test::small_settings(64);
  EXPECT_EQ(depth_complexity(m, cam, s), 2);
  const RenderResult peel = r.peel_back_to_front(m, cam, s);
  EXPECT_EQ(peel.stats.passes, 3);
  const RenderResult sorted = r.draw_sorted(m, cam, test::iota_order(6), s);
  EXPECT_LE(compare_images(peel.image, sorted.image).max_abs, 1);
  const RenderResult front = r.peel_front_to_back(m, cam, s, 8);
  EXPECT_EQ(front.stats.passes, 3);
  EXPECT_LE(compare_images(front.image, sorted.image).max_abs, 2);
}

TEST(DepthPeel, FrontToBackImprovesWithLayers) {
  Renderer r;
  const int n = 6;
  const Camera cam = test::front_camera();
  for (BlendMode mode : {BlendMode::Over, BlendMode::Transmit}) {
    // Transmit adds each layer's full colour; dark layers keep the sum below 1, where the 8-bit
    // framebuffer of the exact draw would clamp at every step and the float front-to-back sum would not.
    const BspModel m = stack(n, 0.5f, mode, glm::dvec3(0.0), mode == BlendMode::Transmit ? 0.3f : 1.0f);
    const RenderSettings s = test::small_settings(64);
    const Image exact = r.peel_back_to_front(m, cam, s).image;
    double previous_rmse = 1e9;
    for (int k = 1; k <= n + 1; ++k) {
      const RenderResult front = r.peel_front_to_back(m, cam, s, k);
      EXPECT_EQ(front.stats.passes, std::min(k, n + 1));
      const ImageMetrics d = compare_images(front.image, exact);
      EXPECT_LT(d.rmse, previous_rmse) << blend_name(mode) << " k=" << k;
      if (k < n) {
        EXPECT_GT(d.max_abs, k == 1 ? 32 : 0) << blend_name(mode) << " k=" << k;
      } else {
        EXPECT_LE(d.max_abs, 2) << blend_name(mode) << " k=" << k;
      }
      previous_rmse = d.rmse + (k >= n ? 1e-9 : 0.0);
    }
  }
}

TEST(Controls, AdditiveIsOrderIndependent) {
  Renderer r;
  const int n = 5;
  // alpha 0.2 makes each contribution a whole number of 8-bit steps (0.2 * 255 = 51), so no order
  // accumulates rounding differently.
  const BspModel m = stack(n, 0.2f, BlendMode::Additive);
  const Camera cam = test::front_camera();
  const RenderSettings s = test::small_settings(64);
  const Image forward = r.draw_sorted(m, cam, test::iota_order(2 * n), s).image;
  std::vector<uint32_t> shuffled = test::iota_order(2 * n);
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(7));
  const Image images[] = {r.draw_sorted(m, cam, test::reversed(test::iota_order(2 * n)), s).image,
                          r.draw_sorted(m, cam, shuffled, s).image, r.peel_back_to_front(m, cam, s).image,
                          r.peel_front_to_back(m, cam, s, n).image};
  for (const Image& im : images) EXPECT_LE(compare_images(forward, im).max_abs, 1);
}

TEST(Controls, OpaqueAlphaEqualsDepthBufferedRenderExactly) {
  // Overlapping, intersecting opaque-alpha quads: sorted draw == peel == depth buffer, bit for bit;
  // a wrong order does not (so this test can fail).
  ModelBuilder b;
  const uint32_t o = b.object({1, 1, 1, 1.0f});
  b.square(o, 0, 0, -0.6, 0.8, {255, 0, 0, 255});
  b.square(o, 0.3, 0.2, -0.2, 0.6, {0, 255, 0, 255});
  b.quad(o, {-0.9, -0.3, -0.9}, {0.9, -0.3, -0.9}, {0.9, 0.3, 0.3}, {-0.9, 0.3, 0.3}, {0, 0, 255, 255});
  const BspModel m = b.build();
  Renderer r;
  const Camera cam = test::front_camera();
  const RenderSettings s = test::small_settings(64);
  const Image depth = r.draw_depth_buffered(m, cam, s).image;
  const Image peel = r.peel_back_to_front(m, cam, s).image;
  EXPECT_EQ(compare_images(depth, peel).max_abs, 0);
  // The tilted quad crosses both squares, so no triangle order is right everywhere; a correct order for
  // the squares alone still differs. Drop the tilted quad to get an exact sorted order.
  ModelBuilder b2;
  const uint32_t o2 = b2.object({1, 1, 1, 1.0f});
  b2.square(o2, 0, 0, -0.6, 0.8, {255, 0, 0, 255});
  b2.square(o2, 0.3, 0.2, -0.2, 0.6, {0, 255, 0, 255});
  const BspModel m2 = b2.build();
  const Image depth2 = r.draw_depth_buffered(m2, cam, s).image;
  EXPECT_EQ(compare_images(depth2, r.draw_sorted(m2, cam, test::iota_order(4), s).image).max_abs, 0);
  EXPECT_EQ(compare_images(depth2, r.peel_back_to_front(m2, cam, s).image).max_abs, 0);
  EXPECT_EQ(compare_images(depth2, r.peel_front_to_back(m2, cam, s, 4).image).max_abs, 0);
  EXPECT_GT(
      compare_images(depth2, r.draw_sorted(m2, cam, test::reversed(test::iota_order(4)), s).image).max_abs,
      32);
}

TEST(DepthPeel, KnownLimitCoplanarOverlapAtEqualDepthPeelsAsOneLayer) {
  // Two coplanar squares overlapping at exactly equal depth. A sorted draw blends both; peeling keeps
  // one fragment per depth, so one of them is lost where they overlap. This is peeling's error, not
  // the sorted draw's: the CPU counts 2 fragments, peeling finds 1 layer.
  ModelBuilder b;
  const uint32_t o = b.object({1, 1, 1, 0.5f});
  b.square(o, -0.2, 0, 0, 0.6, {255, 0, 0, 255});
  b.square(o, 0.2, 0, 0, 0.6, {0, 0, 255, 255});
  const BspModel m = b.build();
  Renderer r;
  const Camera cam = test::front_camera(4.0, true);
  const RenderSettings s = test::small_settings(64);
  EXPECT_EQ(depth_complexity(m, cam, s), 2);
  const RenderResult peel = r.peel_back_to_front(m, cam, s);
  EXPECT_EQ(peel.stats.passes, 2);  // one layer + the empty pass
  const Image sorted = r.draw_sorted(m, cam, test::iota_order(4), s).image;
  EXPECT_GT(pixel_diff(peel.image, sorted, 32, 32), 32);
  EXPECT_EQ(pixel_diff(peel.image, sorted, 8, 32), 0);  // only the overlap is wrong
}

TEST(Textures, AlphaTextureLandsInTheSamePlaceWhenTheQuadIsSplit) {
  // A 4x4 RGBA checker (alpha 255 / 0); one quad drawn whole, and the same quad cut into 6 triangles
  // with interpolated UVs (as the BSP does): the pattern must be where it was.
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "lucent_render_texture_test";
  std::filesystem::create_directories(dir);
  const std::string png = (dir / "checker.png").string();
  Image checker(4, 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      uint8_t* p = checker.pixel(x, y);
      p[0] = p[1] = p[2] = 255;
      p[3] = (x + y) % 2 ? 0 : 255;
    }
  write_png(png, checker);

  const glm::dvec3 p0(-1, -1, 0), p1(1, -1, 0), p2(1, 1, 0), p3(-1, 1, 0);
  auto corner = [&](double u, double v) {
    return ModelBuilder::Corner{p0 + u * (p1 - p0) + v * (p3 - p0), glm::vec2(float(u), float(v))};
  };
  ModelBuilder whole, split;
  const uint32_t ow = whole.object({1.0f, 0.5f, 0.25f, 0.8f}, BlendMode::Over, true, png);
  const uint32_t os = split.object({1.0f, 0.5f, 0.25f, 0.8f}, BlendMode::Over, true, png);
  whole.quad(ow, p0, p1, p2, p3);
  // Cut along u = 0.37: two quads, one of them cut again along its diagonal fan.
  split.triangle(os, corner(0, 0), corner(0.37, 0), corner(0.37, 1));
  split.triangle(os, corner(0, 0), corner(0.37, 1), corner(0, 1));
  split.triangle(os, corner(0.37, 0), corner(1, 0), corner(1, 0.61));
  split.triangle(os, corner(0.37, 0), corner(1, 0.61), corner(0.37, 1));
  split.triangle(os, corner(1, 0.61), corner(1, 1), corner(0.37, 1));
  const BspModel mw = whole.build(), ms = split.build();
  Renderer r;
  const Camera cam = test::front_camera(3.0, true);
  const RenderSettings s = test::small_settings(64);
  const Image iw = r.draw_sorted(mw, cam, test::iota_order(2), s).image;
  const Image is = r.draw_sorted(ms, cam, test::iota_order(5), s).image;
  EXPECT_LE(compare_images(iw, is).max_abs, 1);
  // The pattern is there, the right way up: v = 0 is the picture's bottom row (image row 3), so at
  // (u, v) = (0.375, 0.375) the texel is (1, row 2): transparent; at (0.625, 0.375) and (0.375, 0.625)
  // opaque. Orthographic half height 3 tan(22.5 deg): the quad spans 2 / that of the 64 pixels.
  const double pixels_per_unit = 32.0 / (3.0 * std::tan(glm::radians(22.5)));
  auto at = [&](const Image& im, double u, double v) {
    const int x = int(std::floor(32.0 + (2.0 * u - 1.0) * pixels_per_unit));
    const int y = int(std::floor(32.0 - (2.0 * v - 1.0) * pixels_per_unit));
    return int(im.pixel(x, y)[0]);
  };
  for (const Image* im : {&iw, &is}) {
    EXPECT_LT(at(*im, 0.375, 0.375), 15);
    EXPECT_GT(at(*im, 0.625, 0.375), 190);
    EXPECT_GT(at(*im, 0.375, 0.625), 190);
    EXPECT_LT(at(*im, 0.625, 0.625), 15);
  }
  std::filesystem::remove_all(dir);
}

TEST(Renderer, FarFromOriginRendersLikeNearOrigin) {
  Renderer r;
  const glm::dvec3 offset(1.0e7, -3.0e6, 2.5e6);
  const BspModel near_model = stack(4);
  const BspModel far_model = stack(4, 0.5f, BlendMode::Over, offset);
  const Camera cam = test::front_camera();
  const RenderSettings s = test::small_settings(64);
  const Image a = r.peel_back_to_front(near_model, cam, s).image;
  const Image b = r.peel_back_to_front(far_model, offset_camera(cam, offset), s).image;
  EXPECT_LE(compare_images(a, b).max_abs, 1);
  EXPECT_EQ(depth_complexity(far_model, offset_camera(cam, offset), s), 4);
}

TEST(Renderer, RejectsBadOrdersAndSettings) {
  Renderer r;
  const BspModel m = stack(2);
  EXPECT_THROW(r.draw_sorted(m, test::front_camera(), {0, 1, 4}, test::small_settings(16)),
               std::invalid_argument);
  RenderSettings s = test::small_settings(16);
  s.blend = 9;
  EXPECT_THROW(r.draw_sorted(m, test::front_camera(), {}, s), std::invalid_argument);
  Camera degenerate = test::front_camera();
  degenerate.target = degenerate.eye;
  EXPECT_THROW(r.draw_sorted(m, degenerate, {}, test::small_settings(16)), std::invalid_argument);
  EXPECT_THROW(check_method_name("peel-front:0"), std::invalid_argument);
  EXPECT_THROW(check_method_name("depth"), std::invalid_argument);
  EXPECT_NO_THROW(check_method_name("peel-front:12"));
  EXPECT_EQ(parse_blend_name("transmit"), BlendMode::Transmit);
  EXPECT_THROW(parse_blend_name("multiply"), std::invalid_argument);
}

}  // namespace
TEST(Textures, WrapModesAreTheObjectsSamplers) {
  // A 2x2 texture (red, green / blue, white) on a quad whose UVs run from -1 to 2: repeat, clamp and
  // mirrored repeat each give another picture, and the ray cast samples as the rasteriser does.
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "lucent_render_wrap_test";
  std::filesystem::create_directories(dir);
  const std::string png = (dir / "quadrants.png").string();
  Image quadrants(2, 2);
  const uint8_t colours[4][3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 255}};
  for (int k = 0; k < 4; ++k) {
    uint8_t* p = quadrants.pixel(k % 2, k / 2);
    p[0] = colours[k][0], p[1] = colours[k][1], p[2] = colours[k][2], p[3] = 255;
  }
  write_png(png, quadrants);
  ModelBuilder b;
  const uint32_t o = b.object({1.0f, 1.0f, 1.0f, 1.0f}, BlendMode::Over, false, png);
  const glm::dvec3 p0(-1, -1, 0), p1(1, -1, 0), p2(1, 1, 0), p3(-1, 1, 0);
  b.triangle(o, {p0, {-1, -1}}, {p1, {2, -1}}, {p2, {2, 2}});
  b.triangle(o, {p0, {-1, -1}}, {p2, {2, 2}}, {p3, {-1, 2}});
  const BspModel model = b.build();
  Renderer r;
  const Camera cam = test::front_camera(3.0, true);
  std::vector<Image> images;
  for (TextureWrap w : {TextureWrap::Repeat, TextureWrap::ClampToEdge, TextureWrap::MirroredRepeat}) {
    RenderSettings s = test::small_settings(64);
    s.texture_wrap = {{w, w}};
    images.push_back(r.draw_sorted(model, cam, {}, s).image);
    const ImageMetrics against_ray_cast = compare_images(images.back(), ray_cast(model, cam, s).image);
    EXPECT_LE(against_ray_cast.frac_gt2, 0.02) << "wrap " << int(w) << ", max " << against_ray_cast.max_abs;
  }
  EXPECT_GT(compare_images(images[0], images[1]).frac_gt8, 0.2);
  EXPECT_GT(compare_images(images[0], images[2]).frac_gt8, 0.2);
  EXPECT_GT(compare_images(images[1], images[2]).frac_gt8, 0.2);
}

}  // namespace lucent
