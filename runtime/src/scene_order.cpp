// scene_order.cpp — the order among moving models: separating planes of their convex hulls by
// Gilbert's distance algorithm (E. G. Gilbert, "An iterative procedure for computing the minimum of a
// quadratic form on a convex set", SIAM J. Control 4(1), 1966), cached per pair; the cycles of the
// resulting constraints by Tarjan's strongly connected components (R. Tarjan, "Depth-first search and
// linear graph algorithms", SIAM J. Computing 1(2), 1972); the centroid fallback. The rules are in
// lucent/scene_order.hpp.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include "lucent/scene_order.hpp"

namespace lucent {
namespace {

constexpr int kMaxSteps = 64;        // Gilbert steps before a pair is called overlapping
constexpr double kMargin = 0x1p-30;  // required gap, relative to the coordinates' magnitude

double dot3(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// R^T v (R row-major).
void rotate_back(const double r[9], const double v[3], double out[3]) {
  for (int j = 0; j < 3; ++j) out[j] = r[j] * v[0] + r[3 + j] * v[1] + r[6 + j] * v[2];
}

// R v + t.
void to_world(const RigidTransform& t, const double p[3], double out[3]) {
  const double* r = t.rotation;
  for (int i = 0; i < 3; ++i)
    out[i] = r[3 * i] * p[0] + r[3 * i + 1] * p[1] + r[3 * i + 2] * p[2] + t.translation[i];
}

}  // namespace

View view_in_model_frame(const RigidTransform& transform, const View& world) {
  View local = world;
  const double d[3] = {world.eye[0] - transform.translation[0], world.eye[1] - transform.translation[1],
                       world.eye[2] - transform.translation[2]};
  rotate_back(transform.rotation, d, local.eye);
  rotate_back(transform.rotation, world.direction, local.direction);
  return local;
}

SceneOrder::SceneOrder(std::vector<const BspModel*> models) {
  models_.resize(models.size());
  for (std::size_t i = 0; i < models.size(); ++i) {
    const BspModel* bm = models[i];
    if (bm == nullptr) throw std::invalid_argument("SceneOrder: model " + std::to_string(i) + " is null");
    if (bm->translucent_triangles == 0 || 3 * std::size_t(bm->translucent_triangles) > bm->indices.size())
      throw std::invalid_argument("SceneOrder: model " + std::to_string(i) + " has no translucent triangles");
    Model& m = models_[i];
    m.model = bm;
    std::vector<uint8_t> used(bm->vertex_count(), 0);
    double area_sum = 0, c[3] = {0, 0, 0};
    for (std::size_t t = 0; t < bm->translucent_triangles; ++t) {
      double p[3][3];
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = bm->indices[3 * t + k];
        if (v >= used.size()) throw std::invalid_argument("SceneOrder: a vertex index is out of range");
        world_position(*bm, v, p[k]);
        if (!used[v]) {
          used[v] = 1;
          m.local.insert(m.local.end(), p[k], p[k] + 3);
          m.local_radius = std::max(m.local_radius, std::sqrt(dot3(p[k], p[k])));
        }
      }
      const double u[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
      const double w[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
      const double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
      const double area = std::sqrt(dot3(n, n));
      area_sum += area;
      for (int k = 0; k < 3; ++k) c[k] += area * (p[0][k] + p[1][k] + p[2][k]) / 3;
    }
    for (int k = 0; k < 3; ++k) m.local_centroid[k] = area_sum > 0 ? c[k] / area_sum : m.local[k];
  }
  pairs_.assign(models_.size() * models_.size(), Pair{});
}

void SceneOrder::set_transform(std::size_t model, const RigidTransform& transform) {
  Model& m = models_.at(model);
  const double* r = transform.rotation;
  for (double v : transform.rotation)
    if (!std::isfinite(v)) throw std::invalid_argument("SceneOrder: the rotation is not finite");
  for (double v : transform.translation)
    if (!std::isfinite(v)) throw std::invalid_argument("SceneOrder: the translation is not finite");
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double e = r[3 * i] * r[3 * j] + r[3 * i + 1] * r[3 * j + 1] + r[3 * i + 2] * r[3 * j + 2];
      if (std::fabs(e - (i == j ? 1.0 : 0.0)) > 1e-9)
        throw std::invalid_argument("SceneOrder: the rotation is not orthonormal");
    }
  const double det = r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) +
                     r[2] * (r[3] * r[7] - r[4] * r[6]);
  if (det < 0) throw std::invalid_argument("SceneOrder: the rotation is a reflection (determinant -1)");
  m.transform = transform;
  m.moved = true;
}

// The vertex of m's hull farthest along world_dir (world coordinates) and its value world_dir . p.
void SceneOrder::support(const Model& m, const double world_dir[3], double out_point[3], double& out_value) {
  ++support_passes_;
  double local_dir[3];
  rotate_back(m.transform.rotation, world_dir, local_dir);
  const double* best = m.local.data();
  double best_value = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < m.local.size(); i += 3) {
    const double v = dot3(&m.local[i], local_dir);
    if (v > best_value) {
      best_value = v;
      best = &m.local[i];
    }
  }
  to_world(m.transform, best, out_point);
  out_value = dot3(out_point, world_dir);
}

// Gilbert's algorithm on the Minkowski difference A - B, from the cached direction: x approaches the
// point of A - B nearest the origin; any x with min_a x.a - max_b x.b above the margin separates.
void SceneOrder::separate(std::size_t a, std::size_t b, Pair& pair) {
  const Model& ma = models_[a];
  const Model& mb = models_[b];
  const double scale = std::sqrt(dot3(ma.transform.translation, ma.transform.translation)) + ma.local_radius +
                       std::sqrt(dot3(mb.transform.translation, mb.transform.translation)) + mb.local_radius;
  const double margin = kMargin * scale;
  double x[3] = {1, 0, 0};
  if (dot3(pair.direction, pair.direction) > 0) {
    std::copy(pair.direction, pair.direction + 3, x);
  } else {
    double ca[3], cb[3];
    to_world(ma.transform, ma.local_centroid, ca);
    to_world(mb.transform, mb.local_centroid, cb);
    for (int k = 0; k < 3; ++k) x[k] = ca[k] - cb[k];
    if (dot3(x, x) == 0) x[0] = 1;
  }
  pair.separated = false;
  for (int step = 0; step < kMaxSteps; ++step) {
    const double length = std::sqrt(dot3(x, x));
    if (!(length > margin)) break;  // the origin is (nearly) in A - B: they overlap or touch
    const double minus_x[3] = {-x[0], -x[1], -x[2]};
    double pa[3], pb[3], va, vb;
    support(ma, minus_x, pa, va);  // va = -min_a x.a
    support(mb, x, pb, vb);        // vb = max_b x.b
    const double gap = (-va - vb) / length;
    if (gap > margin) {
      pair.separated = true;
      for (int k = 0; k < 3; ++k) pair.normal[k] = x[k] / length;
      pair.offset = 0.5 * (-va + vb) / length;
      std::copy(x, x + 3, pair.direction);
      return;
    }
    // The point of the segment [x, s], s = pa - pb, nearest the origin.
    const double d[3] = {pa[0] - pb[0] - x[0], pa[1] - pb[1] - x[1], pa[2] - pb[2] - x[2]};
    const double dd = dot3(d, d);
    if (!(dd > 0)) break;
    const double lambda = std::min(1.0, -dot3(x, d) / dd);
    if (!(lambda > 0)) break;  // x is the nearest point already: the gap is below the margin
    for (int k = 0; k < 3; ++k) x[k] += lambda * d[k];
  }
  std::fill(pair.direction, pair.direction + 3, 0.0);  // start from the centroids next time
}

bool SceneOrder::separating_plane(std::size_t a, std::size_t b, double plane[4]) const {
  const std::size_t n = models_.size();
  if (a >= n || b >= n || a == b) throw std::out_of_range("SceneOrder::separating_plane: bad model index");
  const Pair& pair = pairs_[std::min(a, b) * n + std::max(a, b)];
  if (!pair.valid || !pair.separated) return false;
  const double sign = a < b ? 1.0 : -1.0;  // the pair's normal points toward its first model
  for (int k = 0; k < 3; ++k) plane[k] = sign * pair.normal[k];
  plane[3] = -sign * pair.offset;
  return true;
}

const SceneOrderResult& SceneOrder::order(const View& view) {
  const std::size_t n = models_.size();
  support_passes_ = 0;
  result_.models.clear();
  result_.overlapping.clear();
  result_.cycles.clear();
  after_.assign(n, {});
  depth_.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    double c[3];
    to_world(models_[i].transform, models_[i].local_centroid, c);
    if (view.orthographic) {
      depth_[i] = dot3(c, view.direction);
    } else {
      const double d[3] = {c[0] - view.eye[0], c[1] - view.eye[1], c[2] - view.eye[2]};
      depth_[i] = dot3(d, d);
    }
  }
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      Pair& pair = pairs_[a * n + b];
      if (!pair.valid || models_[a].moved || models_[b].moved) {
        separate(a, b, pair);
        pair.valid = true;
      }
      if (!pair.separated) {
        result_.overlapping.push_back({uint32_t(a), uint32_t(b)});
        continue;
      }
      // a is on the positive side. The eye on a's side: b is farther, so b before a.
      const double s =
          view.orthographic ? -dot3(pair.normal, view.direction) : dot3(pair.normal, view.eye) - pair.offset;
      if (s > 0) after_[b].push_back(uint32_t(a));
      if (s < 0) after_[a].push_back(uint32_t(b));
    }
  for (Model& m : models_) m.moved = false;

  // Tarjan's strongly connected components (recursion depth at most the model count).
  component_.assign(n, -1);
  std::vector<int32_t> index(n, -1), low(n, 0);
  std::vector<uint32_t> stack;
  std::vector<uint8_t> on_stack(n, 0);
  int32_t counter = 0, components = 0;
  std::function<void(uint32_t)> connect = [&](uint32_t v) {
    index[v] = low[v] = counter++;
    stack.push_back(v);
    on_stack[v] = 1;
    for (uint32_t w : after_[v]) {
      if (index[w] < 0) {
        connect(w);
        low[v] = std::min(low[v], low[w]);
      } else if (on_stack[w]) {
        low[v] = std::min(low[v], index[w]);
      }
    }
    if (low[v] == index[v]) {
      uint32_t w;
      do {
        w = stack.back();
        stack.pop_back();
        on_stack[w] = 0;
        component_[w] = components;
      } while (w != v);
      ++components;
    }
  };
  for (uint32_t v = 0; v < n; ++v)
    if (index[v] < 0) connect(v);

  // Members of each component, far to near by centroid; the components' constraints.
  std::vector<std::vector<uint32_t>> members(static_cast<std::size_t>(components));
  for (uint32_t v = 0; v < n; ++v) members[std::size_t(component_[v])].push_back(v);
  std::vector<int32_t> pending(members.size(), 0);
  for (uint32_t v = 0; v < n; ++v)
    for (uint32_t w : after_[v])
      if (component_[v] != component_[w]) ++pending[std::size_t(component_[w])];
  auto farther = [&](uint32_t u, uint32_t v) {
    return depth_[u] != depth_[v] ? depth_[u] > depth_[v] : u < v;
  };
  for (auto& m : members) {
    std::sort(m.begin(), m.end(), farther);
    if (m.size() > 1) {
      std::vector<uint32_t> cycle = m;
      std::sort(cycle.begin(), cycle.end());
      result_.cycles.push_back(std::move(cycle));
    }
  }
  std::sort(result_.cycles.begin(), result_.cycles.end());
  // Kahn's order of the components, the free one with the farthest first member first.
  std::vector<uint8_t> done(members.size(), 0);
  for (std::size_t emitted = 0; emitted < members.size(); ++emitted) {
    std::size_t best = members.size();
    for (std::size_t c = 0; c < members.size(); ++c)
      if (!done[c] && pending[c] == 0 && (best == members.size() || farther(members[c][0], members[best][0])))
        best = c;
    done[best] = 1;
    for (uint32_t v : members[best]) {
      result_.models.push_back(v);
      for (uint32_t w : after_[v])
        if (std::size_t(component_[w]) != best) --pending[std::size_t(component_[w])];
    }
  }
  return result_;
}

}  // namespace lucent
