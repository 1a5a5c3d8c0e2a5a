// Coverage defects: cracks and double coverage that splitting introduced, measured by rasterising the
// unsplit input and the split model with the same camera and comparing, per pixel, how many translucent
// triangles cover its centre. Where the fragments tile their input triangles, the counts agree at every
// pixel: shared edges with bit-identical end points are sampled once (the fill rule), so only a fragment
// missing, overlapping another, or an edge whose end points do not match its neighbour's (a T-junction,
// a split point rounded off its edge) changes a count.
//
// The GPU count draws every translucent triangle flat with additive blending of the constant 1/255 (red
// channel, alpha 1), so each pixel's red value is its layer count, exact up to 254; opaque triangles
// are drawn black with depth writes and hide the same pixels in both images. The GPU snaps vertices to
// its sub-pixel grid, which moves an edge through a new vertex off the original edge by up to that
// grid step: the GPU count is what a viewer sees, but it is noisy at that scale (it disagrees with the
// exact sampling on the unsplit input itself), so the defect count proper comes from the ideal
// rasteriser of depth_complexity(), in double without snapping.
#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "lucent/render.hpp"

namespace lucent {

namespace {

constexpr BlendMode kCountMode = BlendMode::Additive;

// The model with every translucent object a flat 1/255 grey (opaque ones black), no vertex colours and
// no textures; geometry untouched, so the rasteriser sees exactly the same triangles.
BspModel counting_model(const BspModel& model) {
  BspModel m;
  m.origin[0] = model.origin[0];
  m.origin[1] = model.origin[1];
  m.origin[2] = model.origin[2];
  std::copy(model.bounds_min, model.bounds_min + 3, m.bounds_min);
  std::copy(model.bounds_max, model.bounds_max + 3, m.bounds_max);
  m.positions = model.positions;
  m.indices = model.indices;
  m.triangle_object = model.triangle_object;
  m.triangle_source = model.triangle_source;
  m.translucent_triangles = model.translucent_triangles;
  m.objects = model.objects;
  for (BspObject& o : m.objects) {
    const float c = o.translucent ? 1.0f / 255.0f : 0.0f;
    o.base_rgba[0] = o.base_rgba[1] = o.base_rgba[2] = c;
    o.base_rgba[3] = 1.0f;
    o.blend = uint8_t(kCountMode);
    o.texture.clear();
  }
  return m;
}

}  // namespace

std::vector<uint8_t> coverage_counts(Renderer& renderer, const BspModel& model, const Camera& camera,
                                     const RenderSettings& settings) {
  RenderSettings s;
  s.width = settings.width;
  s.height = settings.height;
  s.shading = Shading::Flat;
  s.blend = int(kCountMode);
  for (float& c : s.background) c = 0.0f;
  const BspModel counting = counting_model(model);
  std::vector<uint32_t> order(counting.translucent_triangles);
  std::iota(order.begin(), order.end(), 0u);  // additive blending: any order gives the same sums
  const RenderResult r = renderer.draw_sorted(counting, camera, order, s);
  std::vector<uint8_t> counts(std::size_t(r.image.width) * std::size_t(r.image.height));
  for (std::size_t i = 0; i < counts.size(); ++i) counts[i] = r.image.rgba[4 * i];
  return counts;
}

CoverageDefects coverage_defects(Renderer& renderer, const BspModel& reference, const BspModel& model,
                                 const Camera& camera, const RenderSettings& settings,
                                 std::vector<int>* difference) {
  std::vector<uint32_t> want, got;
  depth_complexity(reference, camera, settings, &want);
  depth_complexity(model, camera, settings, &got);
  const std::vector<uint8_t> gpu_want = coverage_counts(renderer, reference, camera, settings);
  const std::vector<uint8_t> gpu_got = coverage_counts(renderer, model, camera, settings);
  CoverageDefects d;
  if (difference) difference->assign(want.size(), 0);
  for (std::size_t i = 0; i < want.size(); ++i) {
    d.max_layers = std::max({d.max_layers, int(want[i]), int(got[i])});
    if (gpu_want[i] == 255 || gpu_got[i] == 255) ++d.pixels_saturated;
    d.gpu_pixels_differing += gpu_want[i] != gpu_got[i];
    d.gpu_reference_noise += gpu_want[i] != std::min(want[i], 255u);
    if (want[i] > 0 || got[i] > 0) ++d.pixels_covered;
    if (want[i] == got[i]) continue;
    ++d.pixels_differing;
    ++(got[i] < want[i] ? d.pixels_fewer : d.pixels_more);
    if (difference) (*difference)[i] = int(got[i]) - int(want[i]);
  }
  return d;
}

}  // namespace lucent
