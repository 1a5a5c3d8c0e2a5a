// The split budget (BuildOptions::max_growth): the fragments stay within it, the leaves it leaves
// unresolved keep their triangles and survive a file round trip, the runtime's two orders agree on
// them, and the exact order checker counts what the budget costs (none without a budget).

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <vector>

#include "lucent/build.hpp"
#include "lucent/geometry.hpp"
#include "lucent/runtime.hpp"
#include "support/invariants.hpp"

namespace lucent {
namespace {

BuildResult build(const Scene& scene, double max_growth) {
  BuildOptions o;
  o.max_growth = max_growth;
  o.threads = 1;
  return build_bsp(scene, o);
}

std::size_t unresolved_triangles(const BspModel& m) {
  std::size_t n = 0;
  for (const BspNode& node : m.nodes)
    if (node.unresolved) n += node.triangle_count;
  return n;
}

std::size_t total_violations(const Scene& scene, const BuildResult& r) {
  return test::total_violations(scene, r, 12);
}

TEST(SplitBudget, NoBudgetLeavesEveryNodeResolved) {
  const Scene scene = generate_scene("pinwheel");
  const BuildResult r = build(scene, 0.0);
  EXPECT_EQ(r.stats.unresolved_nodes, 0u);
  EXPECT_EQ(unresolved_triangles(r.model), 0u);
  EXPECT_EQ(total_violations(scene, r), 0u);
}

TEST(SplitBudget, GrowthOneKeepsTheInputInOneSortedLeaf) {
  const Scene scene = generate_scene("pinwheel");
  const BuildResult r = build(scene, 1.0);
  EXPECT_EQ(r.stats.splits, 0u);
  EXPECT_EQ(r.stats.unresolved_triangles, r.model.translucent_triangles);
  EXPECT_EQ(unresolved_triangles(r.model), r.model.translucent_triangles);
  // A pinwheel is cyclic: no centroid order is right for every view, and the checker says so.
  EXPECT_GT(total_violations(scene, r), 0u);
}

TEST(SplitBudget, FragmentsStayWithinTheBudgetAndTheErrorIsCounted) {
  const Scene scene = load_scene(test::mesh_path("pig.off"), LoadOptions{ColorBy::Face});
  const BuildResult exact = build(scene, 0.0);
  const BuildResult budget = build(scene, 1.1);
  EXPECT_LE(double(budget.stats.input_triangles + budget.stats.splits), 1.1 * budget.stats.input_triangles);
  EXPECT_LT(budget.stats.fragments, exact.stats.fragments);
  EXPECT_GT(budget.stats.unresolved_nodes, 0u);
  EXPECT_EQ(budget.stats.unresolved_triangles, unresolved_triangles(budget.model));
  EXPECT_EQ(total_violations(scene, exact), 0u);
  EXPECT_GT(total_violations(scene, budget), 0u);
}

TEST(SplitBudget, PreparedOrderAndFileRoundTripAgree) {
  const Scene scene = load_scene(test::mesh_path("pig.off"), LoadOptions{ColorBy::Face});
  const BuildResult r = build(scene, 1.1);
  const BspModel back = decode_lbsp(encode_lbsp(r.model).data(), encode_lbsp(r.model).size(), "round trip");
  ASSERT_EQ(back.nodes.size(), r.model.nodes.size());
  for (std::size_t i = 0; i < back.nodes.size(); ++i)
    EXPECT_EQ(back.nodes[i].unresolved, r.model.nodes[i].unresolved);
  const BackToFrontOrder order(back);
  std::vector<uint32_t> walked, prepared(order.triangle_count()), indices,
      prepared_indices(3 * order.triangle_count());
  for (const glm::dvec3& eye : test::test_eyes(scene, r, 12)) {
    for (bool ortho : {false, true}) {
      View view;
      for (int k = 0; k < 3; ++k) view.eye[k] = view.direction[k] = eye[k] + 0.25;
      view.orthographic = ortho;
      back_to_front_triangles(back, view, OrderMethod::Bsp, walked);
      order.triangles(view, prepared.data());
      EXPECT_EQ(walked, prepared);
      back_to_front_indices(back, view, OrderMethod::Bsp, indices);
      order.indices(view, prepared_indices.data());
      EXPECT_EQ(indices, prepared_indices);
    }
  }
  // Without the positions (a MappedLbsp's model), an unresolved node cannot be ordered.
  BspModel no_positions = back;
  no_positions.positions.clear();
  EXPECT_THROW(BackToFrontOrder{no_positions}, std::invalid_argument);
}

TEST(SplitBudget, ReaderRejectsAnUnresolvedInnerNode) {
  const Scene scene = load_scene(test::mesh_path("pig.off"), LoadOptions{ColorBy::Face});
  BspModel m = build(scene, 0.0).model;
  ASSERT_NE(m.nodes[m.root].front, kNoChild);
  m.nodes[m.root].unresolved = true;
  EXPECT_THROW(validate_lbsp_model(m, "inner"), LbspError);
}

TEST(SplitBudget, BadBudgetsAreRefused) {
  const Scene scene = generate_scene("pinwheel");
  for (double g :
       {0.5, -1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()})
    EXPECT_THROW(build(scene, g), BuildError) << g;
  BuildOptions tried;
  tried.max_growth = 2.0;
  tried.tries = 2;
  EXPECT_THROW(build_bsp(scene, tried), BuildError);
}

}  // namespace
}  // namespace lucent
