// Single-pass draws: opaque triangles with depth writes, then translucent triangles in the caller's
// order with depth test on, depth writes off and the blend mode's function (the sorted-draw pipeline
// every engine uses); and the alpha = 1 control, every triangle depth-buffered as if opaque.
#include "renderer_impl.hpp"

namespace lucent {

RenderResult Renderer::draw_sorted(const BspModel& model, const Camera& camera, const std::vector<uint32_t>& order,
                                   const RenderSettings& settings) {
  gl::ensure_context();
  Impl& r = *impl_;
  const Impl::GpuModel& gpu = r.upload(model);
  RenderResult result;
  r.resize(settings.width, settings.height);  // allocation is not drawing: keep it out of draw_ms
  gl::Finish();
  const auto start = Clock::now();
  result.stats.triangles = r.begin_frame(model, gpu, camera, settings) + order.size();
  gl::DepthMask(GL_FALSE);
  gl::Enable(GL_BLEND);
  gl::BlendEquation(GL_FUNC_ADD);
  gl::Uniform1i(r.uniform(false, "u_pass"), kPassBlend);
  r.draw_order(gpu, order, settings, true);
  gl::Disable(GL_BLEND);
  gl::DepthMask(GL_TRUE);
  gl::Finish();
  result.stats.draw_ms = ms_since(start);
  result.stats.passes = 1;
  gl::check("sorted draw");
  result.image = r.read_back();
  return result;
}

RenderResult Renderer::draw_depth_buffered(const BspModel& model, const Camera& camera,
                                           const RenderSettings& settings) {
  gl::ensure_context();
  Impl& r = *impl_;
  const Impl::GpuModel& gpu = r.upload(model);
  RenderResult result;
  r.resize(settings.width, settings.height);  // allocation is not drawing: keep it out of draw_ms
  gl::Finish();
  const auto start = Clock::now();
  result.stats.triangles = r.begin_frame(model, gpu, camera, settings) + gpu.translucent;
  gl::Uniform1i(r.uniform(false, "u_pass"), kPassDepthBuffered);
  r.draw_model_range(gpu, 0, gpu.translucent, settings, false);
  gl::Finish();
  result.stats.draw_ms = ms_since(start);
  result.stats.passes = 1;
  gl::check("depth-buffered draw");
  result.image = r.read_back();
  return result;
}

}  // namespace lucent
