// Baseline orders on simple configurations: submission order, object sort, triangle sort.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "lucent/runtime.hpp"
#include "runtime_test_model.hpp"

namespace lucent::test {
namespace {

using Order = std::vector<uint32_t>;

Order order(const BspModel& m, const View& v, OrderMethod method) {
  Order out;
  back_to_front_triangles(m, v, method, out);
  expect_permutation(out, m.translucent_triangles);
  return out;
}

// All triangles in one node (baseline orders ignore the tree); objects given per triangle.
BspModel flat_model(const std::vector<Tri>& tris, const std::vector<uint32_t>& objects,
                    Point origin = {0, 0, 0}) {
  ModelBuilder b(origin);
  uint32_t object_count = 0;
  for (uint32_t o : objects) object_count = std::max(object_count, o + 1);
  for (uint32_t o = 0; o < object_count; ++o) b.add_object("object" + std::to_string(o));
  b.add_node({0, 0, 1, 0}, tris);
  BspModel m = b.finish();
  m.triangle_object = objects;
  return m;
}

TEST(Baseline, UnsortedIsSubmissionOrder) {
  BspModel m = three_node_model();
  m.triangle_source = {3, 1, 1, 0, 9};  // the opaque triangle (4) never appears
  EXPECT_EQ(order(m, perspective(5, 0, 0), OrderMethod::Unsorted), (Order{3, 1, 2, 0}));
  EXPECT_EQ(order(m, orthographic(0, 0, 1), OrderMethod::Unsorted), (Order{3, 1, 2, 0}));
  m.triangle_source = {0, 1, 2, 3, 4};
  EXPECT_EQ(order(m, perspective(-5, 0, 0), OrderMethod::Unsorted), (Order{0, 1, 2, 3}));
}

TEST(Baseline, TriangleSortIsFarToNear) {
  const BspModel m = flat_model({tri_at_z(0), tri_at_z(-1), tri_at_z(-2)}, {0, 0, 0});
  EXPECT_EQ(order(m, perspective(0, 0, 10), OrderMethod::Triangle), (Order{2, 1, 0}));
  EXPECT_EQ(order(m, perspective(0, 0, -10), OrderMethod::Triangle), (Order{0, 1, 2}));
  EXPECT_EQ(order(m, orthographic(0, 0, -1), OrderMethod::Triangle), (Order{2, 1, 0}));
  EXPECT_EQ(order(m, orthographic(0, 0, 1), OrderMethod::Triangle), (Order{0, 1, 2}));
}

TEST(Baseline, TriangleSortUsesDistanceInPerspective) {
  // From an eye between them, the triangle 3 away is farther than the one 1 away, whatever the axis.
  const BspModel m = flat_model({tri_at_z(-1), tri_at_z(3)}, {0, 0});
  EXPECT_EQ(order(m, perspective(1.0 / 3, 1.0 / 3, 0), OrderMethod::Triangle), (Order{1, 0}));
}

TEST(Baseline, TriangleSortBreaksTiesById) {
  BspModel m = flat_model({tri_at_z(-1), tri_at_z(-1), tri_at_z(-2), tri_at_z(-1)}, {0, 0, 0, 0});
  m.triangle_source = {3, 2, 1, 0};  // submission order does not matter here
  EXPECT_EQ(order(m, perspective(0, 0, 10), OrderMethod::Triangle), (Order{2, 0, 1, 3}));
}

TEST(Baseline, ObjectSortKeepsSubmissionOrderInsideObjects) {
  // Object 0 at z = -5 (triangles 0 and 2), object 1 at z = -1 (triangle 1).
  BspModel m = flat_model({tri_at_z(-5), tri_at_z(-1), tri_at_z(-5, 2)}, {0, 1, 0});
  m.triangle_source = {5, 0, 2};
  EXPECT_EQ(order(m, perspective(0, 0, 0), OrderMethod::Object), (Order{2, 0, 1}));
  EXPECT_EQ(order(m, perspective(0, 0, -8), OrderMethod::Object), (Order{1, 2, 0}));
  // Looking up +z: the eye is at -z infinity, so object 1 (higher z) is farther.
  EXPECT_EQ(order(m, orthographic(0, 0, 1), OrderMethod::Object), (Order{1, 2, 0}));
  EXPECT_EQ(order(m, orthographic(0, 0, -1), OrderMethod::Object), (Order{2, 0, 1}));
}

TEST(Baseline, ObjectDepthIsAreaWeighted) {
  // Object 0: one large triangle at z = -10 and two tiny ones at z = 0; object 1: one at z = -6.
  // By area object 0 is at about z = -10 (farther); by plain triangle count it would be at -3.3.
  const BspModel m =
      flat_model({tri_at_z(-10, 0, 0, 10), tri_at_z(0, 0, 0, 0.01), tri_at_z(0, 1, 0, 0.01), tri_at_z(-6)},
                 {0, 0, 0, 1});
  EXPECT_EQ(order(m, perspective(0, 0, 0), OrderMethod::Object), (Order{0, 1, 2, 3}));
}

TEST(Baseline, ObjectOrderIsUnchangedBySplitting) {
  const Tri big = tri_at_z(-4, 0, 0, 6);
  const BspModel whole = flat_model({big, tri_at_z(-3, 1, 1)}, {0, 1});
  // The same big triangle cut in two along the median from its first vertex.
  const Point mid = {(big[1][0] + big[2][0]) / 2, (big[1][1] + big[2][1]) / 2, -4};
  const BspModel split =
      flat_model({{{big[0], big[1], mid}}, tri_at_z(-3, 1, 1), {{big[0], mid, big[2]}}}, {0, 1, 0});
  for (const View& v :
       {perspective(0, 0, 0), perspective(3, 3, 1), perspective(8, -2, -20), orthographic(0, 0, 1)}) {
    const Order a = order(whole, v, OrderMethod::Object);
    const Order b = order(split, v, OrderMethod::Object);
    EXPECT_EQ(whole.triangle_object[a[0]], split.triangle_object[b[0]]);
  }
}

TEST(Baseline, FarFromOriginKeepsPrecision) {
  // 1 mm apart at 10^7: in float world coordinates the two would coincide.
  const double far = 1e7;
  const BspModel m =
      flat_model({tri_at_z(far, far, far), tri_at_z(far + 0.001, far, far)}, {0, 1}, {far, far, far});
  const View above = perspective(far + 1.0 / 3, far + 1.0 / 3, far + 1);
  const View below = perspective(far + 1.0 / 3, far + 1.0 / 3, far - 1);
  EXPECT_EQ(order(m, above, OrderMethod::Triangle), (Order{0, 1}));
  EXPECT_EQ(order(m, below, OrderMethod::Triangle), (Order{1, 0}));
  EXPECT_EQ(order(m, above, OrderMethod::Object), (Order{0, 1}));
  EXPECT_EQ(order(m, below, OrderMethod::Object), (Order{1, 0}));
}

TEST(Baseline, NaNEyeStillGivesAPermutation) {
  const BspModel m = flat_model({tri_at_z(0), tri_at_z(-1), tri_at_z(-2)}, {0, 1, 0});
  for (OrderMethod method :
       {OrderMethod::Bsp, OrderMethod::Unsorted, OrderMethod::Object, OrderMethod::Triangle})
    order(m, perspective(NAN, 0, 0), method);
}

TEST(Baseline, RepeatedCallsAgree) {
  const BspModel m = three_node_model();
  for (OrderMethod method : {OrderMethod::Unsorted, OrderMethod::Object, OrderMethod::Triangle}) {
    const Order first = order(m, perspective(2, 3, 4), method);
    order(m, perspective(-9, 1, 0), method);
    EXPECT_EQ(order(m, perspective(2, 3, 4), method), first) << order_method_name(method);
  }
}

TEST(Baseline, BspIsNotABaseline) {
  Order out;
  EXPECT_THROW(baseline_back_to_front(three_node_model(), View{}, OrderMethod::Bsp, out),
               std::invalid_argument);
}

}  // namespace
}  // namespace lucent::test
