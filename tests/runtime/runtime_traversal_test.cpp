// BSP traversal: orders on hand-built trees for eyes on each side of and on the planes, perspective and
// orthographic; the index buffer form; no allocation in steady state; a 10^6-level chain.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <vector>

#include "lucent/runtime.hpp"
#include "robust_orient3d.hpp"
#include "runtime_alloc_counter.hpp"
#include "runtime_test_model.hpp"

namespace lucent::test {
namespace {

using Order = std::vector<uint32_t>;

Order bsp_order(const BspModel& m, const View& v) {
  Order out;
  back_to_front_triangles(m, v, OrderMethod::Bsp, out);
  expect_permutation(out, m.translucent_triangles);
  return out;
}

// Root x = 0 (triangle 0); its front child y = 0 (triangle 1) has children y = 1 (front, triangle 3) and
// y = -1 (back, triangle 4); its back child y = 0 (triangle 2) is a leaf.
BspModel five_node_model() {
  ModelBuilder b;
  b.add_object("glass");
  const int32_t root = b.add_node({1, 0, 0, 0}, {tri_at_x(0)});
  const int32_t right = b.add_node({0, 1, 0, 0}, {{{{1, 0, 0}, {2, 0, 0}, {1, 0, 1}}}});
  const int32_t left = b.add_node({0, 1, 0, 0}, {{{{-1, 0, 0}, {-2, 0, 0}, {-1, 0, 1}}}});
  const int32_t up = b.add_node({0, 1, 0, -1}, {{{{1, 1, 0}, {2, 1, 0}, {1, 1, 1}}}});
  const int32_t down = b.add_node({0, 1, 0, 1}, {{{{1, -1, 0}, {2, -1, 0}, {1, -1, 1}}}});
  b.link(root, right, left);
  b.link(right, up, down);
  return b.finish(root);
}

TEST(Traversal, ThreeNodesPerspectiveEachSide) {
  const BspModel m = three_node_model();
  EXPECT_EQ(bsp_order(m, perspective(5, 0, 0)), (Order{3, 0, 1, 2}));
  EXPECT_EQ(bsp_order(m, perspective(-5, 0, 0)), (Order{2, 0, 1, 3}));
  EXPECT_EQ(bsp_order(m, perspective(0.5, 0, 0)), (Order{3, 0, 1, 2}));
  EXPECT_EQ(bsp_order(m, perspective(-0.5, 7, -3)), (Order{2, 0, 1, 3}));
}

TEST(Traversal, ThreeNodesEyeOnAPlane) {
  const BspModel m = three_node_model();
  const std::set<Order> either = {{3, 0, 1, 2}, {2, 0, 1, 3}};
  EXPECT_EQ(either.count(bsp_order(m, perspective(0, 1, 1))), 1u);
  // On the front child's plane: the root still decides everything.
  EXPECT_EQ(bsp_order(m, perspective(1, 0, 0)), (Order{3, 0, 1, 2}));
  EXPECT_EQ(bsp_order(m, perspective(-1, 0, 0)), (Order{2, 0, 1, 3}));
}

TEST(Traversal, ThreeNodesOrthographic) {
  const BspModel m = three_node_model();
  // Looking down -x: the eye is at +x infinity, in front of every plane.
  EXPECT_EQ(bsp_order(m, orthographic(-1, 0, 0)), (Order{3, 0, 1, 2}));
  EXPECT_EQ(bsp_order(m, orthographic(1, 0, 0)), (Order{2, 0, 1, 3}));
  EXPECT_EQ(bsp_order(m, orthographic(-0.1, 0.9, 0.4)), (Order{3, 0, 1, 2}));
  // The eye point is ignored in orthographic views.
  View v = orthographic(1, 0, 0);
  v.eye[0] = 100;
  EXPECT_EQ(bsp_order(m, v), (Order{2, 0, 1, 3}));
  // Parallel to every plane: any order the tree allows.
  const std::set<Order> either = {{3, 0, 1, 2}, {2, 0, 1, 3}};
  EXPECT_EQ(either.count(bsp_order(m, orthographic(0, 0, -1))), 1u);
}

TEST(Traversal, FiveNodesPerspective) {
  const BspModel m = five_node_model();
  EXPECT_EQ(bsp_order(m, perspective(5, 5, 0)), (Order{2, 0, 4, 1, 3}));
  EXPECT_EQ(bsp_order(m, perspective(5, -5, 0)), (Order{2, 0, 3, 1, 4}));
  EXPECT_EQ(bsp_order(m, perspective(-5, 5, 0)), (Order{4, 1, 3, 0, 2}));
  EXPECT_EQ(bsp_order(m, perspective(-5, -5, 0)), (Order{3, 1, 4, 0, 2}));
  EXPECT_EQ(bsp_order(m, perspective(5, 0.5, 0)), (Order{2, 0, 4, 1, 3}));
  EXPECT_EQ(bsp_order(m, perspective(5, -0.5, 0)), (Order{2, 0, 3, 1, 4}));
}

TEST(Traversal, FiveNodesOrthographic) {
  const BspModel m = five_node_model();
  EXPECT_EQ(bsp_order(m, orthographic(-1, -1, 0)), (Order{2, 0, 4, 1, 3}));
  EXPECT_EQ(bsp_order(m, orthographic(1, 1, 0)), (Order{3, 1, 4, 0, 2}));
  EXPECT_EQ(bsp_order(m, orthographic(-1, 1, 0)), (Order{2, 0, 3, 1, 4}));
  EXPECT_EQ(bsp_order(m, orthographic(1, -1, 0)), (Order{4, 1, 3, 0, 2}));
}

TEST(Traversal, FiveNodesOnPlanes) {
  const BspModel m = five_node_model();
  const std::set<Order> on_root = {{2, 0, 4, 1, 3}, {4, 1, 3, 0, 2}};
  EXPECT_EQ(on_root.count(bsp_order(m, perspective(0, 5, 0))), 1u);
  const std::set<Order> on_right = {{2, 0, 4, 1, 3}, {2, 0, 3, 1, 4}};
  EXPECT_EQ(on_right.count(bsp_order(m, perspective(5, 0, 0))), 1u);
  const std::set<Order> on_all = {{2, 0, 4, 1, 3}, {2, 0, 3, 1, 4}, {4, 1, 3, 0, 2}, {3, 1, 4, 0, 2}};
  EXPECT_EQ(on_all.count(bsp_order(m, orthographic(0, 0, 1))), 1u);
}

// A root on a tilted plane through three dyadic points (its cross product is exact in double, its unit
// normal is not), with leaf children on x = 10 (front) and x = -10 (back).
const Point kTiltA = {1, 0, 0}, kTiltB = {0, 1, 0.25}, kTiltC = {0.5, 0.75, 3};

BspModel tilted_model() {
  ModelBuilder b;
  b.add_object("glass");
  const int32_t root = b.add_node(plane_through(kTiltA, kTiltB, kTiltC), {{kTiltA, kTiltB, kTiltC}},
                                  {{{kTiltA, kTiltB, kTiltC}}});
  const int32_t front = b.add_node({1, 0, 0, -10}, {tri_at_x(10)});
  const int32_t back = b.add_node({-1, 0, 0, -10}, {tri_at_x(-10)});
  b.link(root, front, back);
  BspModel m = b.finish(root);
  validate_lbsp_model(m, "tilted");
  return m;
}

// Eyes within a few ulps of the tilted plane: the order must follow the exact side, which the rounded
// unit plane gets wrong for some of them.
TEST(Traversal, EyeUlpsOffATiltedPlaneTakesTheExactSide) {
  const BspModel m = tilted_model();
  const BspNode& root = m.nodes[m.root];
  const double* a = kTiltA.data();
  const double* b = kTiltB.data();
  const double* c = kTiltC.data();
  const Order in_front = {2, 0, 1}, behind = {1, 0, 2};
  int rounded_wrong = 0, on_plane = 0, checked = 0;
  for (int i = 0; i < 40; ++i) {
    const double x = 0.37 + 0.731 * i, y = -1.3 + 0.417 * i;
    // z on the plane, rounded, then stepped by ulps across it.
    const double zc = -(root.plane[0] * x + root.plane[1] * y + root.plane[3]) / root.plane[2];
    double z = zc;
    for (int s = 0; s < 4; ++s) z = std::nextafter(z, -INFINITY);
    for (int s = -4; s <= 4; ++s, z = std::nextafter(z, INFINITY)) {
      const View v = perspective(x, y, z);
      const int exact = detail::orient3d_sign_exact(a, b, c, v.eye);
      const Order got = bsp_order(m, v);
      ++checked;
      if (exact == 0) {
        ++on_plane;
        EXPECT_TRUE(got == in_front || got == behind);
        continue;
      }
      EXPECT_EQ(got, exact > 0 ? in_front : behind) << "eye " << x << " " << y << " " << z;
      const double rounded = root.plane[0] * x + root.plane[1] * y + root.plane[2] * z + root.plane[3];
      rounded_wrong += (rounded > 0) != (exact > 0);
    }
  }
  EXPECT_EQ(checked, 40 * 9);
  EXPECT_GT(rounded_wrong, 0) << "the case should be hard for the rounded plane";
}

TEST(Traversal, EyeOneUlpOffAnAxisPlane) {
  const BspModel m = three_node_model();  // root x = 0, children x = 1 and x = -1
  EXPECT_EQ(bsp_order(m, perspective(std::nextafter(0.0, 1.0), 0, 0)), (Order{3, 0, 1, 2}));
  EXPECT_EQ(bsp_order(m, perspective(std::nextafter(0.0, -1.0), 0, 0)), (Order{2, 0, 1, 3}));
  EXPECT_EQ(bsp_order(m, perspective(std::nextafter(1.0, 2.0), 3, 4)), (Order{3, 0, 1, 2}));
}

// Orthographic directions within ulps of parallel to the tilted plane: the side of the eye at infinity
// is the sign of -N.dir for the exact normal N.
TEST(Traversal, DirectionUlpsOffParallelTakesTheExactSide) {
  const BspModel m = tilted_model();
  const double* a = kTiltA.data();
  const double* b = kTiltB.data();
  const double* c = kTiltC.data();
  const Order in_front = {2, 0, 1}, behind = {1, 0, 2};
  const double base[2][3] = {{-1, 1, 0.25}, {-0.5, 0.75, 3}};  // b - a and c - a: exactly parallel
  int decided = 0;
  for (const auto& d0 : base) {
    for (int k = 0; k < 3; ++k) {
      for (int steps = -3; steps <= 3; ++steps) {
        View v = orthographic(d0[0], d0[1], d0[2]);
        for (int s = 0; s < std::abs(steps); ++s)
          v.direction[k] = std::nextafter(v.direction[k], steps > 0 ? INFINITY : -INFINITY);
        const int exact = detail::cross_dot_sign_exact(a, b, c, v.direction);
        const Order got = bsp_order(m, v);
        if (exact == 0) {
          EXPECT_TRUE(got == in_front || got == behind);
          continue;
        }
        ++decided;
        EXPECT_EQ(got, exact < 0 ? in_front : behind) << "direction " << k << " " << steps;
      }
    }
  }
  EXPECT_GT(decided, 20);
}

// Nodes without plane_points (all zero) keep the rounded-plane behaviour.
TEST(Traversal, ModelsWithoutPlanePointsUseTheRoundedPlane) {
  BspModel m = five_node_model();
  for (BspNode& n : m.nodes)
    for (double& p : n.plane_points) p = 0;
  validate_lbsp_model(m, "legacy");
  EXPECT_EQ(bsp_order(m, perspective(5, 5, 0)), (Order{2, 0, 4, 1, 3}));
  EXPECT_EQ(bsp_order(m, perspective(-5, -5, 0)), (Order{3, 1, 4, 0, 2}));
  EXPECT_EQ(bsp_order(m, orthographic(1, -1, 0)), (Order{4, 1, 3, 0, 2}));
  m.nodes[2].plane_points[0] = 1;  // some nodes with points, some without
  EXPECT_THROW(validate_lbsp_model(m, "mixed"), LbspError);
}

TEST(Traversal, EmptyModelGivesEmptyOrder) {
  const BspModel m;
  Order out = {1, 2, 3};
  back_to_front_triangles(m, perspective(0, 0, 0), OrderMethod::Bsp, out);
  EXPECT_TRUE(out.empty());
  back_to_front_indices(m, perspective(0, 0, 0), OrderMethod::Bsp, out);
  EXPECT_TRUE(out.empty());
}

TEST(Traversal, IndicesAreTheTriangleOrderExpanded) {
  const BspModel m = five_node_model();
  const OrderMethod methods[] = {OrderMethod::Bsp, OrderMethod::Unsorted, OrderMethod::Object,
                                 OrderMethod::Triangle};
  for (OrderMethod method : methods) {
    for (const View& v : {perspective(5, 5, 0), perspective(-3, 0.5, 2), orthographic(1, -1, 0.5)}) {
      Order tris, idx;
      back_to_front_triangles(m, v, method, tris);
      back_to_front_indices(m, v, method, idx);
      ASSERT_EQ(idx.size(), 3 * tris.size());
      for (std::size_t i = 0; i < tris.size(); ++i)
        for (int k = 0; k < 3; ++k)
          EXPECT_EQ(idx[3 * i + k], m.indices[3 * tris[i] + k]) << order_method_name(method);
    }
  }
}

TEST(Traversal, NoAllocationInSteadyState) {
  const BspModel m = chain_model(1000);  // deep enough that the stack has to grow on the first call
  for (OrderMethod method :
       {OrderMethod::Bsp, OrderMethod::Unsorted, OrderMethod::Object, OrderMethod::Triangle}) {
    Order tris, idx;
    back_to_front_triangles(m, perspective(0, 0, -5), method, tris);  // warm: grows out and scratch
    back_to_front_indices(m, perspective(0, 0, -5), method, idx);
    const uint32_t* tris_data = tris.data();
    const uint32_t* idx_data = idx.data();
    CountAllocations allocations;
    for (double z : {-5.0, 2000.0, 500.5}) {
      back_to_front_triangles(m, perspective(0, 0, z), method, tris);
      back_to_front_indices(m, perspective(0, 0, z), method, idx);
      back_to_front_triangles(m, orthographic(0, 0, 1), method, tris);
    }
    EXPECT_EQ(allocations.count(), 0u) << order_method_name(method);
    EXPECT_EQ(tris.data(), tris_data);
    EXPECT_EQ(idx.data(), idx_data);
  }
}

TEST(Traversal, MillionLevelChainDecodesAndTraverses) {
  constexpr uint32_t n = 1000000;
  const std::vector<uint8_t> bytes = encode_lbsp(chain_model(n));
  const BspModel m = decode_lbsp(bytes.data(), bytes.size(), "chain.lbsp");
  ASSERT_EQ(m.nodes.size(), n);

  Order out;
  // Eye above every plane: in front of all, the chain is emitted root first (farthest first).
  back_to_front_triangles(m, perspective(0, 0, 2e6), OrderMethod::Bsp, out);
  ASSERT_EQ(out.size(), n);
  for (uint32_t i = 0; i < n; ++i) ASSERT_EQ(out[i], i);
  // Eye below every plane: the deepest node comes first, so the stack holds the whole chain.
  back_to_front_triangles(m, perspective(0, 0, -1), OrderMethod::Bsp, out);
  for (uint32_t i = 0; i < n; ++i) ASSERT_EQ(out[i], n - 1 - i);
  // Eye in the middle: the planes below it front to back, then the ones above it from the top down.
  back_to_front_triangles(m, perspective(0, 0, 500000.5), OrderMethod::Bsp, out);
  for (uint32_t i = 0; i <= 500000; ++i) ASSERT_EQ(out[i], i);
  for (uint32_t i = 500001; i < n; ++i) ASSERT_EQ(out[i], n - 1 - (i - 500001));
  // Orthographic, looking up +z: the eye is at -z infinity.
  back_to_front_indices(m, orthographic(0, 0, 1), OrderMethod::Bsp, out);
  ASSERT_EQ(out.size(), 3u * n);
  EXPECT_EQ(out[0], 3 * (n - 1));
  EXPECT_EQ(out[3 * n - 1], 2u);
}

TEST(Traversal, InvalidTreeIsReportedNotLoopedOn) {
  BspModel m = three_node_model();
  m.nodes[1].front = 0;  // a cycle (decode_lbsp would reject it)
  Order out;
  EXPECT_THROW(back_to_front_triangles(m, perspective(5, 0, 0), OrderMethod::Bsp, out),
               std::invalid_argument);
  m = three_node_model();
  m.nodes[2].triangle_count = 5;  // ranges that overrun
  EXPECT_THROW(back_to_front_indices(m, perspective(5, 0, 0), OrderMethod::Bsp, out), std::invalid_argument);
}

TEST(OrderMethodNames, RoundTripAndReject) {
  for (OrderMethod m : {OrderMethod::Bsp, OrderMethod::Unsorted, OrderMethod::Object, OrderMethod::Triangle})
    EXPECT_EQ(parse_order_method(order_method_name(m)), m);
  EXPECT_STREQ(order_method_name(OrderMethod::Bsp), "bsp");
  EXPECT_STREQ(order_method_name(OrderMethod::Triangle), "triangle");
  EXPECT_THROW(parse_order_method("BSP"), std::invalid_argument);
  EXPECT_THROW(parse_order_method(""), std::invalid_argument);
}

}  // namespace
}  // namespace lucent::test
