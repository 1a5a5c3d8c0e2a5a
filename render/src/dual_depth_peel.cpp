// Dual depth peeling, after L. Bavoil and K. Myers, "Order Independent Transparency with Dual Depth
// Peeling", NVIDIA technical report, 2008.
//
// A depth pass first writes (-z, z) of every translucent fragment in front of the opaque depth with
// MAX blending, so each pixel holds its nearest and farthest depth. Each peel pass then reads that pair
// and, again with MAX blending (MIN for transmittances), writes: for fragments strictly between the two,
// (-z, z) for the next pass; for the fragment at the nearest depth, its front-to-back values (P, t,
// coverage, alpha transmittance, as peel_front_to_back uses them); for the fragment at the farthest
// depth, its blend-unit colour and mode (as peel_back_to_front uses them). Fragments outside the pair
// were peeled before and are discarded. After the pass, the back layer is blended over the colour
// accumulated from behind with the sorted draw's blend function, and the front layer is added "under"
// the front-to-back sums; at the end the sums go over the accumulated image. So the result is the one
// exact peeling gives, two layers per pass: L layers take 1 + ceil(L / 2) passes, plus one that finds
// nothing (a GL_ANY_SAMPLES_PASSED query), against L + 1 for peel_back_to_front.
//
// Known limit, as for peel_back_to_front: fragments at exactly equal depth in one pixel peel as one
// layer, their values merged by the MAX blend.
#include <stdexcept>

#include "renderer_impl.hpp"

namespace lucent {

namespace glsl {

const char* const kDualPeel = R"(
void dual_peel(ivec2 px, float z, vec4 m, vec4 f0, vec4 f1) {
  vec2 pair = texelFetch(u_prev_depth, px, 0).rg;
  float nearest = -pair.x, farthest = pair.y;
  if (z < nearest || z > farthest) discard;
  o_color = vec4(-1.0, -1.0, 0.0, 0.0);
  o_extra = vec4(0.0, 0.0, 0.0, 1.0);
  o_extra2 = vec4(0.0, 0.0, 0.0, 1.0);
  o_extra3 = vec4(0.0);
  if (z > nearest && z < farthest) {
    o_color = vec4(-z, z, 0.0, 0.0);
  } else if (z == nearest) {
    o_extra = f0;
    o_extra2 = vec4(f1.r, 0.0, 0.0, f1.a);
  } else {
    o_extra2.g = float(u_mode + 1);
    o_extra3 = m;
  }
}
)";

}  // namespace glsl

void Renderer::Impl::ensure_dual_targets() {
  if (dual_fbo && dual_width == width && dual_height == height) return;
  release_dual_targets();
  for (GLuint& t : dual_color) t = make_texture(GL_RGBA32F, width, height, GL_RGBA, GL_FLOAT);
  gl::GenFramebuffers(1, &dual_fbo);
  gl::BindFramebuffer(GL_FRAMEBUFFER, dual_fbo);
  for (int k = 0; k < 4; ++k)
    gl::FramebufferTexture2D(GL_FRAMEBUFFER, GLenum(GL_COLOR_ATTACHMENT0 + k), GL_TEXTURE_2D,
                             dual_color[k + 1], 0);
  check_framebuffer("dual peeling");
  dual_width = width;
  dual_height = height;
}

void Renderer::Impl::release_dual_targets() {
  if (!dual_fbo) return;
  gl::DeleteFramebuffers(1, &dual_fbo);
  gl::DeleteTextures(5, dual_color);
  dual_fbo = 0;
  for (GLuint& t : dual_color) t = 0;
  dual_width = dual_height = 0;
}

RenderResult Renderer::peel_dual(const BspModel& model, const Camera& camera, const RenderSettings& settings,
                                 int max_passes) {
  if (max_passes < 2) throw std::invalid_argument("peel-dual: max_passes must be at least 2");
  Impl& r = *impl_;
  gl::ensure_context();
  r.resize(settings.width, settings.height);
  r.ensure_dual_targets();
  const Impl::TimedFrame frame = r.begin_timed_frame(model, camera, settings);
  const Impl::GpuModel& gpu = frame.gpu;
  RenderResult result;
  result.stats.triangles = frame.opaque_triangles;
  result.stats.gpu_bytes = std::size_t(settings.width) * std::size_t(settings.height) * 16 * 5;

  const float identity[4] = {0, 0, 0, 1}, no_depth[4] = {-1, -1, 0, 0}, zero[4] = {0, 0, 0, 0};
  gl::BindFramebuffer(GL_FRAMEBUFFER, r.accum_fbo);
  gl::ClearBufferfv(GL_COLOR, 0, identity);
  gl::ClearBufferfv(GL_COLOR, 1, identity);

  // dual_color: [0] and [1] the depth pairs (ping-pong), [2] front (P, t), [3] front alpha and back
  // mode, [4] back colour.
  auto bind_pass = [&](GLuint depth_target, GLsizei buffers) {
    gl::BindFramebuffer(GL_FRAMEBUFFER, r.dual_fbo);
    gl::FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, depth_target, 0);
    const GLenum all[4] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2,
                           GL_COLOR_ATTACHMENT3};
    gl::DrawBuffers(buffers, all);
    gl::ClearBufferfv(GL_COLOR, 0, no_depth);
    if (buffers > 1) {
      gl::ClearBufferfv(GL_COLOR, 1, identity);
      gl::ClearBufferfv(GL_COLOR, 2, identity);
      gl::ClearBufferfv(GL_COLOR, 3, zero);
    }
    gl::Disable(GL_DEPTH_TEST);
    gl::DepthMask(GL_FALSE);
    gl::Enable(GL_BLEND);
    gl::BlendEquation(GL_MAX);
    gl::BlendEquationSeparatei(1, GL_MAX, GL_MIN);
    gl::BlendEquationSeparatei(2, GL_MAX, GL_MIN);
    gl::UseProgram(r.program);
    gl::ActiveTexture(GL_TEXTURE2);
    gl::BindTexture(GL_TEXTURE_2D, r.main_depth);
    gl::BindVertexArray(gpu.vao);
  };

  bool mode_used[4] = {false, false, false, false};
  for (uint32_t t = 0; t < gpu.translucent; ++t) mode_used[r.effective_mode(gpu, t, settings)] = true;

  if (gpu.translucent > 0) {
    bind_pass(r.dual_color[0], 1);
    gl::Uniform1i(r.uniform(false, "u_pass"), kPassDualInit);
    r.draw_model_range(gpu, 0, gpu.translucent, settings, false);
    result.stats.passes += 1;
    result.stats.triangles += gpu.translucent;
  }
  for (int pass = 0; pass + 1 < max_passes && gpu.translucent > 0; ++pass) {
    const GLuint previous = r.dual_color[pass & 1], next = r.dual_color[(pass + 1) & 1];
    bind_pass(next, 4);
    gl::Uniform1i(r.uniform(false, "u_pass"), kPassDualPeel);
    gl::ActiveTexture(GL_TEXTURE1);
    gl::BindTexture(GL_TEXTURE_2D, previous);
    gl::BeginQuery(GL_ANY_SAMPLES_PASSED, r.query);
    r.draw_model_range(gpu, 0, gpu.translucent, settings, false);
    gl::EndQuery(GL_ANY_SAMPLES_PASSED);
    result.stats.passes += 1;
    result.stats.triangles += gpu.translucent;
    GLuint any = 0;
    gl::GetQueryObjectuiv(r.query, GL_QUERY_RESULT, &any);
    if (!any) break;

    // The back layer over what lies behind it; the front layer under the front-to-back sums.
    r.begin_composite(r.main_fbo, r.dual_color[4], r.dual_color[3]);
    for (int mode = 0; mode < 4; ++mode) {
      if (!mode_used[mode]) continue;
      Impl::set_blend(mode);
      r.draw_full_screen(kCompositeDualBack, mode);
    }
    r.begin_composite(r.accum_fbo, r.dual_color[2], r.dual_color[3]);
    gl::BlendFuncSeparate(GL_DST_ALPHA, GL_ONE, GL_ZERO, GL_SRC_ALPHA);
    r.draw_full_screen(kCompositeAccumulate, 0);
    gl::Disable(GL_BLEND);
    // The depth pair just read becomes the next pass's target.
    gl::ActiveTexture(GL_TEXTURE1);
    gl::BindTexture(GL_TEXTURE_2D, 0);
  }
  gl::BlendEquation(GL_FUNC_ADD);
  r.composite_under_opaque();
  r.end_timed_frame(result, frame.start, "dual depth peeling");
  return result;
}

}  // namespace lucent
