// order_update.cpp — the BSP order kept from frame to frame: only the subtrees of nodes whose plane the
// eye crossed are written again (see OrderUpdate in lucent/scene_order.hpp for why that is the full
// order, byte for byte).
#include <cstring>
#include <stdexcept>

#include "lucent/scene_order.hpp"
#include "node_side.hpp"

namespace lucent {
namespace {

constexpr uint32_t kEmitBit = 0x80000000u;  // stack entry: emit this node's block (its far side is done)

[[noreturn]] void not_a_tree(const char* why) {
  throw std::invalid_argument(std::string("OrderUpdate: ") + why + " (validate the model)");
}

}  // namespace

OrderUpdate::OrderUpdate(const BspModel& model) : model_(&model) {
  const std::size_t nodes = model.nodes.size();
  const std::size_t translucent = model.translucent_triangles;
  if (3 * translucent > model.indices.size()) not_a_tree("fewer indices than translucent triangles");
  if (nodes >= kEmitBit) not_a_tree("2^31 nodes or more");
  index_count_ = 3 * translucent;
  exact_ = detail::model_has_plane_points(model);
  subtree_.assign(nodes, 0);
  in_front_.assign(nodes, 0);
  if (model.root == kNoChild) {
    if (translucent != 0) not_a_tree("translucent triangles without a tree");
    return;
  }
  // Preorder from the root, each node once; then subtree sizes from the leaves up.
  std::vector<uint32_t> preorder;
  preorder.reserve(nodes);
  std::vector<uint8_t> seen(nodes, 0);
  walk_.assign(1, static_cast<uint32_t>(model.root));
  std::size_t total = 0;
  while (!walk_.empty()) {
    const uint32_t n = walk_.back();
    walk_.pop_back();
    if (n >= nodes || seen[n]) not_a_tree("the nodes are not a tree from root");
    seen[n] = 1;
    preorder.push_back(n);
    const BspNode& node = model.nodes[n];
    if (node.first_triangle > translucent || node.triangle_count > translucent - node.first_triangle)
      not_a_tree("a node's range passes the translucent triangles");
    total += node.triangle_count;
    for (int32_t child : {node.front, node.back})
      if (child != kNoChild) walk_.push_back(static_cast<uint32_t>(child));
  }
  if (total != translucent) not_a_tree("node ranges do not tile the translucent triangles");
  for (std::size_t k = preorder.size(); k-- > 0;) {
    const BspNode& node = model.nodes[preorder[k]];
    std::size_t size = node.triangle_count;
    for (int32_t child : {node.front, node.back})
      if (child != kNoChild) size += subtree_[static_cast<std::size_t>(child)];
    subtree_[preorder[k]] = static_cast<uint32_t>(size);
  }
}

void OrderUpdate::mark(std::size_t first, std::size_t count) {
  const std::size_t offset = 3 * sizeof(uint32_t) * first, size = 3 * sizeof(uint32_t) * count;
  changed_bytes_ += size;
  if (!changed_.empty() && changed_.back().offset + changed_.back().size == offset)
    changed_.back().size += size;
  else
    changed_.push_back({offset, size});
}

// The walk of back_to_front_indices over one subtree, writing from triangle `offset` on; with `compare`,
// a node's block is copied (and marked) only where it differs from what the buffer holds.
void OrderUpdate::rewrite(uint32_t root, std::size_t offset, const View& view, uint32_t* indices,
                          bool compare) {
  const BspModel& m = *model_;
  walk_.assign(1, root);
  std::size_t at = offset;
  while (!walk_.empty()) {
    const uint32_t item = walk_.back();
    walk_.pop_back();
    const bool emit_only = (item & kEmitBit) != 0;
    const uint32_t n = item & ~kEmitBit;
    const BspNode& node = m.nodes[n];
    if (!emit_only) {
      const bool front = detail::viewer_in_front(node, view, exact_);
      ++side_tests_;
      in_front_[n] = front;
      const int32_t nearer = front ? node.front : node.back;
      const int32_t farther = front ? node.back : node.front;
      if (nearer != kNoChild) walk_.push_back(static_cast<uint32_t>(nearer));
      if (farther != kNoChild) {
        walk_.push_back(n | kEmitBit);
        walk_.push_back(static_cast<uint32_t>(farther));
        continue;
      }
    }
    const std::size_t values = 3 * static_cast<std::size_t>(node.triangle_count);
    const uint32_t* from = &m.indices[3 * static_cast<std::size_t>(node.first_triangle)];
    uint32_t* to = indices + 3 * at;
    if (values != 0 && (!compare || std::memcmp(to, from, values * sizeof(uint32_t)) != 0)) {
      std::memcpy(to, from, values * sizeof(uint32_t));
      if (compare) mark(at, node.triangle_count);
    }
    at += node.triangle_count;
  }
}

void OrderUpdate::reset(const View& view, uint32_t* indices) {
  changed_.clear();
  changed_bytes_ = 0;
  side_tests_ = 0;
  has_order_ = true;
  if (model_ == nullptr || model_->root == kNoChild) return;
  rewrite(static_cast<uint32_t>(model_->root), 0, view, indices, false);
  mark(0, model_->translucent_triangles);
}

const std::vector<ByteRange>& OrderUpdate::update(const View& view, uint32_t* indices) {
  if (!has_order_) throw std::logic_error("OrderUpdate::update: no order yet (call reset first)");
  changed_.clear();
  changed_bytes_ = 0;
  side_tests_ = 0;
  if (model_ == nullptr || model_->root == kNoChild) return changed_;
  const BspModel& m = *model_;
  auto size = [&](int32_t n) {
    return n == kNoChild ? std::size_t(0) : std::size_t(subtree_[std::size_t(n)]);
  };
  // Top-down, far subtree first, so that the changed ranges come out ascending.
  stack_.assign(1, {static_cast<uint32_t>(m.root), 0});
  while (!stack_.empty()) {
    const auto [n, offset] = stack_.back();
    stack_.pop_back();
    const BspNode& node = m.nodes[n];
    const bool front = detail::viewer_in_front(node, view, exact_);
    ++side_tests_;
    if (front != static_cast<bool>(in_front_[n])) {
      rewrite(n, offset, view, indices, true);
      continue;
    }
    const int32_t nearer = front ? node.front : node.back;
    const int32_t farther = front ? node.back : node.front;
    if (nearer != kNoChild)
      stack_.push_back({static_cast<uint32_t>(nearer), offset + size(farther) + node.triangle_count});
    if (farther != kNoChild) stack_.push_back({static_cast<uint32_t>(farther), offset});
  }
  return changed_;
}

}  // namespace lucent
