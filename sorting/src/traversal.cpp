// traversal.cpp — back-to-front order from a BSP tree (Fuchs, Kedem, Naylor 1980, "On visible surface
// generation by a priori tree structures").
//
// At each node the viewer is on one side of the plane; everything on the other side cannot cover
// anything on the viewer's side, so the far subtree is drawn first, then the node's coplanar triangles,
// then the near subtree. Perspective: the side of the eye point. Orthographic: the eye is at infinity
// opposite the view direction, so the side is the sign of -n.dir. On the plane either order is correct;
// this code then takes the "behind" order.
//
// The side is decided exactly for the true plane through the node's plane_points (three input points),
// not for the rounded unit plane: an eye a few ulps off a plane (an eye at a mesh vertex, where two
// triangles are coplanar only before rounding) must not be put on the wrong side. A double evaluation
// with a proven error bound decides almost always; robust_orient3d's exact predicate does the rest.
// Models whose nodes have no plane_points (all zero; hand-made ones) use the rounded plane as before.
//
// Trees can be 10^5-10^6 levels deep, so the walk uses an explicit stack (a thread_local vector that
// only grows: no heap allocation per call once it has reached the tree's depth). The output vector's
// capacity is reused likewise.

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "lucent/runtime.hpp"
#include "robust_orient3d.hpp"

namespace lucent {
namespace {

// Stack entries: a node index to visit, or (with this bit) a node whose triangles are to be emitted
// once its far subtree is done. Node indices are < 2^31 (they are int32).
constexpr uint32_t kEmitBit = 0x80000000u;

// The rounded plane only (models without plane_points).
struct RoundedSide {
  bool operator()(const BspNode& node, const View& view) const {
    const double* p = node.plane;
    if (view.orthographic) {
      const double* d = view.direction;
      return -(p[0] * d[0] + p[1] * d[1] + p[2] * d[2]) > 0;
    }
    const double* e = view.eye;
    return p[0] * e[0] + p[1] * e[1] + p[2] * e[2] + p[3] > 0;
  }
};

// The filter: with p0 = plane_points[0..2] (exactly on the true plane) and delta = e - p0 rounded,
// s = sum n_k delta_k, M = sum |n_k delta_k| (both in double). validate_lbsp_model guarantees
// n_k = lambda N*_k (1 + eps_k) for the true unit normal N*, some lambda > 0 and |eps_k| <= 2^-46
// (detail::kNormalRelativeError). The true side value is s* = N*.(e - p0); each term of s carries
// eps_k and at most 4 roundings (difference, product, 2 additions); bounding sum |lambda N*_k (e - p0)_k|
// by M costs the factors 1 - eps (for n), 1 - u (delta), (1 - u)^3 (M's own roundings), so
//   |s - lambda s*| <= ((1 + 2^-46)(1 + gamma_4) - 1) / ((1 - 2^-46)(1 - u)^4) * M  +  subnormal losses
//                   <= (128u + 4.01u)(1 + 2^-45) M + 2^-1070  <  2^-45 M + 2^-1040 = 256u M + 2^-1040
// (u = 2^-53; the factor 2 of slack also covers the two roundings of the bound itself). |s| above it
// has the sign of s*. The form n.(e - p0) rather than n.e + d needs no bound on the rounding of d, and
// is sharp far from the origin (the error scales with |e - p0|, not |e|). Orthographic: s = n.dir,
// 3 roundings, same bound; the exact fallback is the sign of ((p1 - p0) x (p2 - p0)).dir.
constexpr double kSideBound = 0x1p-45;
constexpr double kSideTiny = 0x1p-1040;
static_assert(detail::kNormalRelativeError <= 0x1p-46, "kSideBound assumes normals within 2^-46");

struct ExactSide {
  bool operator()(const BspNode& node, const View& view) const {
    const double* n = node.plane;
    const double* p = node.plane_points;
    if (view.orthographic) {
      const double* d = view.direction;
      const double t0 = n[0] * d[0], t1 = n[1] * d[1], t2 = n[2] * d[2];
      const double s = t0 + t1 + t2;
      const double bound = kSideBound * (std::fabs(t0) + std::fabs(t1) + std::fabs(t2)) + kSideTiny;
      if (s > bound) return false;
      if (s < -bound) return true;
      return detail::cross_dot_sign(p, p + 3, p + 6, d) < 0;
    }
    const double* e = view.eye;
    const double t0 = n[0] * (e[0] - p[0]), t1 = n[1] * (e[1] - p[1]), t2 = n[2] * (e[2] - p[2]);
    const double s = t0 + t1 + t2;
    const double bound = kSideBound * (std::fabs(t0) + std::fabs(t1) + std::fabs(t2)) + kSideTiny;
    if (s > bound) return true;
    if (s < -bound) return false;
    return detail::orient3d_sign(p, p + 3, p + 6, e) > 0;
  }
};

bool has_plane_points(const BspNode& node) {
  for (double v : node.plane_points)
    if (v != 0) return true;
  return false;
}

// Calls emit(node) for every node, far to near. The model must be valid (decode_lbsp or
// validate_lbsp_model); a model whose nodes are not a tree is reported instead of looping forever.
template <class Side, class Emit>
void walk(const BspModel& model, const View& view, Emit& emit) {
  const Side viewer_in_front;
  thread_local std::vector<uint32_t> stack;
  stack.clear();
  stack.push_back(static_cast<uint32_t>(model.root));
  std::size_t visits = 0;
  while (!stack.empty()) {
    const uint32_t item = stack.back();
    stack.pop_back();
    if (item & kEmitBit) {
      emit(model.nodes[item & ~kEmitBit]);
      continue;
    }
    if (item >= model.nodes.size() || ++visits > model.nodes.size())
      throw std::invalid_argument("back_to_front: the nodes are not a tree (validate the model)");
    const BspNode& node = model.nodes[item];
    const bool front = viewer_in_front(node, view);
    const int32_t nearer = front ? node.front : node.back;
    const int32_t farther = front ? node.back : node.front;
    // Popped in reverse push order: farther subtree, this node, nearer subtree.
    if (nearer != kNoChild) stack.push_back(static_cast<uint32_t>(nearer));
    if (farther == kNoChild) {
      emit(node);
    } else {
      stack.push_back(item | kEmitBit);
      stack.push_back(static_cast<uint32_t>(farther));
    }
  }
}

// A valid model has plane_points on every node or on none (validate_lbsp_model), so the root decides.
template <class Emit>
void walk_back_to_front(const BspModel& model, const View& view, Emit&& emit) {
  if (model.root == kNoChild) return;
  if (static_cast<std::size_t>(model.root) < model.nodes.size() && has_plane_points(model.nodes[model.root]))
    walk<ExactSide>(model, view, emit);
  else
    walk<RoundedSide>(model, view, emit);
}

[[noreturn]] void bad_ranges() {
  throw std::invalid_argument("back_to_front: node ranges do not tile the translucent triangles (validate the model)");
}

// Cheap guards against an unvalidated model, so that it cannot make the copies below overrun.
void check_range(const BspNode& node, std::size_t translucent, std::size_t& left) {
  if (node.first_triangle > translucent || node.triangle_count > translucent - node.first_triangle ||
      node.triangle_count > left)
    bad_ranges();
  left -= node.triangle_count;
}

}  // namespace

void back_to_front_triangles(const BspModel& model, const View& view, OrderMethod method,
                             std::vector<uint32_t>& out) {
  if (method != OrderMethod::Bsp) {
    baseline_back_to_front(model, view, method, out);
    return;
  }
  const std::size_t n = model.translucent_triangles;
  if (3 * n > model.indices.size()) bad_ranges();
  out.resize(n);
  uint32_t* w = out.data();
  std::size_t left = n;
  walk_back_to_front(model, view, [&](const BspNode& node) {
    check_range(node, n, left);
    for (uint32_t k = 0; k < node.triangle_count; ++k) *w++ = node.first_triangle + k;
  });
  if (left != 0) bad_ranges();
}

void back_to_front_indices(const BspModel& model, const View& view, OrderMethod method,
                           std::vector<uint32_t>& out) {
  const std::size_t n = model.translucent_triangles;
  if (3 * n > model.indices.size()) bad_ranges();
  out.resize(3 * n);
  uint32_t* w = out.data();
  if (method != OrderMethod::Bsp) {
    thread_local std::vector<uint32_t> order;
    baseline_back_to_front(model, view, method, order);
    for (uint32_t t : order) {
      std::memcpy(w, &model.indices[3 * static_cast<std::size_t>(t)], 3 * sizeof(uint32_t));
      w += 3;
    }
    return;
  }
  // Each node's triangles are contiguous, so its indices are copied as one block.
  std::size_t left = n;
  walk_back_to_front(model, view, [&](const BspNode& node) {
    check_range(node, n, left);
    std::memcpy(w, &model.indices[3 * static_cast<std::size_t>(node.first_triangle)],
                3 * sizeof(uint32_t) * node.triangle_count);
    w += 3 * static_cast<std::size_t>(node.triangle_count);
  });
  if (left != 0) bad_ranges();
}

const char* order_method_name(OrderMethod method) {
  switch (method) {
    case OrderMethod::Bsp: return "bsp";
    case OrderMethod::Unsorted: return "unsorted";
    case OrderMethod::Object: return "object";
    case OrderMethod::Triangle: return "triangle";
  }
  return "unknown";
}

OrderMethod parse_order_method(const std::string& name) {
  for (OrderMethod m : {OrderMethod::Bsp, OrderMethod::Unsorted, OrderMethod::Object, OrderMethod::Triangle})
    if (name == order_method_name(m)) return m;
  throw std::invalid_argument("unknown order method '" + name + "' (expected bsp, unsorted, object or triangle)");
}

}  // namespace lucent
