// Camera matrices and near/far fitting. Everything is computed in double relative to the model's
// origin, so far-from-origin scenes keep their precision when the matrix becomes float.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <glm/gtc/matrix_transform.hpp>

#include "frame.hpp"

namespace lucent {

namespace {

glm::dvec3 forward_of(const Camera& camera) {
  const glm::dvec3 d = camera.target - camera.eye;
  const double length = glm::length(d);
  if (!(length > 0.0) || !std::isfinite(length))
    throw std::invalid_argument("camera '" + camera.name + "': eye and target coincide or are not finite");
  return d / length;
}

}  // namespace

View view_of(const Camera& camera) {
  View view;
  const glm::dvec3 f = forward_of(camera);
  for (int k = 0; k < 3; ++k) {
    view.eye[k] = camera.eye[k];
    view.direction[k] = f[k];
  }
  view.orthographic = camera.orthographic;
  return view;
}

ClipPlanes fit_clip_planes(const BspModel& model, const Camera& camera) {
  return detail::fit_clip_planes(model, camera, {});
}

namespace detail {

ClipPlanes fit_clip_planes(const BspModel& model, const Camera& camera, const std::vector<Mirror>& mirrors) {
  const glm::dvec3 f = forward_of(camera);
  double lo = 0.0, hi = 0.0;
  bool first = true;
  auto add = [&](const glm::dvec3& p) {
    const double d = glm::dot(p - camera.eye, f);
    lo = first ? d : std::min(lo, d);
    hi = first ? d : std::max(hi, d);
    first = false;
  };
  for (int corner = 0; corner < 8; ++corner) {
    const glm::dvec3 p((corner & 1) ? model.bounds_max[0] : model.bounds_min[0],
                       (corner & 2) ? model.bounds_max[1] : model.bounds_min[1],
                       (corner & 4) ? model.bounds_max[2] : model.bounds_min[2]);
    add(p);
    // The reflected scene is seen through the mirror: its bounds' images must fit too.
    for (const Mirror& m : mirrors) add(glm::dvec3(reflection_matrix(m) * glm::dvec4(p, 1.0)));
  }
  for (const Mirror& m : mirrors)
    for (const glm::dvec3& p : m.polygon) add(p);
  ClipPlanes clip;
  const double extent = std::max(hi - lo, 1e-9 * std::max(1.0, std::abs(hi)));
  if (camera.orthographic) {
    clip.near_plane = lo - 0.01 * extent;
    clip.far_plane = hi + 0.01 * extent;
  } else {
    clip.far_plane = std::max(hi + 0.01 * extent, 1e-6);
    // The floor keeps float depth usable when the eye is inside the bounds.
    clip.near_plane = std::max(lo - 0.01 * extent, clip.far_plane * 1e-4);
  }
  return clip;
}

FrameTransform frame_transform(const BspModel& model, const Camera& camera, int width, int height,
                               const std::vector<Mirror>& mirrors) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("render: image size must be positive");
  FrameTransform t;
  t.forward = forward_of(camera);
  const glm::dvec3 up = camera.up;
  if (!(glm::length(glm::cross(t.forward, up)) > 1e-12 * glm::length(up)))
    throw std::invalid_argument("camera '" + camera.name + "': up is parallel to the view direction");
  const glm::dvec3 origin(model.origin[0], model.origin[1], model.origin[2]);
  t.eye = camera.eye - origin;
  t.orthographic = camera.orthographic;
  t.clip = fit_clip_planes(model, camera, mirrors);
  const glm::dmat4 view = glm::lookAt(t.eye, t.eye + t.forward, up);
  const double aspect = double(width) / double(height);
  const double fov = glm::radians(camera.fov_deg);
  glm::dmat4 projection;
  if (camera.orthographic) {
    const double half_h = glm::length(camera.target - camera.eye) * std::tan(0.5 * fov);
    const double half_w = half_h * aspect;
    projection = glm::ortho(-half_w, half_w, -half_h, half_h, t.clip.near_plane, t.clip.far_plane);
  } else {
    projection = glm::perspective(fov, aspect, t.clip.near_plane, t.clip.far_plane);
  }
  t.view_projection = projection * view;
  return t;
}

}  // namespace detail
}  // namespace lucent
