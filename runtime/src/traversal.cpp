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
// Models whose nodes have no plane_points (all zero; hand-made ones) use the rounded plane.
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

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "flat_tree.hpp"
#include "lucent/runtime.hpp"
#include "order_kernels.hpp"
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
  throw std::invalid_argument(
      "back_to_front: node ranges do not tile the translucent triangles (validate the model)");
}

// Cheap guards against an unvalidated model, so that it cannot make the copies below overrun.
void check_range(const BspNode& node, std::size_t translucent, std::size_t& left) {
  if (node.first_triangle > translucent || node.triangle_count > translucent - node.first_triangle ||
      node.triangle_count > left)
    bad_ranges();
  left -= node.triangle_count;
}

// Unresolved nodes (the split budget) are ordered by centroid depth, which reads positions.
void check_positions(const BspModel& model) {
  if (model.positions.empty() &&
      std::any_of(model.nodes.begin(), model.nodes.end(), [](const BspNode& n) { return n.unresolved; }))
    throw std::invalid_argument(
        "back_to_front: the model has unresolved nodes, whose order needs the vertex positions, and it has "
        "none");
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
  check_positions(model);
  out.resize(n);
  uint32_t* w = out.data();
  std::size_t left = n;
  walk_back_to_front(model, view, [&](const BspNode& node) {
    check_range(node, n, left);
    for (uint32_t k = 0; k < node.triangle_count; ++k) w[k] = node.first_triangle + k;
    if (node.unresolved) detail::sort_by_centroid_depth(model, view, w, node.triangle_count);
    w += node.triangle_count;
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
  // Each node's triangles are contiguous, so its indices are copied as one block (an unresolved
  // node's sorted first).
  check_positions(model);
  std::size_t left = n;
  walk_back_to_front(model, view, [&](const BspNode& node) {
    check_range(node, n, left);
    if (node.unresolved) {
      thread_local std::vector<uint32_t> ids;
      ids.resize(node.triangle_count);
      for (uint32_t k = 0; k < node.triangle_count; ++k) ids[k] = node.first_triangle + k;
      detail::sort_by_centroid_depth(model, view, ids.data(), ids.size());
      for (uint32_t t : ids) {
        std::memcpy(w, &model.indices[3 * static_cast<std::size_t>(t)], 3 * sizeof(uint32_t));
        w += 3;
      }
      return;
    }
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
// reads next depends on every side test. Prepared, each node keeps 32 bytes in preorder (front child
// first; the builder writes its nodes and triangles in that order too), eight nodes per block, field by
// field (for SIMD): its plane as four floats, the triangle counts of its front subtree, its back subtree
// and itself, and how it moves the walk's stack.
//
// Since every subtree's size is known, the far-to-near order needs no jumps. A subtree owns the output
// range [base, base + size); with the viewer in front it is back subtree, own triangles, front subtree,
// behind the reverse, so with m = all ones in front and 0 behind, F and K the front and back subtree
// sizes and c the node's own count:
//   own triangles at  base + F + (m & (K - F)),
//   front subtree at  base + (m & (K + c)),   back subtree at  base + (~m & (F + c)).
// The side changes offsets only, never which node comes next: the walk reads the blocks once from start
// to end and writes each node's triangles at their place. The next node in preorder is the front child,
// else the back child, else (a leaf) the back subtree of the nearest ancestor not reached yet, whose base
// waits on a small stack (its top kept in a register, so that a leaf's next base does not wait for a
// store just made).
//
// A call works in chunks of kChunk nodes, in two passes. The first decides each node's side from its
// float plane and turns it into three offsets (own triangles, back subtree, next node); it runs eight
// nodes per step with AVX2 where the processor has it, else one at a time, with the same float
// operations in the same order, so the same results. The few nodes the filter cannot decide get the
// exact test and their offsets mended. The second pass adds the running base, copies the triangles and
// keeps the stack; it branches only on a node's triangle count and on whether it pushes or pops, which
// follow the tree, not the view, so they are the same every frame (a select there would make every
// next base wait for a stack load, measured slower). Blocks of eight one-child nodes skip the stack.
// The second pass also prefetches, for writing, the output range of each mid-sized subtree as it enters
// it (see kPrefetchTriangles).
// The triangles are read in preorder from the model's index buffer, or from a copy made at
// preparation when the model's ranges are not in preorder.
//
// The float filter: each plane is scaled by a power of two and stored as four floats; a side is
// taken from the float evaluation only when it exceeds a proven bound B, else the model's node decides
// exactly, so the decisions are those of walk() for every view. The derivation of B, and where the
// filter gives up (B = infinity, b = NaN): docs/architecture.md, Error bounds.

namespace {

using detail::FlatTree;
using detail::kFrontNext;
using detail::kLanes;
using detail::kPop;
using detail::kPush;
using detail::NodeBlock;
using detail::OrderKernel;

constexpr double kRoundedLimit = 0x1p500;  // no overflow in the rounded reference below this

struct PlaneErrors {
  double perspective = 0, orthographic = 0;
};

// The float plane a0, a1, a2, b of model node bn (see above; b NaN: always the model node's test), and
// its share of E (0 when b is NaN).
PlaneErrors flatten_plane(const BspNode& bn, bool exact, const double o[3], float plane[4]) {
  const double* n = bn.plane;
  plane[0] = plane[1] = plane[2] = 0.0f;
  plane[3] = std::numeric_limits<float>::quiet_NaN();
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
  for (int k = 0; k < 3; ++k) plane[k] = static_cast<float>(m[k]);
  plane[3] = b;
  errors.perspective = perspective * (1 + 0x1p-30);  // the roundings of this sum
  errors.orthographic *= 1 + 0x1p-30;
  return errors;
}

[[noreturn]] void not_a_tree() {
  throw std::invalid_argument("BackToFrontOrder: the nodes are not a tree (validate the model)");
}

// What a call's side tests need: x rounded to float, the weight w of b, and the bound B rounded up.
struct ViewTerms {
  float x[3], w, bound;
  uint32_t unit;  // output values per triangle: the steps are in these units (1 ids, 3 indices)
};

// Nodes per chunk: its steps (3 KB) and blocks (8 KB) stay in L1. 256 measured best: with 1024 or 4096
// here, lucent_order_bench's 10^6-fragment cases took 1.1-1.8x as long.
constexpr std::size_t kChunk = 256;
static_assert(kChunk % kLanes == 0, "chunks of whole node blocks");

// What the first pass of a chunk gives the second, per node (with m the side mask, ~0 in front), in
// output values (ViewTerms::unit per triangle, so that the second pass needs no multiplication):
struct Steps {
  uint32_t own_at[kChunk];             // the node's triangles at base + own_at:  F + (m & (K - F))
  uint32_t back_at[kChunk];            // its back subtree at base + back_at:     ~m & (F + c)
  uint32_t next_at[kChunk];            // its front subtree at base + (m & (K + c)); next_at is that when the
                                       // front child comes next, else back_at (and unused for a leaf)
  uint8_t undecided[kChunk / kLanes];  // bit l of byte j: the float plane of node 8 j + l cannot decide
};

// The first pass, scalar or AVX2 with the same results: for `count` blocks, the side of each node from
// its float plane, s = (a0 X0 + a2 X2) + (a1 X1 + b w) in float with the same roundings in both, then
// its steps. Undecided nodes are marked (their steps have m = 0); the caller decides them exactly and
// redoes their steps with lane_steps.
using StepKernel = void (*)(const NodeBlock* blocks, std::size_t count, const ViewTerms& v, Steps& out);

// The steps of lane l of block nb at chunk position i, for the side mask m.
inline void lane_steps(const NodeBlock& nb, std::size_t l, uint32_t m, uint32_t unit, std::size_t i,
                       Steps& out) {
  const uint32_t f = nb.front[l] & ~kFrontNext, k = nb.back[l], c = nb.own[l];
  out.own_at[i] = unit * (f + (m & (k - f)));
  out.back_at[i] = unit * (~m & (f + c));
  out.next_at[i] = (nb.front[l] & kFrontNext) ? unit * (m & (k + c)) : out.back_at[i];
}

// The float side value of lane l: s = (a0 X0 + a2 X2) + (a1 X1 + b w), the roundings of side_values_avx2.
inline float side_value(const NodeBlock& nb, std::size_t l, const ViewTerms& v) {
  return (nb.a0[l] * v.x[0] + nb.a2[l] * v.x[2]) + (nb.a1[l] * v.x[1] + nb.b[l] * v.w);
}

void steps_scalar(const NodeBlock* blocks, std::size_t count, const ViewTerms& v, Steps& out) {
  for (std::size_t j = 0; j < count; ++j) {
    const NodeBlock& nb = blocks[j];
    unsigned open = 0;
    for (std::size_t l = 0; l < kLanes; ++l) {
      const float s = side_value(nb, l, v);
      lane_steps(nb, l, s > v.bound ? ~0u : 0u, v.unit, kLanes * j + l, out);
      open |= (std::fabs(s) > v.bound ? 0u : 1u) << l;
    }
    out.undecided[j] = static_cast<uint8_t>(open);
  }
}

// The steps when the sides are known already (bit l of sides[j]: the viewer in front of node 8 j + l, as
// flat_sides gives them): the first pass without its side tests, for OrderUpdate's subtree walks.
using SideStepKernel = void (*)(const NodeBlock* blocks, std::size_t count, const uint8_t* sides,
                                uint32_t unit, Steps& out);

void side_steps_scalar(const NodeBlock* blocks, std::size_t count, const uint8_t* sides, uint32_t unit,
                       Steps& out) {
  for (std::size_t j = 0; j < count; ++j)
    for (std::size_t l = 0; l < kLanes; ++l)
      lane_steps(blocks[j], l, (sides[j] >> l) & 1u ? ~0u : 0u, unit, kLanes * j + l, out);
}

// The first pass's decisions alone (flat_sides): per block, bit l of front[j] when the float plane puts
// the viewer in front, of undecided[j] when it cannot decide.
using SideKernel = void (*)(const NodeBlock* blocks, std::size_t count, const ViewTerms& v, uint8_t* front,
                            uint8_t* undecided);

void sides_scalar(const NodeBlock* blocks, std::size_t count, const ViewTerms& v, uint8_t* front,
                  uint8_t* undecided) {
  for (std::size_t j = 0; j < count; ++j) {
    unsigned in_front = 0, open = 0;
    for (std::size_t l = 0; l < kLanes; ++l) {
      const float s = side_value(blocks[j], l, v);
      in_front |= (s > v.bound ? 1u : 0u) << l;
      open |= (std::fabs(s) > v.bound ? 0u : 1u) << l;
    }
    front[j] = static_cast<uint8_t>(in_front);
    undecided[j] = static_cast<uint8_t>(open);
  }
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define LUCENT_ORDER_KERNELS_X86 1

__attribute__((target("avx2"))) inline void store8(std::size_t i, uint32_t* to, __m256i value) {
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(to + i), value);
}

// The steps of one block from its eight 32-bit side masks (AVX2 integer operations).
__attribute__((target("avx2"))) inline void block_steps_avx2(const NodeBlock& nb, __m256i m, __m256i unit,
                                                             std::size_t i, Steps& out) {
  const __m256i front = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(nb.front)),
                k = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(nb.back)),
                c = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(nb.own));
  const __m256i to_front = _mm256_srai_epi32(front, 31);  // kFrontNext is the sign bit
  const __m256i f = _mm256_and_si256(front, _mm256_set1_epi32(int(~kFrontNext)));
  const __m256i back_at = _mm256_mullo_epi32(unit, _mm256_andnot_si256(m, _mm256_add_epi32(f, c)));
  const __m256i front_at = _mm256_mullo_epi32(unit, _mm256_and_si256(m, _mm256_add_epi32(k, c)));
  store8(i, out.own_at,
         _mm256_mullo_epi32(unit, _mm256_add_epi32(f, _mm256_and_si256(m, _mm256_sub_epi32(k, f)))));
  store8(i, out.back_at, back_at);
  store8(i, out.next_at, _mm256_blendv_epi8(back_at, front_at, to_front));
}

// The eight float side values of a block, with the roundings of side_value.
__attribute__((target("avx2"))) inline __m256 side_values_avx2(const NodeBlock& nb, __m256 x0, __m256 x1,
                                                               __m256 x2, __m256 w) {
  const __m256 a0 = _mm256_loadu_ps(nb.a0), a1 = _mm256_loadu_ps(nb.a1), a2 = _mm256_loadu_ps(nb.a2),
               b = _mm256_loadu_ps(nb.b);
  return _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(a0, x0), _mm256_mul_ps(a2, x2)),
                       _mm256_add_ps(_mm256_mul_ps(a1, x1), _mm256_mul_ps(b, w)));
}

__attribute__((target("avx2"))) void sides_avx2(const NodeBlock* blocks, std::size_t count,
                                                const ViewTerms& v, uint8_t* front, uint8_t* undecided) {
  const __m256 x0 = _mm256_set1_ps(v.x[0]), x1 = _mm256_set1_ps(v.x[1]), x2 = _mm256_set1_ps(v.x[2]),
               w = _mm256_set1_ps(v.w), bound = _mm256_set1_ps(v.bound), sign = _mm256_set1_ps(-0.0f);
  for (std::size_t j = 0; j < count; ++j) {
    const __m256 s = side_values_avx2(blocks[j], x0, x1, x2, w);
    front[j] = static_cast<uint8_t>(_mm256_movemask_ps(_mm256_cmp_ps(s, bound, _CMP_GT_OQ)));
    undecided[j] = static_cast<uint8_t>(
        ~_mm256_movemask_ps(_mm256_cmp_ps(_mm256_andnot_ps(sign, s), bound, _CMP_GT_OQ)));
  }
}

__attribute__((target("avx2"))) void steps_avx2(const NodeBlock* blocks, std::size_t count,
                                                const ViewTerms& v, Steps& out) {
  const __m256 x0 = _mm256_set1_ps(v.x[0]), x1 = _mm256_set1_ps(v.x[1]), x2 = _mm256_set1_ps(v.x[2]),
               w = _mm256_set1_ps(v.w), bound = _mm256_set1_ps(v.bound), sign = _mm256_set1_ps(-0.0f);
  const __m256i unit = _mm256_set1_epi32(static_cast<int>(v.unit));
  for (std::size_t j = 0; j < count; ++j) {
    const NodeBlock& nb = blocks[j];
    const __m256 s = side_values_avx2(nb, x0, x1, x2, w);
    const __m256 front = _mm256_cmp_ps(s, bound, _CMP_GT_OQ);
    const __m256 decided = _mm256_cmp_ps(_mm256_andnot_ps(sign, s), bound, _CMP_GT_OQ);
    block_steps_avx2(nb, _mm256_castps_si256(front), unit, kLanes * j, out);
    out.undecided[j] = static_cast<uint8_t>(~_mm256_movemask_ps(decided));
  }
}

__attribute__((target("avx2"))) void side_steps_avx2(const NodeBlock* blocks, std::size_t count,
                                                     const uint8_t* sides, uint32_t unit, Steps& out) {
  const __m256i lane_bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
  const __m256i units = _mm256_set1_epi32(static_cast<int>(unit));
  for (std::size_t j = 0; j < count; ++j) {
    const __m256i bits = _mm256_and_si256(_mm256_set1_epi32(sides[j]), lane_bit);
    block_steps_avx2(blocks[j], _mm256_cmpeq_epi32(bits, lane_bit), units, kLanes * j, out);
  }
}
#endif

SideStepKernel side_step_kernel(OrderKernel kernel) {
  switch (kernel) {
#if defined(LUCENT_ORDER_KERNELS_X86)
    case OrderKernel::Avx2:
      return &side_steps_avx2;
#endif
    default:
      return &side_steps_scalar;
  }
}

StepKernel step_kernel(OrderKernel kernel) {
  switch (kernel) {
#if defined(LUCENT_ORDER_KERNELS_X86)
    case OrderKernel::Avx2:
      return &steps_avx2;
#endif
    default:
      return &steps_scalar;
  }
}

SideKernel side_kernel(OrderKernel kernel) {
  switch (kernel) {
#if defined(LUCENT_ORDER_KERNELS_X86)
    case OrderKernel::Avx2:
      return &sides_avx2;
#endif
    default:
      return &sides_scalar;
  }
}

// Large outputs: the walk writes each node's triangles where they belong, which for a balanced tree
// seen from inside is all over the output buffer, and at 10^6 fragments (12 MB) each first write to a
// line waits for that line to come from memory. A subtree's output is one contiguous range, though, and
// its size is known. So the walk prefetches, for writing, the whole range of each "prefetch root" when
// it reaches it: a subtree of kPrefetchTriangles / 4 to kPrefetchTriangles triangles (1.5 to 6 KB of
// indices) whose parent's subtree is bigger. Every output line is prefetched about once, in time for
// the node writes that follow. Smaller subtrees hanging off a long chain (a convex shell's) are left
// out: their writes follow the chain's. lucent_order_bench's bsp-noprefetch rows measure the gain.
constexpr uint32_t kPrefetchTriangles = 512;

// The prefetch limit of the orders prepared from now on (detail::use_prefetch_limit).
uint32_t& prefetch_limit() {
  static uint32_t limit = kPrefetchTriangles;
  return limit;
}

// The kernel in use: the fastest this processor runs, unless a test chose another.
OrderKernel& kernel_in_use() {
  static OrderKernel kernel =
      detail::order_kernel_supported(OrderKernel::Avx2) ? OrderKernel::Avx2 : OrderKernel::Scalar;
  return kernel;
}

// This thread's scratch for the flat walk, with a stack of at least `stack_size` entries: one for both
// instantiations of walk_flat, so that neither allocates once the other has run.
struct Scratch {
  std::vector<uint32_t> stack;
  std::unique_ptr<Steps> steps;
};
Scratch& this_thread_scratch(std::size_t stack_size) {
  thread_local Scratch scratch;
  if (scratch.stack.size() < stack_size) scratch.stack.resize(stack_size);
  if (!scratch.steps) scratch.steps = std::make_unique<Steps>();
  return scratch;
}

// Where the flat walk is between chunks: the next node's base, and the top of the stack of pending
// back-subtree bases.
struct WalkState {
  uint32_t base = 0;
  uint32_t tos = 0;     // the latest pending base, kept in a register (the stack holds the ones before)
  std::size_t top = 1;  // slot 0 is a sentinel that the last leaf loads
};

// The second pass over one block in which a node pushes or pops. A node that pushes spills the register
// top onto the stack and keeps its back subtree's base in the register instead; a leaf takes the
// register top as its next base and reloads it from the stack. With kPrefetch, a node marked in `roots`
// first prefetches its subtree's whole output range.
template <bool kPrefetch, class Emit>
inline __attribute__((always_inline)) void general_block(const uint32_t* own_at, const uint32_t* back_at,
                                                         const uint32_t* next_at, const NodeBlock* nb,
                                                         unsigned roots, uint32_t* const stack,
                                                         uint32_t& base, uint32_t& tos, std::size_t& top,
                                                         Emit& emit) {
#pragma GCC unroll 8
  for (std::size_t l = 0; l < kLanes; ++l) {
    if (kPrefetch && ((roots >> l) & 1u))
      emit.prefetch(base, (nb->front[l] & ~kFrontNext) + nb->back[l] + nb->own[l]);
    emit(nb->own[l], base + own_at[l]);
    const uint32_t step = nb->step[l];
    if (step == kPush) {
      stack[top++] = tos;
      tos = base + back_at[l];
      base += next_at[l];
    } else if (step == kPop) {
      base = tos;
      tos = stack[--top];
    } else {
      base += next_at[l];
    }
  }
}

// The second pass over a chunk's `count` blocks of nodes, eight at a time (padding lanes emit nothing
// and leave base and stack as they are). Its own function, with the emitter and the state in locals, so
// that the loop keeps them in registers.
// The blocks are those of s from block j0 on (nb, chain and prefetch point at block j0's).
template <class Emit>
__attribute__((noinline)) void walk_steps(const Steps& s, std::size_t j0, const NodeBlock* nb,
                                          const uint8_t* chain, const uint8_t* prefetch, std::size_t count,
                                          uint32_t* const stack, WalkState& state, Emit& emitter) {
  Emit emit = emitter;
  uint32_t base = state.base, tos = state.tos;
  std::size_t top = state.top;
  for (std::size_t j = 0; j < count; ++j, ++nb) {
    const std::size_t first = kLanes * (j0 + j);
    const uint32_t *own_at = s.own_at + first, *back_at = s.back_at + first, *next_at = s.next_at + first;
    if (chain[j]) {  // eight nodes with one child each (or padding): no stack
#pragma GCC unroll 8
      for (std::size_t l = 0; l < kLanes; ++l) {
        emit(nb->own[l], base + own_at[l]);
        base += next_at[l];
      }
      continue;
    }
    if (__builtin_expect(prefetch[j] != 0, 0))
      general_block<true>(own_at, back_at, next_at, nb, prefetch[j], stack, base, tos, top, emit);
    else
      general_block<false>(own_at, back_at, next_at, nb, 0, stack, base, tos, top, emit);
  }
  state.base = base;
  state.top = top;
  state.tos = tos;
  emitter = emit;
}

// The second pass over one node alone (chunk position i, lane l of its block nb), where a block is
// only partly in the walked range: general_block's steps, without prefetching.
template <class Emit>
inline void walk_lane(const Steps& s, std::size_t i, const NodeBlock& nb, std::size_t l,
                      uint32_t* const stack, WalkState& state, Emit& emit) {
  emit(nb.own[l], state.base + s.own_at[i]);
  const uint32_t step = nb.step[l];
  if (step == kPush) {
    stack[state.top++] = state.tos;
    state.tos = state.base + s.back_at[i];
    state.base += s.next_at[i];
  } else if (step == kPop) {
    state.base = state.tos;
    state.tos = stack[--state.top];
  } else {
    state.base += s.next_at[i];
  }
}

// The first pass's view terms for the tree t (unit: output values per triangle).
ViewTerms view_terms(const FlatTree& t, const View& view, uint32_t unit) {
  double x[3], w, error;
  bool in_range = true;
  const double* v = view.orthographic ? view.direction : view.eye;
  for (int k = 0; k < 3; ++k)
    in_range = in_range && (t.exact ? detail::in_exact_range(v[k]) : std::fabs(v[k]) <= kRoundedLimit);
  if (view.orthographic) {
    for (int k = 0; k < 3; ++k) x[k] = -v[k];
    w = 0;
    error = t.orthographic_error;
  } else {
    for (int k = 0; k < 3; ++k) x[k] = v[k] - t.origin[k];
    w = 1;
    error = t.perspective_error;
  }
  const double x1 = std::fabs(x[0]) + std::fabs(x[1]) + std::fabs(x[2]);
  double bound = (0x1p-21 * (x1 + w * t.largest_b) + error + 0x1p-140) * (1 + 0x1p-20);
  if (!in_range || !(x1 <= 0x1p100) || !(bound <= 0x1p100)) bound = INFINITY;
  ViewTerms terms;
  for (int k = 0; k < 3; ++k) terms.x[k] = static_cast<float>(x[k]);
  terms.w = static_cast<float>(w);
  terms.bound = static_cast<float>(bound);
  if (static_cast<double>(terms.bound) < bound) terms.bound = std::nextafter(terms.bound, INFINITY);
  terms.unit = unit;
  return terms;
}

// The side of flat node `node` from its model node's own test (where the float plane cannot decide).
inline bool exact_side(const FlatTree& t, const BspModel& model, const View& view, std::size_t node) {
  const BspNode& bn = model.nodes[t.model_node[node]];
  return t.exact ? ExactSide()(bn, view) : RoundedSide()(bn, view);
}

// The flat walk: the order of walk(), the node's own test only when the float plane cannot decide.
// emit(count, position) writes the next `count` triangles in preorder from output value `position` on
// (Emit::kUnit values per triangle). walk_flat_range walks one subtree, the flat nodes [begin, end),
// whose range of the output starts at value `base` (it never reads or writes outside the subtree, and
// calls emit for its nodes only); walk_flat the whole tree. With `sides` (flat_sides' bits for this
// view) the walk takes the sides from there instead of testing the planes again.
template <class Emit>
void walk_flat_range(const FlatTree& t, const BspModel& model, const View& view, const ViewTerms& terms,
                     Emit& emit, std::size_t begin, std::size_t end, uint32_t base,
                     const uint8_t* sides = nullptr);

template <class Emit>
void walk_flat(const FlatTree& t, const BspModel& model, const View& view, Emit emit) {
  if (t.nodes == 0) return;
  walk_flat_range(t, model, view, view_terms(t, view, Emit::kUnit), emit, 0, t.nodes, 0);
}

template <class Emit>
void walk_flat_range(const FlatTree& t, const BspModel& model, const View& view, const ViewTerms& terms,
                     Emit& emit, std::size_t begin, std::size_t end, uint32_t base, const uint8_t* sides) {
  const StepKernel first_pass = step_kernel(kernel_in_use());
  const SideStepKernel known_sides = side_step_kernel(kernel_in_use());

  // The stack: slot 0, which the last leaf pops, then the pending bases below the register top.
  Scratch& scratch = this_thread_scratch(std::size_t(t.max_pending) + 2);
  uint32_t* const stack = scratch.stack.data();
  Steps& steps = *scratch.steps;
  stack[0] = 0;
  WalkState state;
  state.base = base;
  const bool to_the_last = end == t.nodes;  // the lanes after end are padding, walked as no-ops

  for (std::size_t first = begin / kLanes * kLanes; first < end; first += kChunk) {
    const std::size_t len = std::min(kChunk, end - first), blocks = (len + kLanes - 1) / kLanes;
    const NodeBlock* const chunk = t.blocks.data() + first / kLanes;
    if (sides) {
      known_sides(chunk, blocks, sides + first / kLanes, terms.unit, steps);
    } else {
      first_pass(chunk, blocks, terms, steps);
      for (std::size_t j = 0; j < blocks; ++j) {
        for (unsigned open = steps.undecided[j]; open != 0; open &= open - 1) {
          const std::size_t l = static_cast<std::size_t>(__builtin_ctz(open)), i = kLanes * j + l;
          if (i >= len) break;  // padding lanes
          lane_steps(chunk[j], l, exact_side(t, model, view, first + i) ? ~0u : 0u, terms.unit, i, steps);
        }
      }
    }
    // Whole blocks in the range go through walk_steps, the nodes of a block partly in it one by one.
    for (std::size_t i = first < begin ? begin - first : 0; i < len;) {
      if (i % kLanes == 0 && (i + kLanes <= len || to_the_last)) {
        const std::size_t j = i / kLanes, stop = to_the_last ? blocks : len / kLanes;
        walk_steps(steps, j, chunk + j, t.chain.data() + first / kLanes + j,
                   t.prefetch.data() + first / kLanes + j, stop - j, stack, state, emit);
        i = kLanes * stop;
      } else {
        walk_lane(steps, i, chunk[i / kLanes], i % kLanes, stack, state, emit);
        ++i;
      }
    }
  }
}

// Every cache line of out[0, count) (a subtree's output range), for writing.
inline void prefetch_range(const uint32_t* from, uint32_t count) {
  if (count == 0) return;
  const char* p = reinterpret_cast<const char*>(from);
  const char* const end = reinterpret_cast<const char*>(from + count);
  for (; p < end; p += 64) __builtin_prefetch(p, 1, 3);
  __builtin_prefetch(end - 1, 1, 3);
}

// The emitters of walk_flat: the node's triangles in preorder (the model's, or the copy in preorder),
// written at their place in the output.
struct EmitIds {
  static constexpr uint32_t kUnit = 1;  // positions in ids
  uint32_t* out;
  const uint32_t* ids;  // null: the ids are the preorder positions themselves
  uint32_t next;        // preorder position of the next node's first triangle
  void prefetch(uint32_t position, uint32_t count) const { prefetch_range(out + position, count); }
  void operator()(uint32_t count, uint32_t position) {
    uint32_t* dst = out + position;
    if (ids)
      for (uint32_t k = 0; k < count; ++k) dst[k] = ids[next + k];
    else
      for (uint32_t k = 0; k < count; ++k) dst[k] = next + k;
    next += count;
  }
};

struct EmitIndices {
  static constexpr uint32_t kUnit = 3;  // positions in indices
  uint32_t* out;
  const uint32_t* from;  // the next node's first index
  void prefetch(uint32_t position, uint32_t count) const { prefetch_range(out + position, 3 * count); }
  void operator()(uint32_t count, uint32_t position) {
    uint32_t* dst = out + position;
    if (__builtin_expect(count == 1, 1)) {  // the common cases, without the loop
      std::memcpy(dst, from, 12);
      from += 3;
      return;
    }
    if (count == 2) {  // 24 bytes: 16 and the last 8
      std::memcpy(dst, from, 16);
      std::memcpy(dst + 4, from + 4, 8);
      from += 6;
      return;
    }
    // 16 bytes at a time, the last 16 overlapping the ones before (count 0 copies nothing).
    const std::size_t bytes = 12 * static_cast<std::size_t>(count);
    if (bytes >= 16) {
      const auto* src = reinterpret_cast<const unsigned char*>(from);
      auto* to = reinterpret_cast<unsigned char*>(dst);
      for (std::size_t o = 0; o + 16 < bytes; o += 16) std::memcpy(to + o, src + o, 16);
      std::memcpy(to + bytes - 16, src + bytes - 16, 16);
    }
    from += 3 * static_cast<std::size_t>(count);
  }
};

// An emitter of walk_flat that also records where the unresolved nodes' triangles land: (preorder
// position of the node's first triangle, output position). Nodes with triangles are emitted in
// preorder, so a node is recognised by its first preorder position alone.
struct Landed {
  uint32_t first, position;
};
template <class Emit>
struct RecordUnresolved {
  static constexpr uint32_t kUnit = Emit::kUnit;
  Emit emit;
  const uint32_t* starts;  // Tables::unresolved_first, from the next one not reached
  std::vector<Landed>* landed;
  uint32_t next = 0;  // preorder position of the next node's first triangle
  void prefetch(uint32_t position, uint32_t count) const { emit.prefetch(position, count); }
  void operator()(uint32_t count, uint32_t position) {
    if (count != 0 && next == *starts) {
      landed->push_back({next, position});
      ++starts;
    }
    next += count;
    emit(count, position);
  }
};

// An emitter of walk_flat that also records, per node walked, the output position of its triangles.
template <class Emit>
struct RecordPositions {
  static constexpr uint32_t kUnit = Emit::kUnit;
  Emit emit;
  uint32_t* positions;  // the next node's
  void prefetch(uint32_t position, uint32_t count) const { emit.prefetch(position, count); }
  void operator()(uint32_t count, uint32_t position) {
    *positions++ = position;
    emit(count, position);
  }
};

// After the walk: each unresolved node's triangles re-sorted by centroid depth where they landed,
// written as ids (unit 1) or indices (unit 3).
template <uint32_t kUnit>
void sort_unresolved(const BspModel& model, const FlatTree& t, const View& view,
                     const std::vector<Landed>& landed, uint32_t* out) {
  thread_local std::vector<uint32_t> ids;
  std::size_t u = 0;
  for (const Landed& l : landed) {
    while (t.unresolved_first[u] != l.first) ++u;
    const uint32_t count = t.unresolved_count[u];
    ids.resize(count);
    for (uint32_t k = 0; k < count; ++k)
      ids[k] = t.preorder_ids.empty() ? l.first + k : t.preorder_ids[l.first + k];
    detail::sort_by_centroid_depth(model, view, ids.data(), count);
    uint32_t* dst = out + l.position;
    for (uint32_t k = 0; k < count; ++k)
      if (kUnit == 1)
        dst[k] = ids[k];
      else
        std::memcpy(dst + 3 * k, &model.indices[3 * static_cast<std::size_t>(ids[k])], 3 * sizeof(uint32_t));
  }
}

}  // namespace

namespace detail {

void flat_subtree_indices(const FlatTree& t, const BspModel& model, const View& view, const Subtree* subtrees,
                          std::size_t count, const uint32_t* from, uint32_t* out, uint32_t* positions,
                          const uint8_t* sides) {
  if (count == 0) return;
  const ViewTerms terms = view_terms(t, view, EmitIndices::kUnit);
  for (std::size_t k = 0; k < count; ++k) {
    const Subtree& s = subtrees[k];
    RecordPositions<EmitIndices> emit{EmitIndices{out, from + 3 * std::size_t(s.first_triangle)},
                                      positions + s.top};
    walk_flat_range(t, model, view, terms, emit, s.top, s.end, s.base, sides);
  }
}

void flat_sides(const FlatTree& t, const BspModel& model, const View& view, uint8_t* sides) {
  if (t.nodes == 0) return;
  const ViewTerms terms = view_terms(t, view, 1);
  const SideKernel first_pass = side_kernel(kernel_in_use());
  uint8_t undecided[kChunk / kLanes];
  for (std::size_t first = 0; first < t.nodes; first += kChunk) {
    const std::size_t len = std::min(kChunk, t.nodes - first), blocks = (len + kLanes - 1) / kLanes;
    uint8_t* const front = sides + first / kLanes;
    first_pass(t.blocks.data() + first / kLanes, blocks, terms, front, undecided);
    for (std::size_t j = 0; j < blocks; ++j)
      for (unsigned open = undecided[j]; open != 0; open &= open - 1) {
        const unsigned l = static_cast<unsigned>(__builtin_ctz(open));
        const std::size_t i = kLanes * j + l;
        if (i >= len) break;  // padding lanes (their front bits are 0: NaN planes)
        const uint8_t bit = static_cast<uint8_t>(1u << l);
        front[j] =
            static_cast<uint8_t>(exact_side(t, model, view, first + i) ? front[j] | bit : front[j] & ~bit);
      }
  }
}

bool order_kernel_supported(OrderKernel kernel) {
  switch (kernel) {
    case OrderKernel::Scalar:
      return true;
#if defined(LUCENT_ORDER_KERNELS_X86)
    case OrderKernel::Avx2:
      __builtin_cpu_init();
      return __builtin_cpu_supports("avx2");
#endif
    default:
      return false;
  }
}

OrderKernel order_kernel() {
  return kernel_in_use();
}

void use_prefetch_limit(uint32_t triangles) {
  prefetch_limit() = triangles;
}
uint32_t default_prefetch_limit() {
  return kPrefetchTriangles;
}

void use_order_kernel(OrderKernel kernel) {
  if (!order_kernel_supported(kernel)) throw std::invalid_argument("use_order_kernel: not supported here");
  kernel_in_use() = kernel;
}

const char* order_kernel_name(OrderKernel kernel) {
  switch (kernel) {
    case OrderKernel::Scalar:
      return "scalar";
    case OrderKernel::Avx2:
      return "avx2";
  }
  return "unknown";
}

}  // namespace detail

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
  // (Positions in indices, 3 per triangle, are uint32.)
  if (nn >= (std::size_t(1) << 31) || n >= (std::size_t(1) << 30))
    throw std::invalid_argument("BackToFrontOrder: 2^31 nodes or 2^30 translucent triangles or more");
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
  struct Flat {
    float plane[4];
    uint32_t own, back_child;  // back_child: its flat index (0: none)
    bool has_front;
  };
  std::vector<Pending> pending = {{static_cast<uint32_t>(model.root), kEmitBit, 0, false}};
  std::vector<uint8_t> seen(nn, 0);
  std::vector<Flat> flat;
  flat.reserve(nn);
  t->model_node.reserve(nn);
  std::size_t left = n, next_triangle = 0;
  bool in_preorder = true;  // each node's range starts where the previous node's ended
  while (!pending.empty()) {
    const Pending p = pending.back();
    pending.pop_back();
    if (seen[p.node]) not_a_tree();
    seen[p.node] = 1;
    const uint32_t i = static_cast<uint32_t>(flat.size());
    if (p.parent != kEmitBit) {
      if (p.is_back)
        flat[p.parent].back_child = i;
      else
        flat[p.parent].has_front = true;  // popped right after its parent: i == parent + 1
    }
    const BspNode& bn = model.nodes[p.node];
    check_range(bn, n, left);
    in_preorder = in_preorder && (bn.triangle_count == 0 || bn.first_triangle == next_triangle);
    if (bn.unresolved && bn.triangle_count > 0) {
      t->unresolved_first.push_back(static_cast<uint32_t>(next_triangle));
      t->unresolved_count.push_back(bn.triangle_count);
    }
    next_triangle += bn.triangle_count;
    Flat f{};
    const PlaneErrors e = flatten_plane(bn, t->exact, t->origin, f.plane);
    if (std::isfinite(f.plane[3])) t->largest_b = std::max(t->largest_b, double(std::fabs(f.plane[3])));
    t->perspective_error = std::max(t->perspective_error, e.perspective);
    t->orthographic_error = std::max(t->orthographic_error, e.orthographic);
    f.own = bn.triangle_count;
    flat.push_back(f);
    t->model_node.push_back(p.node);
    t->max_pending = std::max(t->max_pending, p.open);
    for (int32_t child : {bn.back, bn.front})
      if (child != kNoChild && (child < 0 || static_cast<std::size_t>(child) >= nn)) not_a_tree();
    // The front subtree is walked while the back one waits.
    const uint32_t both = bn.front != kNoChild && bn.back != kNoChild ? 1 : 0;
    if (bn.back != kNoChild) pending.push_back({static_cast<uint32_t>(bn.back), i, p.open, true});
    if (bn.front != kNoChild) pending.push_back({static_cast<uint32_t>(bn.front), i, p.open + both, false});
  }
  if (left != 0) bad_ranges();
  if (!t->unresolved_first.empty()) {
    check_positions(model);
    t->unresolved_first.push_back(std::numeric_limits<uint32_t>::max());  // never a position (n < 2^30)
  }

  // The blocks; subtree sizes from the last node back (children come after parents in preorder).
  t->nodes = flat.size();
  t->blocks.resize((t->nodes + kLanes - 1) / kLanes);
  for (NodeBlock& nb : t->blocks) {
    for (float* component : {nb.a0, nb.a1, nb.a2, nb.b})
      std::fill(component, component + kLanes, std::numeric_limits<float>::quiet_NaN());
    for (uint32_t* links : {nb.front, nb.back, nb.own, nb.step}) std::fill(links, links + kLanes, 0u);
  }
  std::vector<uint32_t> total(t->nodes);
  for (std::size_t i = t->nodes; i-- > 0;) {
    const Flat& f = flat[i];
    NodeBlock& nb = t->blocks[i / kLanes];
    const std::size_t l = i % kLanes;
    const bool has_front = f.has_front, has_back = f.back_child != 0;
    nb.a0[l] = f.plane[0];
    nb.a1[l] = f.plane[1];
    nb.a2[l] = f.plane[2];
    nb.b[l] = f.plane[3];
    const uint32_t front = has_front ? total[i + 1] : 0, back = has_back ? total[f.back_child] : 0;
    nb.front[l] = front | (has_front ? kFrontNext : 0);
    nb.back[l] = back;
    nb.own[l] = f.own;
    nb.step[l] = has_front && has_back ? kPush : !has_front && !has_back ? kPop : 0;
    total[i] = f.own + front + back;  // no overflow: they add up to translucent_triangles (< 2^30)
  }

  // Prefetch roots (see kPrefetchTriangles): subtrees of limit/4 to limit triangles under a bigger one.
  t->prefetch.assign(t->blocks.size(), 0);
  if (const uint32_t limit = prefetch_limit(); limit > 0)
    for (std::size_t i = 0; i < t->nodes; ++i) {
      if (total[i] <= limit) continue;
      for (const std::size_t c : {flat[i].has_front ? i + 1 : 0, std::size_t(flat[i].back_child)})
        if (c != 0 && total[c] <= limit && 4 * std::size_t(total[c]) > limit)
          t->prefetch[c / kLanes] |= static_cast<uint8_t>(1u << (c % kLanes));
    }

  t->chain.resize(t->blocks.size());
  for (std::size_t j = 0; j < t->blocks.size(); ++j) {
    const uint32_t* step = t->blocks[j].step;
    t->chain[j] =
        std::all_of(step, step + kLanes, [](uint32_t s) { return s == 0; }) && t->prefetch[j] == 0 ? 1 : 0;
  }

  // Triangles in preorder, when the model does not already keep them so.
  if (!in_preorder) {
    t->preorder_ids.reserve(n);
    t->preorder_indices.reserve(3 * n);
    for (uint32_t node : t->model_node) {
      const BspNode& bn = model.nodes[node];
      for (uint32_t k = 0; k < bn.triangle_count; ++k) {
        const uint32_t id = bn.first_triangle + k;
        t->preorder_ids.push_back(id);
        t->preorder_indices.insert(t->preorder_indices.end(), &model.indices[3 * std::size_t(id)],
                                   &model.indices[3 * std::size_t(id)] + 3);
      }
    }
  }
  tables_ = std::move(t);
}

std::size_t BackToFrontOrder::node_bytes() const {
  return tables_ ? tables_->blocks.size() * (sizeof(NodeBlock) + 2) : 0;  // + chain and prefetch bytes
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
  const uint32_t* ids = tables_->preorder_ids.empty() ? nullptr : tables_->preorder_ids.data();
  if (tables_->unresolved_count.empty()) {
    walk_flat(*tables_, *model_, view, EmitIds{out, ids, 0});
    return;
  }
  thread_local std::vector<Landed> landed;
  landed.clear();
  walk_flat(*tables_, *model_, view,
            RecordUnresolved<EmitIds>{EmitIds{out, ids, 0}, tables_->unresolved_first.data(), &landed});
  sort_unresolved<1>(*model_, *tables_, view, landed, out);
}

void BackToFrontOrder::indices(const View& view, uint32_t* out) const {
  if (!tables_) return;
  check_unchanged(*model_, *tables_, triangles_);
  const uint32_t* from =
      tables_->preorder_indices.empty() ? model_->indices.data() : tables_->preorder_indices.data();
  if (tables_->unresolved_count.empty()) {
    walk_flat(*tables_, *model_, view, EmitIndices{out, from});
    return;
  }
  thread_local std::vector<Landed> landed;
  landed.clear();
  walk_flat(*tables_, *model_, view,
            RecordUnresolved<EmitIndices>{EmitIndices{out, from}, tables_->unresolved_first.data(), &landed});
  sort_unresolved<3>(*model_, *tables_, view, landed, out);
}

const char* order_method_name(OrderMethod method) {
  switch (method) {
    case OrderMethod::Bsp:
      return "bsp";
    case OrderMethod::Unsorted:
      return "unsorted";
    case OrderMethod::Object:
      return "object";
    case OrderMethod::Triangle:
      return "triangle";
  }
  return "unknown";
}

OrderMethod parse_order_method(const std::string& name) {
  for (OrderMethod m : {OrderMethod::Bsp, OrderMethod::Unsorted, OrderMethod::Object, OrderMethod::Triangle})
    if (name == order_method_name(m)) return m;
  throw std::invalid_argument("unknown order method '" + name +
                              "' (expected bsp, unsorted, object or triangle)");
}

}  // namespace lucent
