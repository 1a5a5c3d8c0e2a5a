// OrderUpdate: the frame-to-frame index buffer equals the full order on every frame of an orbit and a
// walk (exact builds and budgeted ones with unresolved leaves, with every side-test kernel), and the
// bytes it reports are exactly the ones that changed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "lucent/runtime.hpp"
#include "order_kernels.hpp"
#include "scene_test_models.hpp"
#include "support/view_paths.hpp"

namespace lucent::test {
namespace {

View eye_at(double x, double y, double z) {
  View v;
  v.eye[0] = x;
  v.eye[1] = y;
  v.eye[2] = z;
  return v;
}

std::vector<View> orbit(const BspModel& m, int frames, double degrees_per_frame) {
  return orbit_views(m, {frames, degrees_per_frame});
}

// Runs the views through an OrderUpdate and checks each frame against BackToFrontOrder; returns the
// bytes reported changed over all frames but the first.
std::size_t check_path(const BspModel& m, const std::vector<View>& views) {
  const BackToFrontOrder full(m);
  OrderUpdate update(m);
  std::vector<uint32_t> buffer(update.index_count()), expected(update.index_count()), before;
  update.reset(views[0], buffer.data());
  full.indices(views[0], expected.data());
  EXPECT_EQ(buffer, expected);
  std::size_t changed = 0;
  for (std::size_t f = 1; f < views.size(); ++f) {
    before = buffer;
    const std::vector<ByteRange>& ranges = update.update(views[f], buffer.data());
    full.indices(views[f], expected.data());
    EXPECT_EQ(buffer, expected) << "frame " << f;
    // Outside the ranges nothing changed; the ranges are ascending, disjoint and not adjacent.
    std::vector<uint32_t> patched = before;
    std::size_t end = 0, sum = 0;
    for (std::size_t r = 0; r < ranges.size(); ++r) {
      EXPECT_TRUE(r == 0 || ranges[r].offset > end) << "frame " << f;
      EXPECT_GT(ranges[r].size, 0u);
      EXPECT_LE(ranges[r].offset + ranges[r].size, buffer.size() * sizeof(uint32_t));
      std::memcpy(reinterpret_cast<uint8_t*>(patched.data()) + ranges[r].offset,
                  reinterpret_cast<const uint8_t*>(buffer.data()) + ranges[r].offset, ranges[r].size);
      end = ranges[r].offset + ranges[r].size;
      sum += ranges[r].size;
    }
    EXPECT_EQ(patched, buffer) << "frame " << f;
    EXPECT_EQ(sum, update.last_changed_bytes());
    changed += sum;
    if (::testing::Test::HasFailure()) break;
  }
  return changed;
}

TEST(OrderUpdate, OrbitOneDegreePerFrameMatchesTheFullOrder) {
  const BspModel& m = built_mesh("pig.off");
  const std::size_t changed = check_path(m, orbit(m, 361, 1));
  // A 1-degree step from outside crosses few planes: far less than a full upload per frame.
  EXPECT_LT(changed, 360 * m.translucent_triangles * 12 / 2);
  EXPECT_GT(changed, 0u);
}

// Every side-test kernel this processor runs gives the same buffers (the update classifies the nodes
// with the kernel in use, as the full order does).
TEST(OrderUpdate, EveryKernelMatchesTheFullOrder) {
  const BspModel& m = built_mesh("elephant.off");
  const detail::OrderKernel in_use = detail::order_kernel();
  for (detail::OrderKernel k : {detail::OrderKernel::Scalar, detail::OrderKernel::Avx2}) {
    if (!detail::order_kernel_supported(k)) continue;
    SCOPED_TRACE(detail::order_kernel_name(k));
    detail::use_order_kernel(k);
    check_path(m, orbit(m, 91, 4));
    check_path(m, walk_views(m, 61));
  }
  detail::use_order_kernel(in_use);
}

// A budgeted build: unresolved leaves are sorted by centroid depth for every view, so they change
// whenever the eye moves, planes crossed or not.
TEST(OrderUpdate, BudgetedBuildOrbitAndWalkMatchTheFullOrder) {
  for (const char* name : {"pig.off", "elephant.off"}) {
    SCOPED_TRACE(name);
    const BspModel& m = budgeted_mesh(name, 1.2);
    ASSERT_GT(unresolved_nodes(m), 0u);
    check_path(m, orbit(m, 181, 2));
    check_path(m, walk_views(m, 121));
  }
}

TEST(OrderUpdate, WalkThroughTheModelAndOrthographicViews) {
  const BspModel& m = built_mesh("elephant.off");
  std::vector<View> views = walk_views(m, 121);
  for (int f = 0; f < 60; ++f) {  // orthographic, the direction turning
    View v;
    v.orthographic = true;
    const double a = f * 6 * 3.14159265358979323846 / 180;
    v.direction[0] = std::cos(a);
    v.direction[1] = -0.25;
    v.direction[2] = std::sin(a);
    views.push_back(v);
  }
  views.push_back(views.back());  // an unchanged view changes nothing
  check_path(m, views);
  OrderUpdate update(m);
  std::vector<uint32_t> buffer(update.index_count());
  update.reset(views.back(), buffer.data());
  EXPECT_TRUE(update.update(views.back(), buffer.data()).empty());
  EXPECT_EQ(update.last_changed_bytes(), 0u);
}

TEST(OrderUpdate, UpdateBeforeResetThrows) {
  OrderUpdate update(built_mesh("pig.off"));
  std::vector<uint32_t> buffer(update.index_count());
  EXPECT_THROW(update.update(eye_at(0, 0, 0), buffer.data()), std::logic_error);
}

}  // namespace
}  // namespace lucent::test
