// Camera paths around and through a model for the frame-to-frame tests and benchmarks: an orbit
// around the centre of the bounds and a walk along their diagonal. Perspective views in the model's
// world frame.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "lucent/runtime.hpp"

namespace lucent::test {

struct OrbitPath {
  int frames = 361;
  double degrees_per_frame = 1.0;
  double radius = 1.5;  // times the diagonal of the bounds
  double height = 0.3;  // eye above the centre, times the orbit's radius
};

// Eyes on a horizontal circle around the centre of the bounds, starting on +x.
inline std::vector<View> orbit_views(const BspModel& m, const OrbitPath& path) {
  double c[3], d[3];
  for (int k = 0; k < 3; ++k) {
    c[k] = 0.5 * (m.bounds_min[k] + m.bounds_max[k]);
    d[k] = m.bounds_max[k] - m.bounds_min[k];
  }
  const double r = path.radius * std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  std::vector<View> views;
  for (int f = 0; f < path.frames; ++f) {
    const double a = f * path.degrees_per_frame * 3.14159265358979323846 / 180;
    View v;
    v.eye[0] = c[0] + r * std::cos(a);
    v.eye[1] = c[1] + path.height * r;
    v.eye[2] = c[2] + r * std::sin(a);
    views.push_back(v);
  }
  return views;
}

// Eyes along the diagonal of the bounds, min + t (max - min) for t from `from` to `to`: with the
// defaults, from outside through the model to outside.
inline std::vector<View> walk_views(const BspModel& m, int frames, double from = -0.2, double to = 1.2) {
  std::vector<View> views;
  for (int f = 0; f < frames; ++f) {
    const double t = from + (to - from) * f / std::max(frames - 1, 1);
    View v;
    for (int k = 0; k < 3; ++k) v.eye[k] = m.bounds_min[k] + t * (m.bounds_max[k] - m.bounds_min[k]);
    views.push_back(v);
  }
  return views;
}

}  // namespace lucent::test
