// Termination and limits: trees 10^5 levels deep build, write, read and traverse without
// recursion (no stack overflow), and the order they give is right.
//
// A finely tessellated convex shell is the deep case: every face has the whole shell behind its plane,
// so its BSP is one chain of a node per plane. The order is checked against what convexity implies,
// derived independently of the tree: faces the eye sees from behind come before faces it sees from the
// front (no back-facing face can cover a front-facing one of a convex surface; the order within each
// group is free).
#include <gtest/gtest.h>

#include <cmath>

#include "lucent/build.hpp"
#include "lucent/geometry.hpp"
#include "support/invariants.hpp"

namespace lucent {
namespace {

// Sign of (b - a) x (c - a) . (e - a) for the model's stored vertices, in double: the eyes below are far
// from every face plane compared with the rounding, so double decides.
int facing(const BspModel& m, uint32_t t, const glm::dvec3& e) {
  double p[3][3];
  for (int k = 0; k < 3; ++k) world_position(m, m.indices[3 * t + k], p[k]);
  const glm::dvec3 a(p[0][0], p[0][1], p[0][2]), b(p[1][0], p[1][1], p[1][2]), c(p[2][0], p[2][1], p[2][2]);
  const double s = glm::dot(glm::cross(b - a, c - a), e - a);
  return s > 0 ? 1 : (s < 0 ? -1 : 0);
}

TEST(DeepTrees, ConvexShellOfTenToTheFiveLevels) {
  const Scene scene = generate_scene("nested-shells", R"({"shells": 1, "segments": 400})");
  const BuildResult r = build_bsp(scene);
  const BspModel& built = r.model;
  EXPECT_GE(r.stats.depth, 100000u);
  EXPECT_EQ(r.stats.fragments, r.stats.input_triangles);  // a convex shell needs no split

  const std::vector<uint8_t> bytes = encode_lbsp(built);
  const BspModel m = decode_lbsp(bytes.data(), bytes.size(), "deep.lbsp");
  EXPECT_EQ(m.nodes.size(), built.nodes.size());

  // Outside (near and far), inside off-centre, and orthographic.
  const glm::dvec3 eyes[] = {{0.3, -2.0, 1.1}, {4e3, 1e3, -2e3}, {0.1, 0.2, -0.3}};
  std::vector<uint32_t> order;
  for (const glm::dvec3& e : eyes) {
    View view;
    for (int k = 0; k < 3; ++k) view.eye[k] = e[k];
    back_to_front_triangles(m, view, OrderMethod::Bsp, order);
    ASSERT_EQ(order.size(), m.translucent_triangles);
    std::size_t misplaced = 0, front_seen = 0, back_faces = 0;
    for (uint32_t t : order) {
      const int f = facing(m, t, e);
      if (f > 0) ++front_seen;
      if (f < 0) {
        ++back_faces;
        misplaced += front_seen > 0;  // a back-facing face after a front-facing one
      }
    }
    EXPECT_EQ(misplaced, 0u) << e.x << "," << e.y << "," << e.z;
    EXPECT_GT(back_faces, 0u);
  }
  View ortho;
  ortho.orthographic = true;
  ortho.direction[0] = 0.2, ortho.direction[1] = -1.0, ortho.direction[2] = 0.4;
  back_to_front_triangles(m, ortho, OrderMethod::Bsp, order);
  EXPECT_EQ(order.size(), m.translucent_triangles);
}

// The same check fails for a wrong order, so it can: the BSP order reversed puts front faces first.
TEST(DeepTrees, FacingCheckCatchesAReversedOrder) {
  const Scene scene = generate_scene("nested-shells", R"({"shells": 1, "segments": 16})");
  const BspModel m = build_bsp(scene).model;
  View view;
  view.eye[0] = 0.3, view.eye[1] = -2.0, view.eye[2] = 1.1;
  std::vector<uint32_t> order;
  back_to_front_triangles(m, view, OrderMethod::Bsp, order);
  std::size_t misplaced = 0, front_seen = 0;
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    const int f = facing(m, *it, glm::dvec3(0.3, -2.0, 1.1));
    front_seen += f > 0;
    misplaced += f < 0 && front_seen > 0;
  }
  EXPECT_GT(misplaced, 0u);
}

}  // namespace
}  // namespace lucent
