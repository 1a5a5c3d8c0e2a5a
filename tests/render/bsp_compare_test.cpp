// BSP order against the depth-peeled reference on generated scenes and the meshes of data/meshes: flat
// shading, over and transmit, three default cameras, 256x256. Also the controls: cheap sorts fail visibly,
// additive is order independent, alpha = 1 equals the depth buffer, peel passes equal the CPU depth
// complexity + 1 on stack scenes, and compare_methods' files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "lucent/build.hpp"
#include "lucent/render.hpp"
#include "support/data.hpp"

namespace lucent {
namespace {

struct Prepared {
  Scene scene;
  BspModel original;
  BspModel bsp;
};

// Scenes are built once per process (several tests use the same ones).
const Prepared& prepared(const std::string& name) {
  static std::map<std::string, Prepared> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  Prepared p;
  if (name.size() > 4 && name.compare(name.size() - 4, 4, ".off") == 0) {
    LoadOptions options;
    options.color_by = ColorBy::Face;
    p.scene = load_scene(test::mesh_path(name), options);
  } else {
    p.scene = generate_scene(name);
  }
  p.original = flat_model(p.scene);
  p.bsp = build_bsp(p.scene).model;
  return cache.emplace(name, std::move(p)).first->second;
}

RenderSettings settings_for(BlendMode mode, int size = 256) {
  RenderSettings s;
  s.width = s.height = size;
  s.shading = Shading::Flat;
  s.blend = int(mode);
  return s;
}

Image draw_method(Renderer& r, const std::string& method, const Prepared& p, const Camera& camera,
                  const RenderSettings& s) {
  return render_method(r, method, p.original, &p.bsp, camera, s).image;
}

const std::vector<std::string> kScenes = {"pinwheel",       "crossing",  "nested-shells", "soup",   "stack",
                                          "teapot_npm.off", "bones.off", "mask_cone.off", "pig.off"};

std::string test_name(const ::testing::TestParamInfo<std::string>& param) {
  std::string n = param.param;
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

class BspAgainstPeel : public ::testing::TestWithParam<std::string> {};

TEST_P(BspAgainstPeel, OverAndTransmitMatchPeeling) {
  const Prepared& p = prepared(GetParam());
  Renderer r;
  const std::vector<Camera> cameras = default_cameras(p.scene.bounds());
  ASSERT_EQ(cameras.size(), 3u);
  for (BlendMode mode : {BlendMode::Over, BlendMode::Transmit}) {
    for (const Camera& camera : cameras) {
      const RenderSettings s = settings_for(mode);
      const RenderResult peel = r.peel_back_to_front(p.original, camera, s);
      const Image bsp = draw_method(r, "bsp", p, camera, s);
      const ImageMetrics m = compare_images(bsp, peel.image);
      const std::string what = GetParam() + " " + blend_name(mode) + " camera " + camera.name;
      std::printf("  %-34s passes %3d  max %3d  rmse %.4f  >2: %.5f%%\n", what.c_str(), peel.stats.passes,
                  m.max_abs, m.rmse, 100.0 * m.frac_gt2);
      EXPECT_LT(peel.stats.passes, 64) << what;  // all layers peeled: the reference is complete
      // Everywhere but at most 0.1% of the pixels the BSP image is within 2 of the reference. The
      // exceptions are rasterisation, not order: pixel centres within about 1/256 pixel (llvmpipe's
      // subpixel grid) of an edge, where a split fragment's float vertex moves the edge, and pixels
      // on an intersection line, where float split points swap two layers' coverage.
      EXPECT_LE(m.frac_gt2, 0.001) << what;
      EXPECT_LE(m.frac_gt1, 0.002) << what;

      // The order alone: peeling the same split fragments covers the same pixels as the BSP draw, so
      // edge coverage drops out. What is left are at most a few pixels centred on an intersection
      // line, where the two crossing surfaces' fragments meet at equal depth and peeling (strict depth
      // test) keeps only one of them while the BSP draw blends both: peeling's limit, not the order's.
      const RenderResult peel_split = r.peel_back_to_front(p.bsp, camera, s);
      const ImageMetrics ms = compare_images(bsp, peel_split.image);
      std::printf("  %-34s vs peel of the fragments: max %3d  >2: %.5f%%\n", what.c_str(), ms.max_abs,
                  100.0 * ms.frac_gt2);
      EXPECT_LE(ms.frac_gt2, 0.0001) << what << " against peeling of the split fragments";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, BspAgainstPeel, ::testing::ValuesIn(kScenes), test_name);

TEST(CheapSorts, TriangleAndObjectOrderFailVisibly) {
  Renderer r;
  // Default nested shells (3 shells, 24 segments) are sorted correctly by triangle distance from every
  // camera tried; coarse shells close together are not. Object order fails on the default ones.
  const std::pair<const char*, const char*> cases[] = {{"pinwheel", "{}"},
                                                       {"crossing", "{}"},
                                                       {"nested-shells", "{}"},
                                                       {"nested-shells", R"({"segments": 6, "shells": 4})"}};
  for (const auto& [name, params] : cases) {
    Prepared p;
    p.scene = generate_scene(name, params);
    p.original = flat_model(p.scene);
    // Each method is wrong somewhere: take the worst over the scene's own and the default cameras.
    std::vector<Camera> cameras = p.scene.cameras;
    for (const Camera& c : default_cameras(p.scene.bounds())) cameras.push_back(c);
    for (const char* method : {"triangle", "object"}) {
      if (std::string(params) != "{}" && std::string(method) == "object") continue;
      if (std::string(name) == "nested-shells" && std::string(params) == "{}" &&
          std::string(method) == "triangle")
        continue;
      int worst = 0;
      for (const Camera& camera : cameras) {
        const RenderSettings s = settings_for(BlendMode::Over);
        const Image peel = r.peel_back_to_front(p.original, camera, s).image;
        worst = std::max(
            worst,
            compare_images(render_method(r, method, p.original, nullptr, camera, s).image, peel).max_abs);
      }
      std::printf("  %-14s %-30s %-9s worst max %d\n", name, params, method, worst);
      EXPECT_GT(worst, 32) << name << " " << method;
    }
  }
}

TEST(Controls, AdditiveMethodsAgree) {
  // Additive blending is order independent up to the 8-bit framebuffer's rounding at each step.
  Renderer r;
  for (const char* name : {"pinwheel", "crossing", "nested-shells", "soup", "bones.off"}) {
    const Prepared& p = prepared(name);
    for (const Camera& camera : default_cameras(p.scene.bounds())) {
      const RenderSettings s = settings_for(BlendMode::Additive);
      const std::vector<std::string> methods{"peel",     "unsorted",      "object",
                                             "triangle", "peel-front:64", "bsp"};
      std::vector<Image> images;
      for (const std::string& m : methods) images.push_back(draw_method(r, m, p, camera, s));
      for (std::size_t i = 0; i < images.size(); ++i)
        for (std::size_t j = i + 1; j < images.size(); ++j) {
          const ImageMetrics m = compare_images(images[i], images[j]);
          std::printf("  %-14s %s %-13s vs %-13s max %3d  >1: %.5f%%\n", name, camera.name.c_str(),
                      methods[i].c_str(), methods[j].c_str(), m.max_abs, 100.0 * m.frac_gt1);
          // The same triangles in any order: within 1 except rounding build-ups on deep pixels.
          EXPECT_LE(m.frac_gt1, 0.001) << name << " " << methods[i] << " vs " << methods[j];
          if (methods[j] != "bsp") {
            EXPECT_LE(m.max_abs, 2) << name << " " << methods[i] << " vs " << methods[j];
          }
        }
    }
  }
}

// Alpha 1 everywhere: BSP order and peeling reproduce the depth buffer exactly; the cheap orders draw
// hidden fragments last somewhere, and the test sees it.
TEST(Controls, OpaqueAlphaBspAndPeelEqualDepthBuffer) {
  Renderer r;
  for (const char* name : {"pinwheel", "crossing", "nested-shells"}) {
    Prepared p = prepared(name);  // copy: alphas are changed below
    for (BspModel* m : {&p.original, &p.bsp}) {
      for (BspObject& o : m->objects) o.base_rgba[3] = 1.0f;
      for (std::size_t v = 0; v < m->colors.size(); v += 4) m->colors[v + 3] = 255;
    }
    const RenderSettings s = settings_for(BlendMode::Over);
    int unsorted_worst = 0;
    std::vector<Camera> cameras = p.scene.cameras;
    for (const Camera& c : default_cameras(p.scene.bounds())) cameras.push_back(c);
    for (const Camera& camera : cameras) {
      // Each against the depth buffer of its own triangles: the BSP's fragments rasterise a few edge
      // pixels differently from the input (see BspAgainstPeel), which is not an order error.
      const Image depth = r.draw_depth_buffered(p.original, camera, s).image;
      const Image bsp_depth = r.draw_depth_buffered(p.bsp, camera, s).image;
      EXPECT_EQ(compare_images(draw_method(r, "peel", p, camera, s), depth).max_abs, 0)
          << name << " peel, camera " << camera.name;
      const ImageMetrics bsp = compare_images(draw_method(r, "bsp", p, camera, s), bsp_depth);
      EXPECT_EQ(bsp.max_abs, 0) << name << " bsp, camera " << camera.name;
      EXPECT_LE(compare_images(bsp_depth, depth).frac_gt2, 0.001) << name << " camera " << camera.name;
      for (const char* cheap : {"unsorted", "triangle", "object"})
        unsorted_worst =
            std::max(unsorted_worst, compare_images(draw_method(r, cheap, p, camera, s), depth).max_abs);
    }
    EXPECT_GT(unsorted_worst, 32) << name;
  }
}

TEST(DepthPeel, StackScenePassesEqualCpuDepthComplexityPlusOne) {
  Renderer r;
  for (int layers : {1, 3, 8, 13}) {
    const Scene scene = generate_scene("stack", "{\"layers\": " + std::to_string(layers) + "}");
    const BspModel original = flat_model(scene);
    for (const Camera& camera : scene.cameras) {
      const RenderSettings s = settings_for(BlendMode::Over, 128);
      const int complexity = depth_complexity(original, camera, s);
      const RenderResult peel = r.peel_back_to_front(original, camera, s);
      EXPECT_EQ(peel.stats.passes, complexity + 1) << layers << " layers, camera " << camera.name;
      if (camera.name == "top") {
        EXPECT_EQ(complexity, layers);
      }
    }
  }
}

// A checker alpha texture on a quad that another quad cuts through: the builder splits the textured
// quad, and the pattern must stay where it was (split fragments carry interpolated UVs).
TEST(Textures, AlphaPatternStaysInPlaceAfterSplitting) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "lucent_bsp_texture_test";
  std::filesystem::create_directories(dir);
  const std::string png = (dir / "checker.png").string();
  Image checker(8, 8);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      uint8_t* t = checker.pixel(x, y);
      t[0] = uint8_t(255 - 20 * x);
      t[1] = uint8_t(40 + 25 * y);
      t[2] = 200;
      t[3] = (x + y) % 2 ? 40 : 255;
    }
  write_png(png, checker);

  Scene scene;
  scene.source = "textured crossing";
  for (int k = 0; k < 2; ++k) {
    Object o;
    o.name = k == 0 ? "textured" : "cutter";
    const double sign = k == 0 ? 1.0 : -1.0;
    for (const glm::dvec2& c : {glm::dvec2(-1, -1), glm::dvec2(1, -1), glm::dvec2(1, 1), glm::dvec2(-1, 1)}) {
      o.mesh.positions.push_back({0.8 * c.x, c.y, sign * 0.5 * c.x});
      o.mesh.uvs.push_back(glm::vec2(float(0.5 * (c.x + 1)), float(0.5 * (c.y + 1))));
    }
    o.mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
    o.material.base_rgba = k == 0 ? glm::vec4(1.0f, 1.0f, 1.0f, 0.9f) : glm::vec4(0.2f, 0.9f, 0.3f, 0.4f);
    if (k == 0) o.material.texture = png;
    scene.objects.push_back(o);
  }
  validate_scene(scene);
  const BuildResult built = build_bsp(scene);
  EXPECT_GT(built.stats.splits, 0u);
  const BspModel original = flat_model(scene);
  Renderer r;
  RenderSettings s = settings_for(BlendMode::Over, 128);
  s.blend = -1;
  for (const Camera& camera : default_cameras(scene.bounds())) {
    const Image peel = r.peel_back_to_front(original, camera, s).image;
    const Image bsp = render_method(r, "bsp", original, &built.model, camera, s).image;
    const ImageMetrics m = compare_images(bsp, peel);
    std::printf("  textured crossing camera %s: max %d, >2: %.4f%%\n", camera.name.c_str(), m.max_abs,
                100.0 * m.frac_gt2);
    EXPECT_LE(m.frac_gt2, 0.001) << camera.name;
    // The texture is there: without it the picture changes a lot.
    BspModel plain = original;
    for (BspObject& o : plain.objects) o.texture.clear();
    EXPECT_GT(compare_images(r.peel_back_to_front(plain, camera, s).image, peel).max_abs, 100) << camera.name;
  }
  std::filesystem::remove_all(dir);
}

// Peeling's own error, on builder output: two coplanar squares that overlap are at exactly equal depth
// where they overlap, so depth peeling keeps one of the two fragments there (one layer per depth) and
// drops the other. The BSP keeps both in one node and blends both, like any valid sorted draw. The
// reference is wrong here, not the BSP, and the BSP output is left alone.
TEST(DepthPeel, KnownLimitCoplanarOverlapBspBlendsBothPeelingKeepsOne) {
  Scene scene;
  scene.source = "coplanar overlap";
  const glm::vec4 colors[2] = {{1.0f, 0.2f, 0.1f, 0.5f}, {0.1f, 0.3f, 1.0f, 0.5f}};
  for (int k = 0; k < 2; ++k) {
    Object o;
    o.name = k == 0 ? "left" : "right";
    const double cx = k == 0 ? -0.25 : 0.25;
    o.mesh.positions = {
        {cx - 0.5, -0.5, 0.0}, {cx + 0.5, -0.5, 0.0}, {cx + 0.5, 0.5, 0.0}, {cx - 0.5, 0.5, 0.0}};
    o.mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
    o.material.base_rgba = colors[k];
    scene.objects.push_back(o);
  }
  validate_scene(scene);
  const BspModel original = flat_model(scene);
  const BspModel bsp = build_bsp(scene).model;
  Renderer r;
  const RenderSettings s = settings_for(BlendMode::Over, 128);
  // Head on, every fragment of the plane has the same window depth, bit for bit: peeling loses one
  // square wherever they overlap. Oblique, the interpolated depths of the two squares' triangles differ
  // in the last bits at some pixels, so peeling separates some overlap pixels and merges others.
  for (const glm::dvec3& eye : {glm::dvec3(0.0, 0.0, 3.0), glm::dvec3(0.4, 0.3, 3.0)}) {
    Camera camera;
    camera.eye = eye;
    camera.target = {0.0, 0.0, 0.0};
    const bool head_on = eye.x == 0.0;
    std::vector<uint32_t> count;
    EXPECT_EQ(depth_complexity(original, camera, s, &count), 2);
    const RenderResult peel = r.peel_back_to_front(original, camera, s);
    if (head_on) {
      EXPECT_EQ(peel.stats.passes, 2);  // one layer found, then nothing: the CPU counts two
    }
    const Image bsp_image = render_method(r, "bsp", original, &bsp, camera, s).image;
    // Submission order is a valid back-to-front order for coplanar surfaces; so is the reverse.
    const Image a = r.draw_sorted(original, camera, {0, 1, 2, 3}, s).image;
    const Image b = r.draw_sorted(original, camera, {2, 3, 0, 1}, s).image;
    EXPECT_LE(std::min(compare_images(bsp_image, a).frac_gt2, compare_images(bsp_image, b).frac_gt2), 0.001);
    int overlap = 0, peel_wrong = 0;
    for (int y = 0; y < 128; ++y)
      for (int x = 0; x < 128; ++x) {
        if (count[std::size_t(y) * 128 + std::size_t(x)] != 2) continue;
        overlap += 1;
        // Wrong = unlike both valid compositing orders (a layer was lost), not merely unlike the BSP's.
        int da = 0, db = 0;
        for (int c = 0; c < 4; ++c) {
          da = std::max(da, std::abs(int(peel.image.pixel(x, y)[c]) - int(a.pixel(x, y)[c])));
          db = std::max(db, std::abs(int(peel.image.pixel(x, y)[c]) - int(b.pixel(x, y)[c])));
        }
        peel_wrong += std::min(da, db) > 32;
      }
    std::printf(
        "  coplanar overlap, %s: %d pixels with two fragments, peeling wrong by > 32 on %d, %d passes\n",
        head_on ? "head on" : "oblique", overlap, peel_wrong, peel.stats.passes);
    EXPECT_GT(overlap, 1000);
    EXPECT_GT(peel_wrong, head_on ? overlap - overlap / 100 : 0);  // oblique: 50 of 1294 when written
  }
}

TEST(Compare, WritesPicturesMetricsAndTable) {
  const Prepared& p = prepared("pinwheel");
  CompareOptions options;
  options.camera = p.scene.cameras.front();
  options.settings = settings_for(BlendMode::Over, 128);
  options.settings.blend = -1;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "lucent_compare_test";
  std::filesystem::remove_all(dir);
  options.out_dir = dir.string();
  const std::vector<CompareRow> rows = compare_methods(p.original, p.bsp, options);
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_EQ(rows[0].name, "peel");
  EXPECT_EQ(rows[0].metrics.max_abs, 0);
  EXPECT_GE(rows[0].passes, 2);
  for (const CompareRow& row : rows) {
    EXPECT_TRUE(std::filesystem::exists(dir / (row.name + ".png"))) << row.name;
    EXPECT_TRUE(std::filesystem::exists(dir / ("diff-" + row.name + ".png"))) << row.name;
  }
  EXPECT_EQ(rows[1].name, "bsp");
  // Within 2 of peeling but for rasterisation at split edges (see BspAgainstPeel): a pixel centre
  // within llvmpipe's 1/256-pixel snapping of an edge that a split fragment's float vertex moves.
  EXPECT_LE(rows[1].metrics.frac_gt2, 0.001);
  EXPECT_EQ(rows[1].passes, 1);
  EXPECT_GT(rows[4].metrics.max_abs, 32);      // triangle order on the pinwheel's top view
  EXPECT_GT(rows[4].metrics.frac_gt2, 0.001);  // ... and on more pixels than the BSP's tolerance
  const Image sheet = read_png((dir / "sheet.png").string());
  EXPECT_GE(sheet.width, 6 * 128);
  EXPECT_GE(sheet.height, 2 * 128);
  std::ifstream json_file(dir / "metrics.json");
  std::stringstream json;
  json << json_file.rdbuf();
  EXPECT_NE(json.str().find("\"reference\": \"peel\""), std::string::npos) << json.str();
  EXPECT_NE(json.str().find("\"size\": [128, 128]"), std::string::npos);
  EXPECT_NE(json.str().find("\"name\": \"peel-front:4\""), std::string::npos);
  EXPECT_NE(json.str().find("\"psnr\": null"), std::string::npos);  // the reference against itself
  const std::string table = format_compare_table(rows);
  std::printf("%s", table.c_str());
  EXPECT_NE(table.find("peel-front:4"), std::string::npos);
  std::filesystem::remove_all(dir);
}

// Far from the origin at render time. The same scene built at offset 0 and at 1e7 (cameras
// moved alike), both through a .lbsp file, renders within 2 per channel: positions are stored as floats
// relative to the model's origin and the renderer draws relative to it. "The same scene": coordinates
// are first put on a grid of 2^-28, so that adding 1e7 (< 2^24) is exact and the far scene is exactly
// the near one translated; the exact builder's decisions are translation invariant, so it makes the
// same tree. The control stores the far model's positions as absolute floats (origin 0), as a naive
// format would: float's spacing at 1e7 is 1, larger than the scene, and the image falls apart.
TEST(FarFromOrigin, SceneAtOffset1e7RendersWithinTwoOfOrigin) {
  Renderer r;
  const glm::dvec3 offset(1.0e7, -1.0e7, 1.0e7);
  for (const char* name : {"pinwheel", "nested-shells", "teapot_npm.off"}) {
    Scene near_scene = prepared(name).scene;
    for (Object& o : near_scene.objects)
      for (glm::dvec3& p : o.mesh.positions)
        for (int k = 0; k < 3; ++k) p[k] = std::ldexp(std::nearbyint(std::ldexp(p[k], 28)), -28);
    Scene far_scene = near_scene;
    for (Object& o : far_scene.objects)
      for (glm::dvec3& p : o.mesh.positions) p += offset;
    const std::vector<uint8_t> near_bytes = encode_lbsp(build_bsp(near_scene).model);
    const std::vector<uint8_t> far_bytes = encode_lbsp(build_bsp(far_scene).model);
    const BspModel near_model = decode_lbsp(near_bytes.data(), near_bytes.size(), "near.lbsp");
    const BspModel far_model = decode_lbsp(far_bytes.data(), far_bytes.size(), "far.lbsp");
    ASSERT_GT(std::fabs(far_model.origin[0]), 9.0e6) << name;
    EXPECT_EQ(far_model.translucent_triangles, near_model.translucent_triangles) << name;  // the same tree

    BspModel naive = far_model;  // absolute floats
    for (std::size_t v = 0; v < naive.vertex_count(); ++v)
      for (int k = 0; k < 3; ++k)
        naive.positions[3 * v + k] =
            static_cast<float>(far_model.origin[k] + double(far_model.positions[3 * v + k]));
    for (double& c : naive.origin) c = 0.0;

    const RenderSettings s = settings_for(BlendMode::Over, 128);
    int worst = 0, naive_best = 255;
    for (const Camera& camera : default_cameras(near_scene.bounds())) {
      Camera far_camera = camera;
      far_camera.eye += offset;
      far_camera.target += offset;
      auto bsp_image = [&](const BspModel& m, const Camera& c) {
        std::vector<uint32_t> order;
        back_to_front_triangles(m, view_of(c), OrderMethod::Bsp, order);
        return r.draw_sorted(m, c, order, s).image;
      };
      const Image a = bsp_image(near_model, camera);
      worst = std::max(worst, compare_images(a, bsp_image(far_model, far_camera)).max_abs);
      naive_best = std::min(naive_best, compare_images(a, bsp_image(naive, far_camera)).max_abs);
    }
    std::printf("  %-16s offset 1e7: max %d (naive absolute floats: %d)\n", name, worst, naive_best);
    EXPECT_LE(worst, 2) << name;
    EXPECT_GT(naive_best, 2) << name;
  }
}

}  // namespace
}  // namespace lucent
