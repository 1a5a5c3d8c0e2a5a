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
//
// BackToFrontOrder, at the end of this file, is the same walk prepared for per-frame use: the nodes
// flattened to 32 bytes in preorder, float planes with a proven error bound in front of the exact test.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

// ---- BackToFrontOrder: the walk prepared once, at memory speed --------------------------------------
//
// The walk above reads whole 120-byte BspNodes, of which it needs 48 bytes (plane_points only when the
// filter cannot decide): at 10^6 fragments about 100 MB per frame for 12 MB of output, and where it
// reads next depends on every side test. Prepared, each node keeps 32 bytes in preorder
// (front child first; the builder writes its nodes and triangles in that order too): a float plane, the
// triangle count of its front subtree, its triangle range, and the model node it came from, whose own
// test is the fallback. Since every subtree's size is known, the far-to-near order needs no jumps: the
// walk reads the array once from start to end, and each node writes its triangles at the place the
// order gives them. A subtree owns the output range [base, base + size); with the viewer in front it is
// back subtree, own triangles, front subtree, behind the reverse, so the own triangles go to base plus
// the size of the far subtree, and the children's bases follow. The side changes offsets only, never
// which node comes next; a stack holds the ranges of back subtrees not reached yet.
//
// The float filter. Each plane is scaled by a power of two sigma (exact) so that m = sigma n has
// max |m_k| in [1/2, 1), and stored as a_k = float(m_k) and b = float(b_d), with b_d = -m.(p0 - o) in
// double (exact models, o the centre of the plane points' box) or b_d = m.o + sigma d (models without
// plane points, o the model origin). A call computes x = e - o (orthographic: x = -dir and b is not
// used) and s = a.x + b in double, and decides "front" if s > B, "behind" if s < -B, else asks the
// model's node. With u = 2^-53 and mu = sigma lambda (validate_lbsp_model: n_k = lambda N_k (1 + eps_k),
// |eps_k| <= 2^-46, N = (p1 - p0) x (p2 - p0)):
//   |a_k - mu N_k| <= 2^-24 |m_k| + 2^-150 + 2^-45.9 <= 2^-23.9,
// and writing s - mu N.(e - p0) as sum (a_k - mu N_k) x*_k + (b + m.q) + sum (mu N_k - m_k) q_k
// (x* = e - o and q = p0 - o exactly), plus the roundings of x (u |x*|), of s (gamma_4 (|x|_1 + |b|))
// and of b_d (gamma_4 |q|_1):
//   |s - mu N.(e - p0)| <= 2^-23.8 |x|_1 + |b - b_d| + 2^-44 |q|_1 + 2^-50 |b| + 2^-1000 (underflow),
// so B = (2^-22 |x|_1 + E) (1 + 2^-40), E the largest per-node remainder, is sharp and safe: |s| > B
// has the exact sign of N.(e - p0), which is what ExactSide returns (0 goes to the fallback). Without
// plane points the reference is the rounded evaluation D = fl(n.e + d) itself: |D - R| <= gamma_4 T + eta
// for R = n.e + d real, T = sum |n_k e_k| + |d|, eta = 2^-1072 (underflow of products), so E also holds
// sigma (gamma_4 T + eta) (bounded by 2^-48 (|o|_1 + |sigma d|) + sigma 2^-1072 and the 2^-22 |x|_1 slack)
// and |s| > B gives sign(D) = sign(R) = sign(s). Orthographic the same without b: E = 2^-1000 (plus
// sigma 2^-1072 without plane points). Whatever the filter cannot prove, the fallback decides, so the
// sign decisions are exactly those of walk(): a node whose plane does not scale exactly or whose b
// would not fit a float has b = NaN (always the fallback), and a view outside the range where the
// exact tests are exact (or beyond 2^500 without plane points) sets B = infinity (every node falls back).

namespace detail {

// In FlatNode::node, above the model node index (< 2^30).
constexpr uint32_t kHasFront = 0x80000000u;  // the front child is at this index + 1
constexpr uint32_t kHasBack = 0x40000000u;   // the back child follows the front subtree
constexpr uint32_t kNodeMask = kHasBack - 1;

struct FlatNode {
  float plane[4];            // a0, a1, a2, b (see above); b NaN: always the model node's test
  uint32_t front_triangles;  // triangles in the front subtree
  uint32_t first_triangle;   // the model node's range,
  uint32_t triangle_count;   // its own triangles
  uint32_t node;             // model node index | kHasFront | kHasBack
};
static_assert(sizeof(FlatNode) == 32, "two nodes per 64-byte cache line");

struct FlatTree {
  std::vector<FlatNode> nodes;  // preorder from the root, front child first
  double origin[3] = {0, 0, 0};
  double perspective_error = 0;   // E for eye points
  double orthographic_error = 0;  // E for view directions
  bool exact = true;              // the model has plane points (ExactSide), else RoundedSide
  uint32_t max_pending = 0;       // back subtrees pending at once in the walk (at most depth - 1)
  std::size_t model_nodes = 0, model_indices = 0;  // to notice a model changed after preparation
};

}  // namespace detail

struct BackToFrontOrder::Tables : detail::FlatTree {};

namespace {

using detail::FlatNode;
using detail::FlatTree;
using detail::kHasBack;
using detail::kHasFront;
using detail::kNodeMask;

constexpr double kRoundedLimit = 0x1p500;  // no overflow in the rounded reference below this

struct PlaneErrors {
  double perspective = 0, orthographic = 0;
};

// Fills f.plane from the model node (see above) and returns its share of E (0 when b is NaN).
PlaneErrors flatten_plane(const BspNode& bn, bool exact, const double o[3], FlatNode& f) {
  const double* n = bn.plane;
  f.plane[0] = f.plane[1] = f.plane[2] = 0.0f;
  f.plane[3] = std::numeric_limits<float>::quiet_NaN();
  const double largest = std::max({std::fabs(n[0]), std::fabs(n[1]), std::fabs(n[2])});
  if (!(largest > 0) || !std::isfinite(largest) || (exact && !has_plane_points(bn))) return {};
  if (!exact && (largest > kRoundedLimit || !(std::fabs(n[3]) <= kRoundedLimit))) return {};
  int ex = 0;
  std::frexp(largest, &ex);  // largest = f 2^ex, f in [1/2, 1)
  double m[3];
  for (int k = 0; k < 3; ++k) {
    m[k] = std::ldexp(n[k], -ex);
    if (std::ldexp(m[k], ex) != n[k]) return {};
  }
  double b_d, perspective;
  PlaneErrors errors;
  if (exact) {
    const double* p0 = bn.plane_points;
    const double q[3] = {p0[0] - o[0], p0[1] - o[1], p0[2] - o[2]};
    b_d = -(m[0] * q[0] + m[1] * q[1] + m[2] * q[2]);
    perspective = 0x1p-44 * (std::fabs(q[0]) + std::fabs(q[1]) + std::fabs(q[2]));
    errors.orthographic = 0x1p-1000;
  } else {
    const double sd = std::ldexp(n[3], -ex);
    if (std::ldexp(sd, ex) != n[3]) return {};
    b_d = m[0] * o[0] + m[1] * o[1] + m[2] * o[2] + sd;
    perspective = 0x1p-48 * (std::fabs(o[0]) + std::fabs(o[1]) + std::fabs(o[2]) + std::fabs(sd)) +
                  std::ldexp(1.0, -1072 - ex);
    errors.orthographic = 0x1p-1000 + std::ldexp(1.0, -1072 - ex);
  }
  if (!(std::fabs(b_d) <= 0x1p100)) return {};
  const float b = static_cast<float>(b_d);
  perspective += std::fabs(static_cast<double>(b) - b_d) + 0x1p-50 * std::fabs(b) + 0x1p-1000;
  for (int k = 0; k < 3; ++k) f.plane[k] = static_cast<float>(m[k]);
  f.plane[3] = b;
  errors.perspective = perspective * (1 + 0x1p-30);  // the roundings of this sum
  errors.orthographic *= 1 + 0x1p-30;
  return errors;
}

[[noreturn]] void not_a_tree() {
  throw std::invalid_argument("BackToFrontOrder: the nodes are not a tree (validate the model)");
}

// An output range [base, base + size) of the flat walk.
struct Range {
  uint32_t base, size;
};

// This thread's stack for the flat walk, at least `size` entries: one for every instantiation.
Range* pending_ranges(std::size_t size) {
  thread_local std::vector<Range> stack;
  if (stack.size() < size) stack.resize(size);
  return stack.data();
}

// The flat walk: the order of walk(), the node's own test only when the float plane cannot decide.
// emit(node, count, position) writes the node's `count` triangles at output triangle `position` on.
template <class Emit>
void walk_flat(const FlatTree& t, std::size_t triangles, const BspModel& model, const View& view,
               Emit&& emit) {
  if (t.nodes.empty()) return;
  // Per call: x, the weight of b, and B.
  double x[3], b_weight, error;
  bool in_range = true;
  const double* v = view.orthographic ? view.direction : view.eye;
  for (int k = 0; k < 3; ++k)
    in_range = in_range && (t.exact ? detail::in_exact_range(v[k]) : std::fabs(v[k]) <= kRoundedLimit);
  if (view.orthographic) {
    for (int k = 0; k < 3; ++k) x[k] = -v[k];
    b_weight = 0;
    error = t.orthographic_error;
  } else {
    for (int k = 0; k < 3; ++k) x[k] = v[k] - t.origin[k];
    b_weight = 1;
    error = t.perspective_error;
  }
  double bound = (0x1p-22 * (std::fabs(x[0]) + std::fabs(x[1]) + std::fabs(x[2])) + error) * (1 + 0x1p-40);
  if (!in_range || !(bound <= 0x1p1000)) bound = INFINITY;

  // The output ranges of back subtrees not reached yet; slot 0 is a sentinel for the last pop.
  Range* const stack = pending_ranges(std::size_t(t.max_pending) + 2);
  std::size_t top = 1;  // stack[top] is the slot above the last pending range

  uint32_t base = 0, size = static_cast<uint32_t>(triangles);
  const FlatNode* const nodes = t.nodes.data();
  const std::size_t count = t.nodes.size();
#if defined(__SSE2__)
  const __m128d x01 = _mm_set_pd(x[1], x[0]), x2w = _mm_set_pd(b_weight, x[2]);
#endif
  for (std::size_t i = 0; i < count; ++i) {
    const FlatNode& f = nodes[i];
#if defined(__SSE2__)
    // The same four products and three sums, paired: (a0 x0 + a2 x2) + (a1 x1 + b w).
    const __m128 p4 = _mm_loadu_ps(f.plane);
    const __m128d terms =
        _mm_add_pd(_mm_mul_pd(_mm_cvtps_pd(p4), x01), _mm_mul_pd(_mm_cvtps_pd(_mm_movehl_ps(p4, p4)), x2w));
    const double s = _mm_cvtsd_f64(_mm_add_sd(terms, _mm_unpackhi_pd(terms, terms)));
#else
    const float* p = f.plane;
    const double s =
        double(p[0]) * x[0] + double(p[1]) * x[1] + double(p[2]) * x[2] + double(p[3]) * b_weight;
#endif
    bool front = s > bound;
    if (!(std::fabs(s) > bound)) {  // undecided (or NaN): the model node's test
      const BspNode& node = model.nodes[f.node & kNodeMask];
      front = t.exact ? ExactSide()(node, view) : RoundedSide()(node, view);
    }
    // Plain selects, which the compiler makes branches: cheaper than masks here, since neighbouring
    // nodes tend to see the viewer on the same side and the processor predicts them (measured).
    const uint32_t own = f.triangle_count, front_size = f.front_triangles,
                   back_size = size - own - front_size;
    emit(f, own, base + (front ? back_size : front_size));
    const uint32_t front_base = front ? base + back_size + own : base;
    const uint32_t back_base = front ? base : base + front_size + own;
    // The back subtree, if any, comes after the whole front subtree in preorder: pending until then.
    stack[top] = {back_base, back_size};
    top += (f.node & kHasBack) ? 1 : 0;
    // Next in preorder: the front child, else the latest pending back subtree (maybe this one's).
    const bool has_front = (f.node & kHasFront) != 0;
    const Range next = stack[top - 1];
    base = has_front ? front_base : next.base;
    size = has_front ? front_size : next.size;
    top -= has_front ? 0 : 1;
  }
}

}  // namespace

BackToFrontOrder::BackToFrontOrder() = default;
BackToFrontOrder::BackToFrontOrder(BackToFrontOrder&&) noexcept = default;
BackToFrontOrder& BackToFrontOrder::operator=(BackToFrontOrder&&) noexcept = default;
BackToFrontOrder::~BackToFrontOrder() = default;

BackToFrontOrder::BackToFrontOrder(const BspModel& model) : model_(&model) {
  auto t = std::make_unique<Tables>();
  const std::size_t n = model.translucent_triangles, nn = model.nodes.size();
  if (3 * n > model.indices.size()) bad_ranges();
  t->model_nodes = nn;
  t->model_indices = model.indices.size();
  triangles_ = n;
  if (model.root == kNoChild) {
    if (n != 0) bad_ranges();
    tables_ = std::move(t);
    return;
  }
  if (nn > kNodeMask) throw std::invalid_argument("BackToFrontOrder: 2^30 nodes or more");
  if (model.root < 0 || static_cast<std::size_t>(model.root) >= nn) not_a_tree();
  t->exact = has_plane_points(model.nodes[model.root]);

  // The origin o of the filter: the centre of the plane points' box, or the model origin.
  if (t->exact) {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (const BspNode& bn : model.nodes)
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], bn.plane_points[k]);
        hi[k] = std::max(hi[k], bn.plane_points[k]);
      }
    for (int k = 0; k < 3; ++k) t->origin[k] = std::isfinite(lo[k] + hi[k]) ? 0.5 * lo[k] + 0.5 * hi[k] : 0.0;
  } else {
    for (int k = 0; k < 3; ++k) t->origin[k] = std::isfinite(model.origin[k]) ? model.origin[k] : 0.0;
  }

  // Preorder, front child first, so that it lands at its parent's index + 1.
  struct Pending {
    uint32_t node, parent;  // parent: flat index (kEmitBit for the root)
    uint32_t open;          // back subtrees pending in the walk when it reaches this node
    bool is_back;
  };
  std::vector<Pending> pending = {{static_cast<uint32_t>(model.root), kEmitBit, 0, false}};
  std::vector<uint8_t> seen(nn, 0);
  std::vector<uint32_t> back_child;  // flat index of each flat node's back child (0: none)
  t->nodes.reserve(nn);
  back_child.reserve(nn);
  std::size_t left = n;
  while (!pending.empty()) {
    const Pending p = pending.back();
    pending.pop_back();
    if (seen[p.node]) not_a_tree();
    seen[p.node] = 1;
    const uint32_t i = static_cast<uint32_t>(t->nodes.size());
    if (p.parent != kEmitBit) {
      if (p.is_back) {
        t->nodes[p.parent].node |= kHasBack;
        back_child[p.parent] = i;
      } else {
        t->nodes[p.parent].node |= kHasFront;  // popped right after its parent: i == parent + 1
      }
    }
    const BspNode& bn = model.nodes[p.node];
    check_range(bn, n, left);
    FlatNode f;
    const PlaneErrors e = flatten_plane(bn, t->exact, t->origin, f);
    t->perspective_error = std::max(t->perspective_error, e.perspective);
    t->orthographic_error = std::max(t->orthographic_error, e.orthographic);
    f.front_triangles = 0;
    f.first_triangle = bn.first_triangle;
    f.triangle_count = bn.triangle_count;
    f.node = p.node;
    t->nodes.push_back(f);
    back_child.push_back(0);
    t->max_pending = std::max(t->max_pending, p.open);
    for (int32_t child : {bn.back, bn.front})
      if (child != kNoChild && (child < 0 || static_cast<std::size_t>(child) >= nn)) not_a_tree();
    // The front subtree is walked while the back one waits.
    const uint32_t both = bn.front != kNoChild && bn.back != kNoChild ? 1 : 0;
    if (bn.back != kNoChild) pending.push_back({static_cast<uint32_t>(bn.back), i, p.open, true});
    if (bn.front != kNoChild) pending.push_back({static_cast<uint32_t>(bn.front), i, p.open + both, false});
  }
  if (left != 0) bad_ranges();
  // Subtree sizes, children after parents in preorder: total[i] = own + front subtree + back subtree.
  std::vector<uint32_t> total(t->nodes.size());
  for (std::size_t i = t->nodes.size(); i-- > 0;) {
    FlatNode& f = t->nodes[i];
    f.front_triangles = (f.node & kHasFront) ? total[i + 1] : 0;
    total[i] = f.triangle_count + f.front_triangles + ((f.node & kHasBack) ? total[back_child[i]] : 0);
  }  // no overflow: the counts add up to translucent_triangles (left == 0)
  tables_ = std::move(t);
}

std::size_t BackToFrontOrder::node_bytes() const {
  return tables_ ? tables_->nodes.size() * sizeof(FlatNode) : 0;
}

namespace {

void check_unchanged(const BspModel& m, const FlatTree& t, std::size_t triangles) {
  if (m.nodes.size() != t.model_nodes || m.indices.size() != t.model_indices ||
      m.translucent_triangles != triangles)
    throw std::logic_error("BackToFrontOrder: the model changed after the order was prepared");
}

}  // namespace

void BackToFrontOrder::triangles(const View& view, uint32_t* out) const {
  if (!tables_) return;
  check_unchanged(*model_, *tables_, triangles_);
  walk_flat(*tables_, triangles_, *model_, view, [out](const FlatNode& f, uint32_t count, uint32_t position) {
    uint32_t* dst = out + position;
    const uint32_t first = f.first_triangle;
    for (uint32_t k = 0; k < count; ++k) dst[k] = first + k;
  });
}

void BackToFrontOrder::indices(const View& view, uint32_t* out) const {
  if (!tables_) return;
  check_unchanged(*model_, *tables_, triangles_);
  const uint32_t* from = model_->indices.data();
  walk_flat(*tables_, triangles_, *model_, view,
            [out, from](const FlatNode& f, uint32_t count, uint32_t position) {
              const uint32_t* src = from + 3 * static_cast<std::size_t>(f.first_triangle);
              uint32_t* dst = out + 3 * static_cast<std::size_t>(position);
              if (count == 1) {  // the common case, without the loop
                std::memcpy(dst, src, 3 * sizeof(uint32_t));
                return;
              }
              for (uint32_t k = 0; k < count; ++k)
                std::memcpy(dst + 3 * k, src + 3 * k, 3 * sizeof(uint32_t));
            });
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
