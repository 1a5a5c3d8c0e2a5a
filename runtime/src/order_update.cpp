// order_update.cpp — the BSP order kept from frame to frame: the full order of the new view, and only
// the values that differ from the previous buffer copied into it (why by value: OrderUpdate in
// lucent/scene_order.hpp).
#include <cstring>
#include <stdexcept>

#include "lucent/scene_order.hpp"

namespace lucent {

OrderUpdate::OrderUpdate(const BspModel& model) : full_(model), next_(3 * full_.triangle_count()) {}

void OrderUpdate::reset(const View& view, uint32_t* indices) {
  full_.indices(view, indices);
  has_order_ = true;
  changed_.assign(1, {0, index_count() * sizeof(uint32_t)});
  changed_bytes_ = changed_[0].size;
  if (changed_bytes_ == 0) changed_.clear();
}

const std::vector<ByteRange>& OrderUpdate::update(const View& view, uint32_t* indices) {
  if (!has_order_) throw std::logic_error("OrderUpdate::update: no order yet (call reset first)");
  changed_.clear();
  changed_bytes_ = 0;
  const std::size_t n = index_count();
  full_.indices(view, next_.data());
  const uint32_t* from = next_.data();
  constexpr std::size_t kBlock = 16;       // values compared at once (64 bytes)
  std::size_t run_first = 0, run_end = 0;  // the open range, in values; empty when equal
  auto close = [&] {
    if (run_end == run_first) return;
    changed_.push_back({run_first * sizeof(uint32_t), (run_end - run_first) * sizeof(uint32_t)});
    changed_bytes_ += (run_end - run_first) * sizeof(uint32_t);
    run_first = run_end = 0;
  };
  for (std::size_t block = 0; block < n; block += kBlock) {
    const std::size_t count = n - block < kBlock ? n - block : kBlock;
    if (std::memcmp(indices + block, from + block, count * sizeof(uint32_t)) == 0) continue;
    for (std::size_t i = block; i < block + count; ++i) {
      if (indices[i] == from[i]) continue;
      indices[i] = from[i];
      if (run_end != i) close();
      if (run_end == run_first) run_first = i;
      run_end = i + 1;
    }
  }
  close();
  return changed_;
}

}  // namespace lucent
