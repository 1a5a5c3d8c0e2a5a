// Single-pass draws: opaque triangles with depth writes, then translucent triangles in the caller's
// order with depth test on, depth writes off and the blend mode's function (the sorted-draw pipeline
// every engine uses); and the alpha = 1 control, every triangle depth-buffered as if opaque.
#include "renderer_impl.hpp"

namespace lucent {

RenderResult Renderer::draw_sorted(const BspModel& model, const Camera& camera,
                                   const std::vector<uint32_t>& order, const RenderSettings& settings) {
  return impl_->sorted_frame(model, camera, order, settings, nullptr);
}

RenderResult Renderer::Impl::sorted_frame(const BspModel& model, const Camera& camera,
                                          const std::vector<uint32_t>& order, const RenderSettings& settings,
                                          MirrorPass* mirrors) {
  Impl& r = *this;
  const Impl::TimedFrame frame = r.begin_timed_frame(model, camera, settings, mirrors);
  const Impl::GpuModel& gpu = frame.gpu;
  RenderResult result;
  result.stats.triangles = frame.opaque_triangles + order.size() + (mirrors ? mirrors->triangles : 0);
  gl::DepthMask(GL_FALSE);
  gl::Enable(GL_BLEND);
  gl::BlendEquation(GL_FUNC_ADD);
  gl::Uniform1i(r.uniform(false, "u_pass"), kPassBlend);
  r.draw_order(gpu, order, settings, true);
  gl::Disable(GL_BLEND);
  gl::DepthMask(GL_TRUE);
  result.stats.passes = 1;
  r.end_timed_frame(result, frame.start, "sorted draw");
  return result;
}

RenderResult Renderer::draw_depth_buffered(const BspModel& model, const Camera& camera,
                                           const RenderSettings& settings) {
  Impl& r = *impl_;
  const Impl::TimedFrame frame = r.begin_timed_frame(model, camera, settings);
  const Impl::GpuModel& gpu = frame.gpu;
  RenderResult result;
  result.stats.triangles = frame.opaque_triangles + gpu.translucent;
  gl::Uniform1i(r.uniform(false, "u_pass"), kPassDepthBuffered);
  r.draw_model_range(gpu, 0, gpu.translucent, settings, false);
  result.stats.passes = 1;
  r.end_timed_frame(result, frame.start, "depth-buffered draw");
  return result;
}

}  // namespace lucent
