// baseline_sort.cpp — the orders engines use instead of a BSP: submission order, objects sorted by
// depth, and triangles sorted by centroid depth every frame. None is correct in general (cyclic overlap
// and intersecting triangles have no depth order); the project measures how wrong they are.
//
// All three are deterministic: equal depths are broken by id, and std::sort sees a strict weak order
// (NaN depths, from a NaN eye, count as nearest). Depths are computed relative to the model origin,
// where the float positions live, so far-from-origin scenes keep their precision. Scratch buffers are
// thread_local and only grow: no heap allocation per call in steady state.

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "lucent/runtime.hpp"

namespace lucent {
namespace {

struct DepthKey {
  double depth;  // larger is farther
  uint32_t id;
};

bool farther_first(const DepthKey& a, const DepthKey& b) {
  return a.depth > b.depth || (a.depth == b.depth && a.id < b.id);
}

// Depth of a point given relative to the model origin.
class DepthOf {
 public:
  DepthOf(const BspModel& model, const View& view) : ortho_(view.orthographic) {
    for (int k = 0; k < 3; ++k) {
      eye_[k] = view.eye[k] - model.origin[k];
      dir_[k] = view.direction[k];  // a constant offset dot(origin, dir) does not change the order
    }
  }
  double operator()(const double p[3]) const {
    double d;
    if (ortho_) {
      d = p[0] * dir_[0] + p[1] * dir_[1] + p[2] * dir_[2];
    } else {
      const double x = p[0] - eye_[0], y = p[1] - eye_[1], z = p[2] - eye_[2];
      d = std::sqrt(x * x + y * y + z * z);
    }
    return std::isnan(d) ? -std::numeric_limits<double>::infinity() : d;
  }

 private:
  bool ortho_;
  double eye_[3];
  double dir_[3];
};

struct TriangleGeometry {
  double centroid[3];
  double area;
};

void corners(const BspModel& m, uint32_t t, double v[3][3]) {
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) v[i][k] = m.positions[3 * static_cast<std::size_t>(m.indices[3 * t + i]) + k];
}

void centroid(const double v[3][3], double out[3]) {
  for (int k = 0; k < 3; ++k) out[k] = (v[0][k] + v[1][k] + v[2][k]) / 3.0;
}

TriangleGeometry triangle_geometry(const BspModel& m, uint32_t t) {
  double v[3][3];
  corners(m, t, v);
  TriangleGeometry g;
  centroid(v, g.centroid);
  const double a[3] = {v[1][0] - v[0][0], v[1][1] - v[0][1], v[1][2] - v[0][2]};
  const double b[3] = {v[2][0] - v[0][0], v[2][1] - v[0][1], v[2][2] - v[0][2]};
  const double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  g.area = 0.5 * std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
  return g;
}

// Translucent triangles by triangle_source, ties by id: the order they were submitted in.
void submission_order(const BspModel& m, std::vector<uint32_t>& out) {
  out.resize(m.translucent_triangles);
  for (uint32_t t = 0; t < m.translucent_triangles; ++t) out[t] = t;
  const auto& src = m.triangle_source;
  auto before = [&src](uint32_t a, uint32_t b) { return src[a] < src[b] || (src[a] == src[b] && a < b); };
  if (!std::is_sorted(out.begin(), out.end(), before)) std::sort(out.begin(), out.end(), before);
}

struct ObjectAccumulator {
  double weighted[3];  // sum of area * centroid
  double area;
  double plain[3];  // sum of centroids, for objects whose triangles all have zero area
  uint32_t count;
};

void object_order(const BspModel& m, const View& view, std::vector<uint32_t>& out) {
  thread_local std::vector<ObjectAccumulator> acc;
  thread_local std::vector<DepthKey> keys;
  thread_local std::vector<uint32_t> start;  // per object rank: first output slot
  thread_local std::vector<uint32_t> submitted;
  const std::size_t objects = m.objects.size();

  acc.assign(objects, ObjectAccumulator{{0, 0, 0}, 0, {0, 0, 0}, 0});
  for (uint32_t t = 0; t < m.translucent_triangles; ++t) {
    const TriangleGeometry g = triangle_geometry(m, t);
    ObjectAccumulator& a = acc[m.triangle_object[t]];
    for (int k = 0; k < 3; ++k) {
      a.weighted[k] += g.area * g.centroid[k];
      a.plain[k] += g.centroid[k];
    }
    a.area += g.area;
    ++a.count;
  }

  const DepthOf depth_of(m, view);
  keys.clear();
  for (uint32_t o = 0; o < objects; ++o) {
    const ObjectAccumulator& a = acc[o];
    if (a.count == 0) continue;
    double c[3];
    for (int k = 0; k < 3; ++k) c[k] = a.area > 0 ? a.weighted[k] / a.area : a.plain[k] / a.count;
    keys.push_back({depth_of(c), o});
  }
  std::sort(keys.begin(), keys.end(), farther_first);

  // Counting sort of the submission order by object rank: stable, so each object keeps submission order.
  start.assign(objects, 0);
  uint32_t slot = 0;
  for (const DepthKey& k : keys) {
    start[k.id] = slot;
    slot += acc[k.id].count;
  }
  submission_order(m, submitted);
  out.resize(submitted.size());
  for (uint32_t t : submitted) out[start[m.triangle_object[t]]++] = t;
}

}  // namespace

namespace detail {

// The triangle order on a subset (traversal.cpp, unresolved nodes): ids[0, count) far to near by
// centroid depth, ties by id. Needs the model's positions.
void sort_by_centroid_depth(const BspModel& m, const View& view, uint32_t* ids, std::size_t count) {
  thread_local std::vector<DepthKey> keys;
  const DepthOf depth_of(m, view);
  keys.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    double v[3][3], c[3];
    corners(m, ids[i], v);
    centroid(v, c);
    keys[i] = {depth_of(c), ids[i]};
  }
  std::sort(keys.begin(), keys.end(), farther_first);
  for (std::size_t i = 0; i < count; ++i) ids[i] = keys[i].id;
}

}  // namespace detail

void baseline_back_to_front(const BspModel& model, const View& view, OrderMethod method,
                            std::vector<uint32_t>& out) {
  // A MappedLbsp's model has no vertex arrays; the depth keys below would read past them.
  if (method != OrderMethod::Unsorted && method != OrderMethod::Bsp && model.positions.empty() &&
      model.triangle_count() > 0)
    throw std::invalid_argument(std::string("baseline_back_to_front: ") + order_method_name(method) +
                                " order needs the model's vertex positions, and it has none");
  switch (method) {
    case OrderMethod::Unsorted:
      submission_order(model, out);
      return;
    case OrderMethod::Object:
      object_order(model, view, out);
      return;
    case OrderMethod::Triangle:
      // The centroid only: the area (a cross product and a square root) is for object_order.
      out.resize(model.translucent_triangles);
      for (uint32_t t = 0; t < model.translucent_triangles; ++t) out[t] = t;
      detail::sort_by_centroid_depth(model, view, out.data(), out.size());
      return;
    case OrderMethod::Bsp:
      break;
  }
  throw std::invalid_argument(std::string("baseline_back_to_front: not a baseline order: ") +
                              order_method_name(method));
}

}  // namespace lucent
