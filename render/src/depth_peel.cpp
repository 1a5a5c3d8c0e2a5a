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
  gl::ensure_context();
  Impl& r = *impl_;
  const Impl::GpuModel& gpu = r.upload(model);
  RenderResult result;
  r.resize(settings.width, settings.height);  // allocation is not drawing: keep it out of draw_ms
  gl::Finish();
  const auto start = Clock::now();
  result.stats.triangles = r.begin_frame(model, gpu, camera, settings);

  // Modes present decide how many composite passes a layer needs (one per mode, usually one).
  bool mode_used[4] = {false, false, false, false};
  for (uint32_t t = 0; t < gpu.translucent; ++t) mode_used[r.effective_mode(gpu, t, settings)] = true;

  const float zero[4] = {0, 0, 0, 0};
  const float far_depth = 0.0f;
  GLuint previous = r.main_depth;
  for (int layer = 0; layer < max_layers && gpu.translucent > 0; ++layer) {
    const GLuint target = r.layer_depth[layer & 1];
    gl::BindFramebuffer(GL_FRAMEBUFFER, r.layer_fbo);
    gl::FramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, target, 0);
    gl::DepthMask(GL_TRUE);
    gl::ClearBufferfv(GL_COLOR, 1, zero);  // mode id 0: no fragment here
    gl::ClearBufferfv(GL_DEPTH, 0, &far_depth);
    gl::Enable(GL_DEPTH_TEST);
    gl::DepthFunc(GL_GREATER);
    gl::Disable(GL_BLEND);
    gl::UseProgram(r.program);
    gl::Uniform1i(r.uniform(false, "u_pass"), kPassPeelBack);
    gl::ActiveTexture(GL_TEXTURE1);
    gl::BindTexture(GL_TEXTURE_2D, previous);
    gl::BindVertexArray(gpu.vao);
    gl::BeginQuery(GL_ANY_SAMPLES_PASSED, r.query);
    r.draw_model_range(gpu, 0, gpu.translucent, settings, false);
    gl::EndQuery(GL_ANY_SAMPLES_PASSED);
    result.stats.passes += 1;
    result.stats.triangles += gpu.translucent;
    GLuint any = 0;
    gl::GetQueryObjectuiv(r.query, GL_QUERY_RESULT, &any);
    if (!any) break;

    // Blend this layer over everything behind it.
    gl::BindFramebuffer(GL_FRAMEBUFFER, r.main_fbo);
    gl::Disable(GL_DEPTH_TEST);
    gl::Enable(GL_BLEND);
    gl::BlendEquation(GL_FUNC_ADD);
    gl::ActiveTexture(GL_TEXTURE3);
    gl::BindTexture(GL_TEXTURE_2D, r.layer_color[0]);
    gl::ActiveTexture(GL_TEXTURE4);
    gl::BindTexture(GL_TEXTURE_2D, r.layer_color[1]);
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
  gl::Finish();
  result.stats.draw_ms = ms_since(start);
  gl::check("back-to-front peeling");
  result.image = r.read_back();
  return result;
}

}  // namespace lucent
