// The exact BSP builder: order correctness (0 violations for many eyes, checked exactly), the checker
// failing where it must, splitting invariants (area, no zero-area fragments, closedness), determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "lucent/build.hpp"
#include "lucent/geometry.hpp"
#include "support/invariants.hpp"

namespace lucent {
namespace {

using test::mesh_path;

void expect_valid_build(const Scene& scene, const BuildResult& r) {
  const BspModel& m = r.model;
  EXPECT_TRUE(test::finite_and_in_range(m));
  EXPECT_EQ(r.stats.fragments, m.translucent_triangles);
  EXPECT_GE(r.stats.fragments, r.stats.input_triangles);
  EXPECT_EQ(r.exact_vertices.size(), m.vertex_count());
  EXPECT_EQ(count_zero_area(r.exact_vertices, test::translucent_triangles(m)), 0u) << scene.source;
  EXPECT_LT(test::area_error_ratio(scene, r), 1.0) << scene.source;
}

void expect_zero_violations(const Scene& scene, const BuildResult& r, std::size_t eyes = 24) {
  for (const glm::dvec3& eye : test::test_eyes(scene, r, eyes)) {
    EXPECT_EQ(test::violations(r.model, r.exact_vertices, OrderMethod::Bsp, eye), 0u)
        << r.model.objects.size() << " objects, eye " << eye.x << "," << eye.y << "," << eye.z;
  }
}

class GeneratedScenes : public ::testing::TestWithParam<std::string> {};

TEST_P(GeneratedScenes, BspOrderHasNoViolations) {
  Scene scene = generate_scene(GetParam());
  BuildResult r = build_bsp(scene);
  expect_valid_build(scene, r);
  expect_zero_violations(scene, r);
}

INSTANTIATE_TEST_SUITE_P(All, GeneratedScenes,
                         ::testing::Values("pinwheel", "crossing", "nested-shells", "soup", "stack"));

class SharedMeshes : public ::testing::TestWithParam<std::string> {};

TEST_P(SharedMeshes, BspOrderHasNoViolations) {
  Scene scene = load_scene(mesh_path(GetParam()), LoadOptions{ColorBy::Face});
  BuildResult r = build_bsp(scene);
  expect_valid_build(scene, r);
  expect_zero_violations(scene, r, 20);
}

INSTANTIATE_TEST_SUITE_P(All, SharedMeshes,
                         ::testing::Values("tetra_intersected_by_triangle.off", "pig.off", "teapot_npm.off",
                                           "mask_cone.off", "bones.off", "elephant.off"),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           std::string n = p.param.substr(0, p.param.find('.'));
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

TEST(BspBuild, ClosedInputsStayClosed) {
  for (const char* name : {"elephant.off", "bones.off"}) {
    Scene scene = load_scene(mesh_path(name), LoadOptions{ColorBy::Face});
    Scene flat = scene;
    ASSERT_EQ(test::open_edges(flat_model(flat)), 0u) << name << " is closed as input";
    BuildResult r = build_bsp(scene);
    EXPECT_GT(r.stats.splits, 0u) << name << " needs splits for the test to mean something";
    EXPECT_EQ(test::open_edges(r.model), 0u) << name;
    // The count sees a hole: without one fragment, its three edges lose their partner.
    BspModel holed = r.model;
    holed.indices.erase(holed.indices.begin(), holed.indices.begin() + 3);
    --holed.translucent_triangles;
    EXPECT_GE(test::open_edges(holed), 1u) << name;
  }
}

TEST(BspBuild, CheckerFailsOnReversedBspOrder) {
  Scene scene = generate_scene("stack");
  BuildResult r = build_bsp(scene);
  View view;
  glm::dvec3 eye(0.3, 0.2, 10.0);
  for (int k = 0; k < 3; ++k) view.eye[k] = eye[k];
  std::vector<uint32_t> order;
  back_to_front_triangles(r.model, view, OrderMethod::Bsp, order);
  auto tris = test::triangles_in_order(r.model, order);
  EXPECT_EQ(count_order_violations(r.exact_vertices, tris, eye).violations, 0u);
  std::reverse(tris.begin(), tris.end());
  EXPECT_GT(count_order_violations(r.exact_vertices, tris, eye).violations, 0u);
}

TEST(BspBuild, TriangleSortFailsOnPinwheelFromAbove) {
  Scene scene = generate_scene("pinwheel");
  BspModel flat = flat_model(scene);
  ExactPoints points = test::scene_points(scene);
  const Camera& above = scene.cameras.at(0);
  std::size_t tri = test::violations(flat, points, OrderMethod::Triangle, above.eye);
  std::size_t obj = test::violations(flat, points, OrderMethod::Object, above.eye);
  EXPECT_GT(tri, 0u);
  EXPECT_GT(obj, 0u);
  BuildResult r = build_bsp(scene);
  EXPECT_GT(r.stats.splits, 0u) << "a cycle can only be broken by splitting";
  EXPECT_EQ(test::violations(r.model, r.exact_vertices, OrderMethod::Bsp, above.eye), 0u);
}

TEST(BspBuild, Deterministic) {
  Scene scene = load_scene(mesh_path("teapot_npm.off"), LoadOptions{ColorBy::Face});
  BuildResult a = build_bsp(scene), b = build_bsp(scene);
  EXPECT_EQ(encode_lbsp(a.model), encode_lbsp(b.model));
  BuildOptions other;
  other.seed = 99;
  BuildResult c = build_bsp(scene, other);
  expect_zero_violations(scene, c, 6);
}

// The splitters of a tree level are scored, and its polygons placed, in parallel; the result must not
// depend on how many threads did it. Scenes that take every path: interpenetrating closed objects
// (separating planes, components moved whole), a larger closed mesh (levels of many nodes), an
// intersecting soup (many small nodes, levels of many polygons), nested shells (convex chains).
TEST(BspBuild, SameOutputForAnyThreadCount) {
  std::vector<Scene> scenes;
  scenes.push_back(load_scene(mesh_path("bones.off"), LoadOptions{ColorBy::Face}));
  scenes.push_back(load_scene(mesh_path("spot.obj")));
  scenes.push_back(generate_scene("soup", R"({"n": 1500, "seed": 7})"));
  scenes.push_back(generate_scene("nested-shells", R"({"shells": 3, "segments": 24})"));
  for (const Scene& scene : scenes) {
    BuildOptions one;
    one.threads = 1;
    const BuildResult reference = build_bsp(scene, one);
    const std::vector<uint8_t> bytes = encode_lbsp(reference.model);
    for (uint32_t threads : {2u, 3u, 8u, 0u}) {
      BuildOptions many;
      many.threads = threads;
      const BuildResult r = build_bsp(scene, many);
      EXPECT_EQ(encode_lbsp(r.model), bytes) << scene.source << " with " << threads << " threads";
      EXPECT_EQ(r.stats.side_tests, reference.stats.side_tests) << scene.source << ", " << threads;
      EXPECT_EQ(r.stats.exact_fallbacks, reference.stats.exact_fallbacks) << scene.source << ", " << threads;
    }
    EXPECT_GT(reference.stats.splits + reference.stats.convex_shells, 0u)
        << scene.source << ": the case should split or lay out a shell";
  }
}

TEST(BspBuild, OpaqueObjectsStayOutOfTheTree) {
  Scene scene = generate_scene("crossing");
  ASSERT_GE(scene.objects.size(), 2u);
  scene.objects[1].translucent = false;
  BuildResult r = build_bsp(scene);
  EXPECT_EQ(r.stats.opaque_triangles, scene.objects[1].mesh.triangles.size());
  EXPECT_EQ(r.model.opaque_triangles(), scene.objects[1].mesh.triangles.size());
  EXPECT_EQ(r.stats.splits, 0u) << "one translucent quad alone needs no split";
  for (uint32_t t = 0; t < r.model.translucent_triangles; ++t) EXPECT_EQ(r.model.triangle_object[t], 0u);
}

// Scoring decides each sampled fragment's side with a vectorised floating-point filter and the exact
// kernel where it cannot (count_sample in bsp_splitter.cpp), classification one fragment at a time;
// both must decide alike. Where a node's scoring sample held
// every fragment, the builder checks the winner's counts against the classification
// (BuildStats::scoring_checked, scoring_mismatches). Meshes with cut and three-plane vertices, support
// and point planes, and inherited free cuts.
TEST(BspBuild, ScoredCountsMatchClassification) {
  for (const char* name : {"pig.off", "bones.off", "elephant.off", "mask_cone.off"}) {
    const BuildResult r = build_bsp(load_scene(mesh_path(name)));
    EXPECT_GT(r.stats.scoring_checked, r.stats.nodes / 4) << name;
    EXPECT_EQ(r.stats.scoring_mismatches, 0u) << name;
  }
}

// BuildStats::splits_by_node_size accounts for every split, at the size of the node that made it: the
// root gets all of elephant's 5,558 triangles (bucket 12: 4096..8191), and it has to cut some.
TEST(BspBuild, SplitsByNodeSizeAccountForEverySplit) {
  for (ArithmeticKernel kernel : {ArithmeticKernel::Exact, ArithmeticKernel::Double}) {
    Scene scene = load_scene(mesh_path("elephant.off"));
    BuildOptions options;
    options.kernel = kernel;
    const BuildResult r = build_bsp(scene, options);
    const std::vector<std::size_t>& h = r.stats.splits_by_node_size;
    EXPECT_EQ(std::accumulate(h.begin(), h.end(), std::size_t(0)), r.stats.splits) << kernel_name(kernel);
    ASSERT_EQ(h.size(), 13u) << kernel_name(kernel);
    EXPECT_GT(h[12], 0u) << kernel_name(kernel);
  }
}

// Free cuts (BuildOptions::free_cut) take the planes that split nothing first: fewer fragments on pig
// and teapot_npm (1,554 against 1,681 and 1,308 against 1,342, `lucent build MESH --json` and with
// `--free-cut 0`; docs/performance.md, "Free cuts", has the measurements). Inherited ones
// (BuildOptions::free_cut_inherit) spare the children of a free cut their scoring: fewer of the side
// tests spent scoring (`--free-cut-inherit 0`, and without the option, gives scoring_side_tests 14.4M
// and 3.24M on pig, 2.88M and 1.32M on teapot_npm). The orders stay correct either way. The stats count
// the inherited cuts: on pig 562 nodes took one, of 880 tested (none without inheritance).
TEST(BspBuild, FreeCutsLowerGrowthAndInheritedOnesSaveScoring) {
  for (const char* name : {"pig.off", "teapot_npm.off"}) {
    Scene scene = load_scene(mesh_path(name));
    BuildOptions off, every_node;
    off.free_cut = 0.0;
    every_node.free_cut_inherit = 0;
    const BuildResult with = build_bsp(scene), without = build_bsp(scene, off),
                      scored = build_bsp(scene, every_node);
    EXPECT_LT(with.stats.fragments, without.stats.fragments) << name;
    EXPECT_LT(with.stats.splits, without.stats.splits) << name;
    EXPECT_LT(double(with.stats.scoring_side_tests), 0.8 * double(scored.stats.scoring_side_tests)) << name;
    EXPECT_GT(with.stats.inherited_free_cuts, with.stats.nodes / 10) << name;
    EXPECT_GE(with.stats.inherited_free_cuts_tried, with.stats.inherited_free_cuts) << name;
    EXPECT_EQ(scored.stats.inherited_free_cuts_tried, 0u) << name;
    expect_zero_violations(scene, without, 8);
    expect_zero_violations(scene, scored, 8);
  }
}

// The free-plane search (BuildOptions::free_search) adds to a node's sampled candidates support planes
// that split none of its fragments, found by testing them against every fragment: fewer fragments on
// the issue's closed meshes (seed 1, `lucent build MESH --json` and with `--free-search 0`: bones 11,012
// against 11,562, elephant 10,334 against 10,646, spot 9,886 against 10,258). Each node that takes such
// a plane checks that it split nothing (BuildStats::scoring_mismatches), and the orders stay correct.
TEST(BspBuild, FreePlaneSearchLowersGrowthAndItsPlanesSplitNothing) {
  for (const char* name : {"bones.off", "elephant.off", "spot.obj"}) {
    Scene scene = load_scene(mesh_path(name));
    BuildOptions off;
    off.free_search = 0;
    const BuildResult with = build_bsp(scene), without = build_bsp(scene, off);
    EXPECT_LT(double(with.stats.fragments), 0.98 * double(without.stats.fragments)) << name;
    EXPECT_GT(with.stats.searched_free_cuts, with.stats.nodes / 100) << name;
    EXPECT_GT(with.stats.free_search_tests, 0u) << name;
    EXPECT_EQ(with.stats.scoring_mismatches, 0u) << name;
    EXPECT_EQ(without.stats.searched_free_cuts, 0u) << name;
    EXPECT_EQ(without.stats.free_search_tests, 0u) << name;
    expect_zero_violations(scene, with, 8);
  }
}

// BuildOptions::tries builds each subtree below 256 fragments several ways and keeps, for each, the
// way that made the fewest vertices. The trials of 4 tries are those of 2 and two more, so each subtree
// keeps as few vertices or fewer. On a closed mesh the output is a closed triangulation, so it has two
// triangles for every vertex (Euler): if the final build rebuilds every subtree as its chosen trial did,
// fragments + 2 x vertices saved is the first trial's fragment count, the same for every count of tries
// (pig: 1,551 + 2 x 5 = 1,517 + 2 x 22 = 1,561, `lucent build pig.off --json --tries 2`, `--tries 4`).
// The tree is the same for any thread count, and its order correct.
TEST(BspBuild, TriedSubtreesKeepTheirBestWay) {
  Scene scene = load_scene(mesh_path("pig.off"));
  BuildOptions two, four, four_one_thread;
  two.tries = 2;
  four.tries = four_one_thread.tries = 4;
  four_one_thread.threads = 1;
  const BuildResult r2 = build_bsp(scene, two), r4 = build_bsp(scene, four),
                    r4_one = build_bsp(scene, four_one_thread);
  EXPECT_EQ(r2.stats.tries, 2u);
  EXPECT_GT(r2.stats.tried_subtrees, 4u);
  EXPECT_EQ(r4.stats.tried_subtrees, r2.stats.tried_subtrees);
  EXPECT_GT(r4.stats.tried_vertices_saved, r2.stats.tried_vertices_saved);
  EXPECT_EQ(r2.stats.fragments + 2 * r2.stats.tried_vertices_saved,
            r4.stats.fragments + 2 * r4.stats.tried_vertices_saved);
  EXPECT_LT(r4.stats.fragments, r2.stats.fragments);
  EXPECT_GT(r4.stats.tries_seconds, 0.0);
  // The trials and the tree (the top once, the chosen subtrees once) are parts of the build's time.
  EXPECT_LE(r4.stats.tries_seconds + r4.stats.tree_seconds, r4.stats.seconds);
  EXPECT_EQ(encode_lbsp(r4.model), encode_lbsp(r4_one.model));
  expect_valid_build(scene, r4);
  expect_zero_violations(scene, r4, 8);
}

// Nested convex shells make no vertex in any subtree (chains, nothing split): one trial shows it, and
// the rest are skipped. Same fragments as without tries.
TEST(BspBuild, TriesStopWhenNoSubtreeMakesAVertex) {
  Scene scene = generate_scene("nested-shells");
  BuildOptions eight;
  eight.tries = 8;
  const BuildResult r = build_bsp(scene, eight);
  EXPECT_EQ(r.stats.tries, 1u);
  EXPECT_GT(r.stats.tried_subtrees, 10u);
  EXPECT_EQ(r.stats.tried_vertices_saved, 0u);
  EXPECT_EQ(r.stats.fragments, r.stats.input_triangles);
  expect_zero_violations(scene, r, 8);
}

// The phases of a build with tries, in order, each fraction in [0, 1]: the top's tree, the trials, the
// chosen subtrees' tree, then the rest; when trial 0 is the build (nested shells: no subtree makes a
// vertex), no final subtrees, and its own later phases are still reported.
TEST(BspBuild, TriesReportTheirPhasesInOrder) {
  for (const auto& [generator, expected] :
       {std::pair<std::string, std::vector<std::string>>{
            "soup", {"planes", "tree", "tries", "tree", "tjunctions", "output", "done"}},
        {"nested-shells", {"planes", "tree", "tries", "tjunctions", "output", "done"}}}) {
    Scene scene = generate_scene(generator);
    BuildOptions o;
    o.tries = 3;
    std::vector<std::string> phases;
    bool in_range = true;
    o.progress = [&](const char* phase, double fraction) {
      if (phases.empty() || phases.back() != phase) phases.push_back(phase);
      in_range = in_range && fraction >= 0.0 && fraction <= 1.0;
    };
    build_bsp(scene, o);
    EXPECT_EQ(phases, expected) << generator;
    EXPECT_TRUE(in_range) << generator;
  }
}

TEST(BspBuild, FragmentLimitIsAClearError) {
  Scene scene = generate_scene("soup");
  BuildOptions o;
  o.max_fragments = scene.translucent_triangle_count() + 1;
  try {
    build_bsp(scene, o);
    FAIL() << "expected BuildError";
  } catch (const BuildError& e) {
    EXPECT_NE(std::string(e.what()).find("max-fragments"), std::string::npos) << e.what();
  }
}

TEST(BspBuild, MemoryLimitIsAClearError) {
  Scene scene = generate_scene("soup");
  BuildOptions o;
  o.max_memory_bytes = 64 << 10;  // far below what the soup's splits need
  try {
    build_bsp(scene, o);
    FAIL() << "expected BuildError";
  } catch (const BuildError& e) {
    EXPECT_NE(std::string(e.what()).find("max-memory-mb"), std::string::npos) << e.what();
  }
  o.max_memory_bytes = std::size_t(1) << 30;
  EXPECT_GT(build_bsp(scene, o).stats.fragments, 0u);
}

}  // namespace
}  // namespace lucent
