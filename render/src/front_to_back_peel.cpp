// Front-to-back depth peeling, after C. Everitt, "Interactive order-independent transparency", NVIDIA
// technical report, 2001.
//
// Pass k keeps per pixel the nearest fragment strictly behind layer k-1 (depth test GL_LESS, the
// previous layer's depth read as a texture) and in front of the opaque depth. Layers are summed with
// the "under" operator in float targets: C += T * P, T *= t, where P is the fragment's premultiplied
// contribution and t its transmittance in the active blend mode (over: P = a*c, t = 1 - a; transmit:
// P = c, t = a*|n.v|; additive: P = a*c, t = 1). A second target tracks coverage and alpha
// transmittance for the alpha channel. Finally colour = C + T * opaque image. Stopping after k layers
// drops what lies behind them, so the image approaches the exact one as k grows.
#include <stdexcept>

#include "renderer_impl.hpp"

namespace lucent {

RenderResult Renderer::peel_front_to_back(const BspModel& model, const Camera& camera,
                                          const RenderSettings& settings, int layers) {
  if (layers < 1) throw std::invalid_argument("peel-front: layers must be at least 1");
  Impl& r = *impl_;
  const Impl::TimedFrame frame = r.begin_timed_frame(model, camera, settings);
  const Impl::GpuModel& gpu = frame.gpu;
  RenderResult result;
  result.stats.triangles = frame.opaque_triangles;
  // Two layer colour targets and two accumulators (RGBA32F), and the two layer depths it alternates between.
  result.stats.gpu_bytes = std::size_t(settings.width) * std::size_t(settings.height) * (4 * 16 + 2 * 4);

  const float identity[4] = {0, 0, 0, 1};  // nothing accumulated, everything transmitted
  gl::BindFramebuffer(GL_FRAMEBUFFER, r.accum_fbo);
  gl::ClearBufferfv(GL_COLOR, 0, identity);
  gl::ClearBufferfv(GL_COLOR, 1, identity);

  const float near_depth = 1.0f;
  GLuint previous = 0;
  for (int layer = 0; layer < layers && gpu.translucent > 0; ++layer) {
    const GLuint target = r.layer_depth[layer & 1];
    r.begin_peel_layer(target, kPassPeelFront);
    gl::ClearBufferfv(GL_COLOR, 0, identity);  // pixels without a fragment add nothing
    gl::ClearBufferfv(GL_COLOR, 1, identity);
    gl::ClearBufferfv(GL_DEPTH, 0, &near_depth);
    gl::Uniform1i(r.uniform(false, "u_has_prev"), previous ? 1 : 0);
    gl::ActiveTexture(GL_TEXTURE2);
    gl::BindTexture(GL_TEXTURE_2D, r.main_depth);
    if (!r.peel_layer(gpu, settings, GL_LESS, previous, result.stats)) break;

    // Under: C += T_dst * P, T_dst *= t (destination alpha holds T).
    r.begin_composite(r.accum_fbo, r.layer_color[0], r.layer_color[1]);
    gl::BlendFuncSeparate(GL_DST_ALPHA, GL_ONE, GL_ZERO, GL_SRC_ALPHA);
    r.draw_full_screen(kCompositeAccumulate, 0);
    gl::Disable(GL_BLEND);
    gl::ActiveTexture(GL_TEXTURE1);
    gl::BindTexture(GL_TEXTURE_2D, 0);
    previous = target;
  }

  r.composite_under_opaque();
  r.end_timed_frame(result, frame.start, "front-to-back peeling");
  return result;
}

void Renderer::Impl::composite_under_opaque() {
  // rgb = C + T * D; alpha = coverage + T_alpha * A, in two masked steps.
  begin_composite(main_fbo, accum_color[0], accum_color[1]);
  gl::ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_FALSE);
  gl::BlendFuncSeparate(GL_ONE, GL_SRC_ALPHA, GL_ZERO, GL_ONE);
  draw_full_screen(kCompositeFinalColor, 0);
  gl::ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_TRUE);
  gl::BlendFuncSeparate(GL_ZERO, GL_ONE, GL_ZERO, GL_SRC_ALPHA);
  draw_full_screen(kCompositeFinalAlphaT, 0);
  gl::BlendFuncSeparate(GL_ZERO, GL_ONE, GL_ONE, GL_ONE);
  draw_full_screen(kCompositeFinalAlphaC, 0);
  gl::ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  gl::Disable(GL_BLEND);
}

}  // namespace lucent
