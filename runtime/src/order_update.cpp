// order_update.cpp — the BSP order kept from frame to frame (OrderUpdate in lucent/scene_order.hpp):
// only the subtrees of the topmost nodes whose plane the eye crossed are written anew.
//
// In the back-to-front order of a BSP tree (Fuchs, Kedem, Naylor 1980) a subtree's triangles are one
// contiguous range: with the viewer in front of node N, N's range holds its back subtree, its own
// triangles, its front subtree; behind, the reverse. Where the range starts depends on the sides of N's
// ancestors only. So between two views, a node none of whose ancestors changed side keeps its range's
// start, and if its own side did not change either, its own triangles stay where they were; only the
// subtrees of the topmost changed nodes need writing. The prepared tables of BackToFrontOrder (flat
// nodes in preorder, flat_tree.hpp) give each node's subtree sizes; this file adds, per flat node, the
// node count of its subtree (so that a subtree is the flat nodes [i, i + span)), the preorder position
// of its first triangle, and the start of its range for the last view.
#include <algorithm>
#include <cstring>
#include <stdexcept>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "flat_tree.hpp"
#include "lucent/scene_order.hpp"

namespace lucent {

using detail::FlatTree;
using detail::kFrontNext;
using detail::kLanes;
using detail::NodeBlock;

namespace {

// Copies 16 values from `from` to `to`; bit k of the result: to[k] differed from from[k] before.
inline uint32_t copy_differing(uint32_t* to, const uint32_t* from) {
#if defined(__SSE2__)
  uint32_t equal = 0;
  for (int q = 0; q < 4; ++q) {
    auto* const at = reinterpret_cast<__m128i*>(to + 4 * q);
    const __m128i x = _mm_loadu_si128(at),
                  y = _mm_loadu_si128(reinterpret_cast<const __m128i*>(from + 4 * q));
    equal |= static_cast<uint32_t>(_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(x, y)))) << (4 * q);
    _mm_storeu_si128(at, y);
  }
  return ~equal & 0xffffu;
#else
  uint32_t differ = 0;
  for (int k = 0; k < 16; ++k) {
    differ |= uint32_t(to[k] != from[k]) << k;
    to[k] = from[k];
  }
  return differ;
#endif
}

}  // namespace

struct OrderUpdate::State {
  const BspModel* model = nullptr;
  const FlatTree* tree = nullptr;
  const uint32_t* from = nullptr;  // the translucent indices in preorder
  std::vector<uint32_t> span;      // per flat node: nodes in its subtree
  std::vector<uint32_t> first;     // per flat node: preorder position of its first triangle
  std::vector<uint32_t> position;  // per flat node (and padding lane): where its triangles went, last view
                                   // (in values, 3 per triangle)
  // Per node block, bit l: the viewer in front of flat node 8 j + l, for the last view and the new one.
  // Padded to whole 64-bit words (padding 0 in both).
  std::vector<uint8_t> sides, next_sides;
  std::vector<uint32_t> unresolved;       // flat nodes that are unresolved leaves
  std::vector<uint32_t> next;             // the rewritten ranges' new values, at their place in the buffer
  std::vector<detail::Subtree> subtrees;  // scratch: the subtrees to write anew
  std::vector<ByteRange> rewritten;       // scratch: the rewritten ranges (in triangles)
  std::vector<uint32_t> edges;            // scratch: where the runs of changed values open and close
  std::vector<uint32_t> ids;              // scratch: an unresolved leaf's triangles

  // kPush: both children; 0: one child, the front one when kFrontNext says so; kPop: a leaf.
  static bool has_back(const NodeBlock& nb, std::size_t l) {
    return nb.step[l] == detail::kPush || (nb.step[l] == 0 && (nb.front[l] & kFrontNext) == 0);
  }
  bool in_front(const std::vector<uint8_t>& s, uint32_t i) const {
    return (s[i / kLanes] >> (i % kLanes)) & 1u;
  }
  uint32_t total(uint32_t i) const {
    const NodeBlock& nb = tree->blocks[i / kLanes];
    const std::size_t l = i % kLanes;
    return (nb.front[l] & ~kFrontNext) + nb.back[l] + nb.own[l];
  }

  // Each unresolved leaf's triangles sorted by centroid depth for `view`, at their place in out.
  void sort_unresolved(const View& view, uint32_t* out, bool record) {
    for (uint32_t i : unresolved) {
      const uint32_t count = tree->blocks[i / kLanes].own[i % kLanes], at = position[i] / 3;
      ids.resize(count);
      for (uint32_t k = 0; k < count; ++k)
        ids[k] = tree->preorder_ids.empty() ? first[i] + k : tree->preorder_ids[first[i] + k];
      detail::sort_by_centroid_depth(*model, view, ids.data(), count);
      for (uint32_t k = 0; k < count; ++k)
        std::memcpy(out + 3 * (std::size_t(at) + k), &model->indices[3 * std::size_t(ids[k])], 12);
      if (record) rewritten.push_back({at, count});
    }
  }
};

OrderUpdate::OrderUpdate() = default;
OrderUpdate::OrderUpdate(OrderUpdate&&) noexcept = default;
OrderUpdate& OrderUpdate::operator=(OrderUpdate&&) noexcept = default;
OrderUpdate::~OrderUpdate() = default;

OrderUpdate::OrderUpdate(const BspModel& model) : full_(model), state_(std::make_unique<State>()) {
  State& s = *state_;
  const FlatTree& t = *full_.tables_;
  s.model = &model;
  s.tree = &t;
  s.from = t.preorder_indices.empty() ? model.indices.data() : t.preorder_indices.data();
  const uint32_t n = static_cast<uint32_t>(t.nodes);
  s.span.assign(n, 1);
  s.first.resize(n);
  s.position.assign(kLanes * t.blocks.size(), 0);
  const std::size_t bytes = (t.blocks.size() + 7) / 8 * 8;
  s.sides.assign(bytes, 0);
  s.next_sides.assign(bytes, 0);
  s.next.resize(index_count());
  uint32_t position = 0;
  std::size_t u = 0;
  for (uint32_t i = 0; i < n; ++i) {
    s.first[i] = position;
    const uint32_t own = t.blocks[i / kLanes].own[i % kLanes];
    if (own != 0 && u < t.unresolved_count.size() && t.unresolved_first[u] == position) {
      s.unresolved.push_back(i);
      ++u;
    }
    position += own;
  }
  // Children follow their parent in preorder: spans from the last node back.
  for (uint32_t i = n; i-- > 0;) {
    const NodeBlock& nb = t.blocks[i / kLanes];
    const std::size_t l = i % kLanes;
    const bool has_front = (nb.front[l] & kFrontNext) != 0;
    if (has_front) s.span[i] += s.span[i + 1];
    if (State::has_back(nb, l)) s.span[i] += s.span[i + 1 + (has_front ? s.span[i + 1] : 0)];
  }
}

void OrderUpdate::reset(const View& view, uint32_t* indices) {
  has_order_ = true;
  changed_bytes_ = index_count() * sizeof(uint32_t);
  rewritten_ = full_.triangle_count();
  changed_.assign(1, {0, changed_bytes_});
  if (changed_bytes_ == 0) {
    changed_.clear();
    return;
  }
  State& s = *state_;
  detail::flat_sides(*s.tree, *s.model, view, s.next_sides.data());
  const detail::Subtree all{0, static_cast<uint32_t>(s.tree->nodes), 0, 0};
  detail::flat_subtree_indices(*s.tree, *s.model, view, &all, 1, s.from, indices, s.position.data());
  s.sort_unresolved(view, indices, false);
  s.sides.swap(s.next_sides);
}

const std::vector<ByteRange>& OrderUpdate::update(const View& view, uint32_t* indices) {
  if (!has_order_) throw std::logic_error("OrderUpdate::update: no order yet (call reset first)");
  changed_.clear();
  changed_bytes_ = 0;
  rewritten_ = 0;
  if (index_count() == 0) return changed_;
  State& s = *state_;
  detail::flat_sides(*s.tree, *s.model, view, s.next_sides.data());

  // The topmost changed nodes, in preorder: the first changed bit at or after the end of the last
  // subtree written. Their subtrees are disjoint, so are their ranges.
  s.rewritten.clear();
  s.subtrees.clear();
  const uint32_t nodes = static_cast<uint32_t>(s.tree->nodes);
  const std::size_t words = s.sides.size() / 8;
  uint32_t covered = 0;  // flat nodes before this are written or unchanged
  for (std::size_t w = std::size_t(covered) / 64; w < words; w = std::max(w + 1, std::size_t(covered) / 64)) {
    uint64_t a, b;
    std::memcpy(&a, s.sides.data() + 8 * w, 8);
    std::memcpy(&b, s.next_sides.data() + 8 * w, 8);
    // The changed nodes of this word at or after `covered` (the ones before lie in a subtree taken).
    uint64_t x = a ^ b;
    if (covered > 64 * w) x &= ~uint64_t(0) << (covered - 64 * w);
    while (x != 0) {
      const uint32_t i = static_cast<uint32_t>(64 * w) + static_cast<uint32_t>(__builtin_ctzll(x));
      if (i >= nodes) break;
      // The subtree's range starts where it did: its own triangles were at base + K in front, base + F
      // behind (K, F the triangles of its back and front subtrees).
      const NodeBlock& nb = s.tree->blocks[i / kLanes];
      const std::size_t l = i % kLanes;
      const uint32_t base =
          s.position[i] - 3 * (s.in_front(s.sides, i) ? nb.back[l] : nb.front[l] & ~kFrontNext);
      s.subtrees.push_back({i, i + s.span[i], s.first[i], base});
      s.rewritten.push_back({base / 3, s.total(i)});
      covered = i + s.span[i];
      if (covered >= 64 * (w + 1)) break;
      x &= ~uint64_t(0) << (covered - 64 * w);
    }
  }
  detail::flat_subtree_indices(*s.tree, *s.model, view, s.subtrees.data(), s.subtrees.size(), s.from,
                               s.next.data(), s.position.data(), s.next_sides.data());
  s.sort_unresolved(view, s.next.data(), true);
  s.sides.swap(s.next_sides);

  // The rewritten ranges ascending (an unresolved leaf may lie inside a rewritten subtree), each copied
  // into the buffer 16 values at a time while compared with what was there; the runs of differing
  // values are reported. Each rewritten value is read and written once.
  std::sort(s.rewritten.begin(), s.rewritten.end(),
            [](const ByteRange& p, const ByteRange& q) { return p.offset < q.offset; });
  const uint32_t* from = s.next.data();
  // The differing values as one stream of bits over the buffer (0 between rewritten ranges): its
  // transitions, the values where a bit differs from the one before, are where the runs of changed
  // values open and close, alternately. They are collected 16 values at a time without a branch per
  // transition (a branch per run, mispredicted, cost more than the comparison), then paired.
  std::vector<uint32_t>& edges = s.edges;
  std::size_t n = 0;         // transitions so far (odd: a run is open)
  std::size_t read_end = 0;  // the end of the values read
  auto transitions = [&](std::size_t i, uint32_t differ, uint32_t length) {
    const uint32_t t = (differ ^ ((differ << 1) | uint32_t(n & 1))) & ((1u << length) - 1);
    if (t != 0) {
      uint32_t* const e = edges.data();
      const uint32_t at = static_cast<uint32_t>(i);
      for (uint32_t k = 0; k < 16; ++k) {
        e[n] = at + k;
        n += (t >> k) & 1u;
      }
    }
    read_end = i + length;
  };
  for (const ByteRange& r : s.rewritten) {
    const std::size_t end = 3 * (r.offset + r.size);
    std::size_t i = std::max(read_end, 3 * r.offset);
    if (i >= end) continue;
    rewritten_ += (end - i) / 3;
    if (edges.size() < n + (end - i) + 18) edges.resize(n + (end - i) + 18);
    if (i != read_end) transitions(read_end, 0, 1);  // the unchanged values between: a run closes
    constexpr std::size_t kBlock = 16;               // values compared at once (64 bytes)
    for (; i + kBlock <= end; i += kBlock) transitions(i, copy_differing(indices + i, from + i), kBlock);
    if (i < end) {
      uint32_t differ = 0;
      for (std::size_t k = i; k < end; ++k) {
        differ |= uint32_t(indices[k] != from[k]) << (k - i);
        indices[k] = from[k];
      }
      transitions(i, differ, static_cast<uint32_t>(end - i));
    }
  }
  if (n & 1) transitions(read_end, 0, 1);
  changed_.resize(n / 2);
  for (std::size_t k = 0; k < n / 2; ++k) {
    changed_[k].offset = edges[2 * k] * sizeof(uint32_t);
    changed_[k].size = (edges[2 * k + 1] - edges[2 * k]) * sizeof(uint32_t);
    changed_bytes_ += changed_[k].size;
  }
  return changed_;
}

}  // namespace lucent
