// Internal: the camera of one frame, relative to the model's origin, shared by the GL passes and the
// CPU depth-complexity rasteriser so both see the same projection.
#pragma once

#include <vector>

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

/// fit_clip_planes over the model's bounds and, for each mirror, the bounds' reflections and the
/// mirror's corners (so the reflected scene fits between near and far too).
ClipPlanes fit_clip_planes(const BspModel& model, const Camera& camera, const std::vector<Mirror>& mirrors);

/// Throws std::invalid_argument for a degenerate camera (eye == target, up parallel to the view) or size.
/// With mirrors, near and far fit the reflected scene as well.
FrameTransform frame_transform(const BspModel& model, const Camera& camera, int width, int height,
                               const std::vector<Mirror>& mirrors = {});

/// What a mirror's reflected pass draws with (planar_mirror.cpp): `frame` with the reflection
/// premultiplied (view_projection, eye and forward reflected), and the mirror plane relative to the
/// model origin, positive in front (gl_ClipDistance[0] keeps what is in front).
struct MirrorFrame {
  FrameTransform frame;
  glm::dvec4 clip_plane{0.0, 0.0, 0.0, 1.0};
};
MirrorFrame mirror_frame(const FrameTransform& frame, const Mirror& mirror, const glm::dvec3& origin);

/// The mirror polygon as a model with `scene`'s origin and bounds: a fan of opaque triangles of the
/// mirror's colour, normals the mirror's normal.
BspModel mirror_model(const Mirror& mirror, const BspModel& scene);

/// A projected vertex: window coordinates (y up, pixel centres at +0.5) and depth in [0, 1].
struct ScreenVertex {
  double x, y, z;
};

/// Twice the signed area of (p, q, (x, y)): positive when the point is left of p -> q (y up).
inline double edge_function(const ScreenVertex& p, const ScreenVertex& q, double x, double y) {
  return (q.x - p.x) * (y - p.y) - (q.y - p.y) * (x - p.x);
}

/// Top-left rule for counter-clockwise triangles in y-up window coordinates: a sample exactly on an
/// edge belongs to the triangle when the edge is a left edge (going down) or a top edge (horizontal,
/// going left). A sample on an edge shared by two triangles then belongs to exactly one of them.
inline bool owns_edge(const ScreenVertex& a, const ScreenVertex& b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  return dy < 0 || (dy == 0 && dx < 0);
}

}  // namespace lucent::detail
