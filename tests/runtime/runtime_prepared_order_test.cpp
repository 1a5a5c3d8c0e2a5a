// BackToFrontOrder (the prepared BSP walk): the same order as back_to_front_triangles and
// back_to_front_indices for every view, on random trees with planes through integer points and eyes
// on, next to (ulps) and away from the planes, with and without plane points, far from the origin and
// with unnormalised planes, with and without the output prefetch; empty models; no allocation in steady
// state; a 10^6-level chain; bad trees and models changed after preparation are reported.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "lucent/runtime.hpp"
#include "order_kernels.hpp"
#include "runtime_alloc_counter.hpp"
#include "runtime_test_model.hpp"

namespace lucent::test {
namespace {

using Order = std::vector<uint32_t>;

// A random tree of `count` nodes, each on the plane through three random integer points (so the cross
// product is exact and the normal fits the points), owning 0 to 3 triangles. Node i's parent is a
// random earlier node with a free child slot, so the model's node and triangle order is not preorder.
BspModel random_model(std::mt19937& rng, int count, Point offset = {0, 0, 0}) {
  std::uniform_int_distribution<int> coord(-12, 12), tris(0, 3), coin(0, 1);
  ModelBuilder b(offset);
  b.add_object("glass");
  struct Slot {
    int32_t node;
    bool front;
  };
  std::vector<Slot> open;
  std::vector<int32_t> front(count, kNoChild), back(count, kNoChild);
  for (int i = 0; i < count; ++i) {
    Tri points;
    do {
      for (Point& p : points)
        for (int k = 0; k < 3; ++k) p[k] = offset[k] + coord(rng);
      const Plane n = plane_through(points[0], points[1], points[2]);
      if (std::isfinite(n[0]) && (n[0] != 0 || n[1] != 0 || n[2] != 0)) break;
    } while (true);
    std::vector<Tri> own(static_cast<std::size_t>(tris(rng)), points);
    const int32_t id = b.add_node(plane_through(points[0], points[1], points[2]), points, own);
    if (i > 0) {
      std::uniform_int_distribution<std::size_t> pick(0, open.size() - 1);
      const std::size_t s = pick(rng);
      (open[s].front ? front : back)[open[s].node] = id;
      open[s] = open.back();
      open.pop_back();
    }
    open.push_back({id, true});
    open.push_back({id, false});
    if (coin(rng)) std::swap(open[open.size() - 1], open[open.size() - 2]);
  }
  for (int i = 0; i < count; ++i) b.link(i, front[i], back[i]);
  BspModel m = b.finish(0);
  validate_lbsp_model(m, "random");
  return m;
}

// Eyes (and view directions) that make the side tests hard: on the planes (exactly: a plane point or
// the midpoint of two), a few ulps off them, integer points, random points, far away, not finite.
std::vector<View> hard_views(const BspModel& m, std::mt19937& rng) {
  std::vector<View> views;
  std::uniform_int_distribution<int> coord(-14, 14), steps(-3, 3), axis(0, 2);
  std::uniform_real_distribution<double> real(-15, 15);
  const Point o = {m.origin[0], m.origin[1], m.origin[2]};
  for (const BspNode& n : m.nodes) {
    const double* p = n.plane_points;
    View on = perspective(0.5 * (p[0] + p[3]), 0.5 * (p[1] + p[4]), 0.5 * (p[2] + p[5]));
    views.push_back(on);
    View off = on;
    const int k = axis(rng), s = steps(rng);
    for (int i = 0; i < std::abs(s); ++i)
      off.eye[k] = std::nextafter(off.eye[k], s > 0 ? INFINITY : -INFINITY);
    views.push_back(off);
    views.push_back(orthographic(p[3] - p[0], p[4] - p[1], p[5] - p[2]));  // parallel to the plane
    View tilted = views.back();
    tilted.direction[k] = std::nextafter(tilted.direction[k], s > 0 ? INFINITY : -INFINITY);
    views.push_back(tilted);
  }
  for (int i = 0; i < 40; ++i) {
    views.push_back(perspective(o[0] + coord(rng), o[1] + coord(rng), o[2] + coord(rng)));
    views.push_back(perspective(o[0] + real(rng), o[1] + real(rng), o[2] + real(rng)));
    views.push_back(orthographic(coord(rng), coord(rng), coord(rng)));
    views.push_back(orthographic(real(rng), real(rng), real(rng)));
  }
  views.push_back(perspective(1e200, -3e150, 7));  // outside the exact range: every test falls back
  views.push_back(perspective(1e-310, 0, 0));
  views.push_back(perspective(std::numeric_limits<double>::quiet_NaN(), 0, 0));
  views.push_back(orthographic(0, 0, 0));
  views.push_back(orthographic(1e-320, -1, 1e100));
  return views;
}

// The prepared order against the per-call walk, as triangle ids and as indices.
void expect_same_orders(const BspModel& m, const std::vector<View>& views, const char* what) {
  const BackToFrontOrder order(m);
  ASSERT_EQ(order.triangle_count(), m.translucent_triangles);
  Order want, got(order.triangle_count()), want_idx, got_idx(3 * order.triangle_count());
  for (std::size_t i = 0; i < views.size(); ++i) {
    back_to_front_triangles(m, views[i], OrderMethod::Bsp, want);
    order.triangles(views[i], got.data());
    ASSERT_EQ(got, want) << what << ": view " << i;
    back_to_front_indices(m, views[i], OrderMethod::Bsp, want_idx);
    order.indices(views[i], got_idx.data());
    ASSERT_EQ(got_idx, want_idx) << what << ": view " << i;
  }
}

TEST(PreparedOrder, SameOrderAsTheWalkOnRandomTrees) {
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 12; ++trial) {
    const BspModel m = random_model(rng, 1 + 17 * trial);
    expect_same_orders(m, hard_views(m, rng), "exact");
  }
}

TEST(PreparedOrder, SameOrderFarFromTheOrigin) {
  std::mt19937 rng(99);
  for (const Point offset : {Point{1e6, -2e6, 3e6}, Point{-7.5e12, 0, 1}}) {
    const BspModel m = random_model(rng, 60, offset);
    expect_same_orders(m, hard_views(m, rng), "offset");
  }
}

// Models without plane points: the reference is the rounded plane, evaluated in double.
TEST(PreparedOrder, SameOrderWithoutPlanePoints) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 6; ++trial) {
    BspModel m = random_model(rng, 5 + 20 * trial);
    const std::vector<View> views = hard_views(m, rng);  // from the plane points, before they go
    for (BspNode& n : m.nodes)
      for (double& p : n.plane_points) p = 0;
    validate_lbsp_model(m, "rounded");
    expect_same_orders(m, views, "rounded");
  }
}

// Planes far from unit length (allowed: the exact normal only has to fit its points up to a positive
// factor; without plane points any non-zero plane is allowed).
TEST(PreparedOrder, SameOrderWithUnnormalisedPlanes) {
  std::mt19937 rng(2024);
  for (double scale : {0x1p-200, 3.0, 0x1p150}) {
    BspModel m = random_model(rng, 50);
    const std::vector<View> views = hard_views(m, rng);
    for (BspNode& n : m.nodes)
      for (double& p : n.plane) p *= scale;
    validate_lbsp_model(m, "scaled");
    expect_same_orders(m, views, "scaled");
    for (BspNode& n : m.nodes)
      for (double& p : n.plane_points) p = 0;
    for (BspNode& n : m.nodes) n.plane[3] *= scale;  // d out of scale with n too
    expect_same_orders(m, views, "scaled, rounded");
  }
  BspModel tiny = random_model(rng, 30);
  const std::vector<View> views = hard_views(tiny, rng);
  for (BspNode& n : tiny.nodes) {
    for (double& p : n.plane_points) p = 0;
    for (double& p : n.plane) p *= 1e-310;  // subnormal planes: the reference itself underflows
  }
  expect_same_orders(tiny, views, "subnormal");
}

// The model in world coordinates times a power of two (exact): plane points, d, origin, positions.
void scale_model(BspModel& m, double s) {
  for (BspNode& n : m.nodes) {
    for (double& p : n.plane_points) p *= s;
    n.plane[3] *= s;
  }
  for (int k = 0; k < 3; ++k) {
    m.origin[k] *= s;
    m.bounds_min[k] *= s;
    m.bounds_max[k] *= s;
  }
  for (float& p : m.positions) p = static_cast<float>(p * s);
  validate_lbsp_model(m, "scaled model");
}

// Tiny and huge scenes: the float filter's bound has absolute terms (underflow) and a range limit
// (overflow), and neither may change a decision.
TEST(PreparedOrder, SameOrderAtExtremeScales) {
  std::mt19937 rng(31);
  for (double s : {0x1p-90, 0x1p-60, 0x1p60, 0x1p90}) {
    BspModel m = random_model(rng, 60);
    scale_model(m, s);
    expect_same_orders(m, hard_views(m, rng), s < 1 ? "tiny" : "huge");
  }
}

// The first pass's variants (scalar, AVX2 where this processor has it) give the same orders.
TEST(PreparedOrder, EveryKernelGivesTheSameOrder) {
  const detail::OrderKernel chosen = detail::order_kernel();
  int tested = 0;
  for (detail::OrderKernel k : {detail::OrderKernel::Scalar, detail::OrderKernel::Avx2}) {
    if (!detail::order_kernel_supported(k)) continue;
    detail::use_order_kernel(k);
    SCOPED_TRACE(detail::order_kernel_name(k));
    std::mt19937 rng(4242);
    for (int trial = 0; trial < 6; ++trial) {
      BspModel m = random_model(rng, 3 + 41 * trial, trial % 2 ? Point{2e5, -1e6, 5} : Point{0, 0, 0});
      const std::vector<View> views = hard_views(m, rng);
      expect_same_orders(m, views, "exact");
      for (BspNode& n : m.nodes)
        for (double& p : n.plane_points) p = 0;
      expect_same_orders(m, views, "rounded");
    }
    ++tested;
  }
  detail::use_order_kernel(chosen);
  EXPECT_GE(tested, 1);
  EXPECT_THROW(detail::use_order_kernel(static_cast<detail::OrderKernel>(99)), std::invalid_argument);
}

// The walk prefetches the output of mid-sized subtrees (default: 128 to 512 triangles, more than these
// random trees have). With small limits most blocks take that path, and the orders must not change.
TEST(PreparedOrder, PrefetchingGivesTheSameOrder) {
  std::mt19937 rng(777);
  for (const uint32_t limit : {1u, 4u, 12u, 40u}) {
    SCOPED_TRACE(limit);
    detail::use_prefetch_limit(limit);
    for (int trial = 0; trial < 4; ++trial) {
      const BspModel m = random_model(rng, 20 + 60 * trial);
      expect_same_orders(m, hard_views(m, rng), "prefetching");
    }
    const BspModel chain = chain_model(200);
    expect_same_orders(chain, hard_views(chain, rng), "prefetching chain");
  }
  detail::use_prefetch_limit(detail::default_prefetch_limit());
}

TEST(PreparedOrder, HandMadeTrees) {
  std::mt19937 rng(5);
  const BspModel three = three_node_model();
  expect_same_orders(three, hard_views(three, rng), "three nodes");
  const BspModel chain = chain_model(300);
  expect_same_orders(chain, hard_views(chain, rng), "chain");
}

TEST(PreparedOrder, EmptyModels) {
  const BspModel empty;
  const BackToFrontOrder order(empty);
  EXPECT_EQ(order.triangle_count(), 0u);
  EXPECT_EQ(order.node_bytes(), 0u);
  order.triangles(perspective(0, 0, 0), nullptr);
  order.indices(orthographic(0, 0, 1), nullptr);
  const BackToFrontOrder none;
  EXPECT_EQ(none.triangle_count(), 0u);
  none.indices(perspective(1, 2, 3), nullptr);
}

TEST(PreparedOrder, NoAllocationInSteadyState) {
  std::mt19937 rng(11);
  const BspModel m = random_model(rng, 500);
  const BackToFrontOrder order(m);
  Order tris(order.triangle_count()), idx(3 * order.triangle_count());
  order.triangles(perspective(0.5, 0.25, 3), tris.data());  // grows this thread's scratch stack
  CountAllocations allocations;
  for (const View& v : {perspective(0.5, 0.25, 3), perspective(-9, 4, 1e6), orthographic(1, 2, 3)}) {
    order.triangles(v, tris.data());
    order.indices(v, idx.data());
  }
  EXPECT_EQ(allocations.count(), 0u);
}

TEST(PreparedOrder, MillionLevelChain) {
  constexpr uint32_t n = 1000000;
  const BspModel m = chain_model(n);
  const BackToFrontOrder order(m);
  EXPECT_EQ(order.node_bytes(), 32u * n + 2 * (n / 8));  // 32 bytes a node, two flag bytes a block of eight
  Order out(n);
  order.triangles(perspective(0, 0, -1), out.data());  // behind every plane: deepest first
  for (uint32_t i = 0; i < n; ++i) ASSERT_EQ(out[i], n - 1 - i);
  order.triangles(perspective(0, 0, 500000.5), out.data());
  for (uint32_t i = 0; i <= 500000; ++i) ASSERT_EQ(out[i], i);
  for (uint32_t i = 500001; i < n; ++i) ASSERT_EQ(out[i], n - 1 - (i - 500001));
}

TEST(PreparedOrder, BadTreesAreReported) {
  BspModel m = three_node_model();
  m.nodes[1].front = 0;  // a cycle
  EXPECT_THROW(BackToFrontOrder{m}, std::invalid_argument);
  m = three_node_model();
  m.nodes[1].back = 2;  // node 2 reached twice
  EXPECT_THROW(BackToFrontOrder{m}, std::invalid_argument);
  m = three_node_model();
  m.nodes[2].triangle_count = 5;  // ranges that overrun
  EXPECT_THROW(BackToFrontOrder{m}, std::invalid_argument);
  m = three_node_model();
  m.nodes[0].front = 7;  // no such node
  EXPECT_THROW(BackToFrontOrder{m}, std::invalid_argument);
  m = three_node_model();
  m.nodes[0].front = kNoChild;  // node 1's triangle in no range walked
  EXPECT_THROW(BackToFrontOrder{m}, std::invalid_argument);
}

TEST(PreparedOrder, ModelChangedAfterPreparationIsReported) {
  BspModel m = three_node_model();
  const BackToFrontOrder order(m);
  Order out(order.triangle_count());
  order.triangles(perspective(5, 0, 0), out.data());
  m.nodes.push_back(BspNode{});
  EXPECT_THROW(order.triangles(perspective(5, 0, 0), out.data()), std::logic_error);
}

TEST(PreparedOrder, MovedOrdersKeepWorking) {
  const BspModel m = three_node_model();
  BackToFrontOrder order(m);
  BackToFrontOrder moved(std::move(order));
  Order out(moved.triangle_count());
  moved.triangles(perspective(5, 0, 0), out.data());
  EXPECT_EQ(out, (Order{3, 0, 1, 2}));
  order = std::move(moved);
  order.triangles(perspective(-5, 0, 0), out.data());
  EXPECT_EQ(out, (Order{2, 0, 1, 3}));
}

}  // namespace
}  // namespace lucent::test
