// glTF materials in the renderer: MASK cut-offs in the alpha-mode conformance scene (drawn, and the ray
// cast's alpha test against the rasteriser's), and FlightHelmet read from glTF against its flattened OBJ.
#include <cstdio>

#include <gtest/gtest.h>

#include "lucent/build.hpp"
#include "lucent/geometry.hpp"
#include "lucent/render.hpp"
#include "support/data.hpp"

namespace lucent {
namespace {

RenderSettings settings_for(const Scene& scene, bool with_cutoff) {
  RenderSettings s;
  s.width = s.height = 256;
  if (with_cutoff)
    for (const Object& o : scene.objects) s.alpha_cutoff.push_back(o.material.alpha_cutoff);
  return s;
}

// Pixels whose largest channel difference is above 8.
std::size_t pixels_differing(const Image& a, const Image& b) {
  std::size_t n = 0;
  for (std::size_t p = 0; p < a.rgba.size(); p += 4) {
    int d = 0;
    for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int(a.rgba[p + k]) - int(b.rgba[p + k])));
    n += d > 8;
  }
  return n;
}

TEST(GltfRender, MaskCutoffsAreVisible) {
  const Scene scene = load_scene(test::mesh_path("AlphaBlendModeTest/AlphaBlendModeTest.glb"));
  const BspModel model = flat_model(scene);
  Renderer r;
  const Camera cam = scene.cameras.front();
  std::vector<uint32_t> order(model.translucent_triangles);
  for (uint32_t t = 0; t < order.size(); ++t) order[t] = t;
  const Image cut = r.draw_sorted(model, cam, order, settings_for(scene, true)).image;
  const Image uncut = r.draw_sorted(model, cam, order, settings_for(scene, false)).image;
  // Without the alpha test the MASK bars are drawn whole: many pixels change.
  EXPECT_GT(pixels_differing(cut, uncut), 500u);
  // Each cut-off alone changes its own bar: higher cut-offs remove more of the gradient.
  std::vector<std::size_t> removed;
  for (const char* name : {"TestCutoff25/", "TestCutoffDefault/", "TestCutoff75/"}) {
    RenderSettings s = settings_for(scene, false);
    for (std::size_t o = 0; o < scene.objects.size(); ++o)
      s.alpha_cutoff.push_back(
          scene.objects[o].name.rfind(name, 0) == 0 ? scene.objects[o].material.alpha_cutoff : 0.0f);
    removed.push_back(pixels_differing(r.draw_sorted(model, cam, order, s).image, uncut));
  }
  EXPECT_GT(removed[0], 0u);
  EXPECT_LT(removed[0], removed[1]);
  EXPECT_LT(removed[1], removed[2]);
}

TEST(GltfRender, TheRayCastCutsMaskedFragmentsAsTheRasteriserDoes) {
  const Scene scene = load_scene(test::mesh_path("AlphaBlendModeTest/AlphaBlendModeTest.glb"));
  const BspModel model = flat_model(scene);
  Renderer r;
  for (const Camera& cam : {scene.cameras.front(), default_cameras(scene.bounds())[1]}) {
    const RenderSettings s = settings_for(scene, true);
    const Image gl = r.peel_back_to_front(model, cam, s).image;
    const ImageMetrics m = compare_images(ray_cast(model, cam, s).image, gl);
    std::printf("AlphaBlendModeTest, %s: ray cast against peel: %.4f%% of pixels off by more than 2\n",
                cam.name.c_str(), 100.0 * m.frac_gt2);
    EXPECT_LE(m.frac_gt2, 0.001) << cam.name;
    // The comparison can fail: a ray cast without the alpha test draws the MASK bars whole.
    EXPECT_GT(compare_images(ray_cast(model, cam, settings_for(scene, false)).image, gl).frac_gt2, 0.01)
        << cam.name;
  }
}

TEST(GltfRender, FlightHelmetMatchesTheObjScene) {
  // The same colour for every object of both, so that only geometry and classification can differ.
  const std::string dir = test::data_path("meshes/FlightHelmet");
  Scene gltf = load_scene(dir + "/FlightHelmet.gltf");
  Scene obj = load_scene(test::data_path("scenes/flight-helmet.json"));
  for (Scene* s : {&gltf, &obj})
    for (Object& o : s->objects) {
      o.mesh.colors.clear();
      o.material.base_rgba = glm::vec4(0.8f, 0.6f, 0.4f, 0.5f);
    }
  ASSERT_EQ(gltf.translucent_triangle_count(), obj.translucent_triangle_count());
  Renderer r;
  const Camera cam = obj.cameras.front();
  RenderSettings s;
  s.width = s.height = 256;
  const Image a = r.peel_back_to_front(flat_model(gltf), cam, s).image;
  const Image b = r.peel_back_to_front(flat_model(obj), cam, s).image;
  const ImageMetrics m = compare_images(a, b);
  std::printf("FlightHelmet from glTF against the OBJ scene: max_abs %d, rmse %g\n", m.max_abs, m.rmse);
  EXPECT_LE(m.max_abs, 2);
  // The comparison can fail: lenses of another colour differ by far more.
  for (Object& o : gltf.objects)
    if (o.translucent) o.material.base_rgba = glm::vec4(0.2f, 0.9f, 0.9f, 0.5f);
  EXPECT_GT(compare_images(r.peel_back_to_front(flat_model(gltf), cam, s).image, b).max_abs, 2);
}

}  // namespace
}  // namespace lucent
