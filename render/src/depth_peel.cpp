// Back-to-front depth peeling, after A. Mammen, "Transparency and antialiasing algorithms implemented
// with the virtual pixel maps technique", IEEE CG&A 9(4), 1989.
//
// Each pass draws every translucent triangle into a layer target with the depth test inverted
// (GL_GREATER against a buffer cleared to 0), keeping per pixel the farthest fragment that lies strictly
// in front of the previous layer (the previous layer's depth is read as a texture; the first pass starts
// from the opaque depth, so fragments behind opaque geometry never appear). The layer is then blended
// over the colour accumulated so far with exactly the blend function a sorted draw uses, so the result
// equals a perfectly sorted draw bit for bit wherever fragments have distinct depths. Peeling stops when
// a GL_ANY_SAMPLES_PASSED query reports that a pass kept nothing: N layers take N + 1 passes.
//
// Known limit: fragments at exactly equal depth in one pixel are one layer; only the first drawn of
// them survives the GREATER test, the others are lost.
#include <stdexcept>

#include "renderer_impl.hpp"

namespace lucent {

RenderResult Renderer::peel_back_to_front(const BspModel& model, const Camera& camera,
                                          const RenderSettings& settings, int max_layers) {
  if (max_layers < 1) throw std::invalid_argument("peel: max_layers must be at least 1");
  Impl& r = *impl_;
  const Impl::TimedFrame frame = r.begin_timed_frame(model, camera, settings);
  const Impl::GpuModel& gpu = frame.gpu;
  RenderResult result;
  result.stats.triangles = frame.opaque_triangles;
  // Two layer colour targets (RGBA32F) and the two layer depths it alternates between.
  result.stats.gpu_bytes = std::size_t(settings.width) * std::size_t(settings.height) * (2 * 16 + 2 * 4);

  // Modes present decide how many composite passes a layer needs (one per mode, usually one).
  bool mode_used[4] = {false, false, false, false};
  for (uint32_t t = 0; t < gpu.translucent; ++t) mode_used[r.effective_mode(gpu, t, settings)] = true;

  const float zero[4] = {0, 0, 0, 0};
  const float far_depth = 0.0f;
  GLuint previous = r.main_depth;
  for (int layer = 0; layer < max_layers && gpu.translucent > 0; ++layer) {
    const GLuint target = r.layer_depth[layer & 1];
    r.begin_peel_layer(target, kPassPeelBack);
    gl::ClearBufferfv(GL_COLOR, 1, zero);  // mode id 0: no fragment here
    gl::ClearBufferfv(GL_DEPTH, 0, &far_depth);
    if (!r.peel_layer(gpu, settings, GL_GREATER, previous, result.stats)) break;

    // Blend this layer over everything behind it.
    r.begin_composite(r.main_fbo, r.layer_color[0], r.layer_color[1]);
    for (int mode = 0; mode < 4; ++mode) {
      if (!mode_used[mode]) continue;
      Impl::set_blend(mode);
      r.draw_full_screen(kCompositeLayer, mode);
    }
    gl::Disable(GL_BLEND);
    // The texture units must not keep the layer depth bound while it is the next pass's target.
    gl::ActiveTexture(GL_TEXTURE1);
    gl::BindTexture(GL_TEXTURE_2D, 0);
    previous = target;
  }
  r.end_timed_frame(result, frame.start, "back-to-front peeling");
  return result;
}

}  // namespace lucent
