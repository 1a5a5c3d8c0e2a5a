// The builder's big-array allocator (runtime/internal/huge_pages.hpp): blocks from 4 MiB up are mapped
// 2 MiB-aligned, growth keeps the contents, small blocks and the advice on foreign memory are harmless.
#include <gtest/gtest.h>

#include <cstdint>
#include <numeric>
#include <vector>

#include "huge_pages.hpp"

namespace {

using lucent::detail::BigVector;
using lucent::detail::kHugePage;
using lucent::detail::kHugePageMinBytes;

bool aligned_to_huge_page(const void* p) {
  return reinterpret_cast<std::uintptr_t>(p) % kHugePage == 0;
}

TEST(HugePages, BigBlocksAreAlignedAndGrowthKeepsContents) {
  BigVector<uint32_t> v;
  // Grow through the threshold one element at a time: every reallocation copies, none may lose data.
  const std::size_t n = 3 * (std::size_t(8) << 20) / sizeof(uint32_t) + 12345;  // 24 MiB and some
  for (std::size_t i = 0; i < n; ++i) v.push_back(static_cast<uint32_t>(i * 2654435761u));
  for (std::size_t i = 0; i < n; i += 997) ASSERT_EQ(v[i], static_cast<uint32_t>(i * 2654435761u)) << i;
  EXPECT_EQ(v.back(), static_cast<uint32_t>((n - 1) * 2654435761u));
  if (kHugePageMinBytes != std::size_t(-1)) {  // not under ASan
    EXPECT_TRUE(aligned_to_huge_page(v.data()));
  }
  v.clear();
  v.shrink_to_fit();  // unmaps
  EXPECT_EQ(v.capacity(), 0u);
}

TEST(HugePages, SmallBlocksAndCopies) {
  BigVector<double> small(100, 1.5);
  BigVector<double> copy = small;
  EXPECT_EQ(copy, small);
  BigVector<double> big((std::size_t(4) << 20) / sizeof(double) + 1);  // mapped, except under ASan
  std::iota(big.begin(), big.end(), 0.0);
  BigVector<double> moved = std::move(big);
  EXPECT_EQ(moved[12345], 12345.0);
  EXPECT_EQ(moved.back(), double(moved.size() - 1));
}

TEST(HugePages, AdviceOnAStdVector) {
  std::vector<float> v;
  lucent::detail::reserve_huge(v, std::size_t(16) << 20);
  ASSERT_GE(v.capacity(), std::size_t(16) << 20);
  v.assign(std::size_t(16) << 20, 2.0f);
  EXPECT_EQ(v[v.size() / 2], 2.0f);
  lucent::detail::advise_huge_pages(v.data(), 3);  // too small: nothing to do
}

}  // namespace
