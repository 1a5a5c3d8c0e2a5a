// Weighted blended order-independent transparency, after M. McGuire and L. Bavoil, "Weighted Blended
// Order-Independent Transparency", Journal of Computer Graphics Techniques 2(2), 2013.
//
// One geometry pass, no sorting: every translucent fragment in front of the opaque depth adds
// (w P, w alpha) to one float target and multiplies its transmittance t into the alpha of a second
// (P, t, alpha = 1 - t: the front-to-back values of peel_front_to_back, so every blend mode has them);
// additive fragments, which are order independent, add P to the second target's colour instead. The
// composite pass forms C = (sum w P / sum w alpha) (1 - prod t) + additive sum, T = prod t, and puts it
// over the opaque image as front-to-back peeling does (the alpha channel treats 1 - t as coverage).
// The result is exact for one layer per pixel and for layers of one colour; elsewhere the weight
// stands in for the order, so it is an approximation whose error depends on the scene.
//
// The weight is the paper's for view-space depth: w(z, alpha) = alpha * clamp(10 / (1e-5 + (|z| / 5)^2
// + (|z| / 200)^6), 1e-2, 3e3), |z| the distance along the view axis in scene units. The constants 5
// and 200 are scene units, so the weight (and the image) changes when a scene is scaled: a scene drawn
// at 100 times its size, camera scaled alike, gives a different picture where the exact methods give
// the same one (tests/render/methods_test.cpp shows it).
#include "renderer_impl.hpp"

namespace lucent {

namespace glsl {

const char* const kWboitAccumulate = R"(
void wboit_accumulate(vec4 f0, bool additive) {
  if (additive) { o_color = vec4(0.0); o_extra = vec4(f0.rgb, 1.0); return; }
  float d = abs(dot(v_position - u_eye, u_forward));
  float alpha = 1.0 - f0.a;
  float w = alpha * clamp(10.0 / (1e-5 + pow(d / 5.0, 2.0) + pow(d / 200.0, 6.0)), 1e-2, 3e3);
  o_color = vec4(f0.rgb * w, alpha * w);
  o_extra = vec4(0.0, 0.0, 0.0, f0.a);
}
)";

}  // namespace glsl

RenderResult Renderer::weighted_blended(const BspModel& model, const Camera& camera,
                                        const RenderSettings& settings) {
  Impl& r = *impl_;
  const Impl::TimedFrame frame = r.begin_timed_frame(model, camera, settings);
  const Impl::GpuModel& gpu = frame.gpu;
  RenderResult result;
  result.stats.triangles = frame.opaque_triangles + gpu.translucent;

  const float zero[4] = {0, 0, 0, 0}, transmit_all[4] = {0, 0, 0, 1};
  gl::BindFramebuffer(GL_FRAMEBUFFER, r.layer_fbo);
  gl::ClearBufferfv(GL_COLOR, 0, zero);
  gl::ClearBufferfv(GL_COLOR, 1, transmit_all);
  if (gpu.translucent > 0) {
    gl::Disable(GL_DEPTH_TEST);
    gl::DepthMask(GL_FALSE);
    gl::Enable(GL_BLEND);
    gl::BlendEquation(GL_FUNC_ADD);
    gl::BlendFuncSeparatei(0, GL_ONE, GL_ONE, GL_ONE, GL_ONE);
    gl::BlendFuncSeparatei(1, GL_ONE, GL_ONE, GL_ZERO, GL_SRC_ALPHA);
    gl::UseProgram(r.program);
    gl::Uniform1i(r.uniform(false, "u_pass"), kPassWboit);
    gl::ActiveTexture(GL_TEXTURE2);
    gl::BindTexture(GL_TEXTURE_2D, r.main_depth);
    gl::BindVertexArray(gpu.vao);
    r.draw_model_range(gpu, 0, gpu.translucent, settings, false);
    gl::Disable(GL_BLEND);
    gl::DepthMask(GL_TRUE);
  }
  result.stats.passes = 1;

  r.begin_composite(r.accum_fbo, r.layer_color[0], r.layer_color[1]);
  gl::Disable(GL_BLEND);
  r.draw_full_screen(kCompositeWboit, 0);
  r.composite_under_opaque();
  result.stats.gpu_bytes = std::size_t(settings.width) * std::size_t(settings.height) * 32;
  r.end_timed_frame(result, frame.start, "weighted blended OIT");
  return result;
}

}  // namespace lucent
