// flat_tree.hpp — BackToFrontOrder's prepared tree (traversal.cpp builds and walks it), shared with
// OrderUpdate (order_update.cpp), which keeps an order from frame to frame on the same tables.
//
// The flat nodes are the model's nodes in preorder from the root, front child first: a node's front
// child is the next flat node, and its subtree is the flat nodes [i, i + its node count). Triangle
// counts of both subtrees give every subtree's output range without a walk (traversal.cpp explains the
// offsets).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "lucent/runtime.hpp"

namespace lucent::detail {

// In NodeBlock::front, above F (< 2^31): the front child comes next (else the back child, or a pop).
constexpr uint32_t kFrontNext = 0x80000000u;
// NodeBlock::step: how the walk's stack of pending back subtrees changes at the node.
constexpr uint32_t kPush = 1;           // both children: the back subtree's base waits on the stack
constexpr uint32_t kPop = 0xffffffffu;  // a leaf (-1): the next node is the latest pending back subtree

// Eight consecutive flat nodes, component by component (for SIMD): 32 bytes per node. Padding lanes
// (after the last node) have NaN planes and zero links, and are never walked.
constexpr std::size_t kLanes = 8;
struct NodeBlock {
  float a0[kLanes], a1[kLanes], a2[kLanes], b[kLanes];  // the float planes (see above)
  uint32_t front[kLanes];                               // F: triangles in the front subtree, | kFrontNext
  uint32_t back[kLanes];                                // K: triangles in the back subtree
  uint32_t own[kLanes];                                 // c: the node's own triangles
  uint32_t step[kLanes];                                // kPush, kPop, or 0 (one child)
};
static_assert(sizeof(NodeBlock) == 32 * kLanes, "32 bytes per node");

struct FlatTree {
  std::vector<NodeBlock> blocks;     // preorder from the root, front child first
  std::vector<uint8_t> chain;        // per block: 1 if none of its nodes pushes, pops or prefetches
  std::vector<uint8_t> prefetch;     // per block: bit l if node l is a prefetch root (kPrefetchTriangles)
  std::size_t nodes = 0;             // flat nodes (the last block may be partly padding)
  std::vector<uint32_t> model_node;  // the model node of each flat node, for the fallback test
  // Empty when the model's triangle ranges are in preorder (the builder's output): then the walk reads
  // the model's own index buffer. Otherwise the translucent triangles' ids and indices in preorder.
  std::vector<uint32_t> preorder_ids, preorder_indices;
  double origin[3] = {0, 0, 0};
  double perspective_error = 0;   // E for eye points
  double orthographic_error = 0;  // E for view directions
  double largest_b = 0;           // the largest |b| of a float plane
  bool exact = true;              // the model has plane points (ExactSide), else RoundedSide
  uint32_t max_pending = 0;       // back subtrees pending at once in the walk (at most depth - 1)
  std::size_t model_nodes = 0, model_indices = 0;  // to notice a model changed after preparation
  // The unresolved nodes (the split budget), in preorder: the preorder position of each one's first
  // triangle, then a sentinel; and each one's triangle count. Empty when there are none.
  std::vector<uint32_t> unresolved_first, unresolved_count;
};

/// Bit l of sides[j] (j < blocks.size()): the viewer of `view` is in front of flat node 8 j + l, decided
/// exactly as BackToFrontOrder decides it (the float filter of the first pass with the same roundings,
/// the model node's exact test where it cannot decide). Padding lanes get 0.
void flat_sides(const FlatTree& tree, const BspModel& model, const View& view, uint8_t* sides);

/// A subtree for flat_subtree_indices: the flat nodes [top, end) (end = top + its node count), the
/// preorder position of its first triangle, and the output value where its range starts for the view.
struct Subtree {
  uint32_t top, end, first_triangle, base;
};
/// BackToFrontOrder::indices for some subtrees only: each written into out from its base on, its
/// triangles read in preorder from from + 3 first_triangle. positions[i] gets the output value where
/// flat node i's own triangles go; a subtree that ends at the last node sets the padding lanes of the
/// last block too, so size positions to whole blocks.
/// With `sides` (the view's flat_sides bits) the walk takes the sides from there instead of testing
/// the planes again.
void flat_subtree_indices(const FlatTree& tree, const BspModel& model, const View& view,
                          const Subtree* subtrees, std::size_t count, const uint32_t* from, uint32_t* out,
                          uint32_t* positions, const uint8_t* sides = nullptr);

/// baseline_sort.cpp: ids[0, count) far to near by centroid depth, ties by id (the triangle order).
void sort_by_centroid_depth(const BspModel& m, const View& view, uint32_t* ids, std::size_t count);

}  // namespace lucent::detail

namespace lucent {
struct BackToFrontOrder::Tables : detail::FlatTree {};
}  // namespace lucent
