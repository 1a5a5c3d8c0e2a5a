// Internal: the camera of one frame, relative to the model's origin, shared by the GL passes and the
// CPU depth-complexity rasteriser so both see the same projection.
#pragma once

#include <glm/glm.hpp>

#include "lucent/render.hpp"

namespace lucent::detail {

struct FrameTransform {
  glm::dmat4 view_projection{1.0};     ///< maps positions relative to model.origin to clip space
  glm::dvec3 eye{0.0};                 ///< eye relative to model.origin
  glm::dvec3 forward{0.0, 0.0, -1.0};  ///< unit view direction
  bool orthographic = false;
  ClipPlanes clip;
};

/// Throws std::invalid_argument for a degenerate camera (eye == target, up parallel to the view) or size.
FrameTransform frame_transform(const BspModel& model, const Camera& camera, int width, int height);

}  // namespace lucent::detail
