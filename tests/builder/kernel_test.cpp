// The arithmetic kernels of the builder (`--kernel exact|filtered|double`): what each one produces and
// the documented ways the inexact ones fail. The sweep over many cases and kernels is
// kernel_robustness_test.cpp and bench/robustness_bench.cpp; this file covers the option itself.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "lucent/build.hpp"
#include "lucent/geometry.hpp"
#include "support/invariants.hpp"

namespace lucent {
namespace {

constexpr ArithmeticKernel kAll[] = {ArithmeticKernel::Exact, ArithmeticKernel::Filtered,
                                     ArithmeticKernel::Double};

BuildResult build_with(const Scene& scene, ArithmeticKernel kernel, double epsilon = 1e-5,
                       bool absolute = false) {
  BuildOptions o;
  o.kernel = kernel;
  o.epsilon = epsilon;
  o.epsilon_absolute = absolute;
  return build_bsp(scene, o);
}

std::size_t total_violations(const Scene& scene, const BuildResult& r) {
  return test::total_violations(scene, r, 8);
}

TEST(Kernels, NamesRoundTrip) {
  for (ArithmeticKernel k : kAll) EXPECT_EQ(parse_kernel(kernel_name(k)), k);
  EXPECT_THROW(parse_kernel("float"), std::invalid_argument);
}

// Every kernel writes a valid file, records itself in it, and is deterministic.
TEST(Kernels, SameFormatRecordedAndDeterministic) {
  const Scene scene = generate_scene("pinwheel");
  for (ArithmeticKernel k : kAll) {
    BuildResult a = build_with(scene, k), b = build_with(scene, k);
    EXPECT_NO_THROW(validate_lbsp_model(a.model, kernel_name(k)));
    EXPECT_EQ(a.model.info.kernel, static_cast<uint32_t>(k));
    EXPECT_EQ(encode_lbsp(a.model), encode_lbsp(b.model)) << kernel_name(k);
    BspModel back = decode_lbsp(encode_lbsp(a.model).data(), encode_lbsp(a.model).size(), kernel_name(k));
    EXPECT_EQ(back.info.kernel, static_cast<uint32_t>(k));
    EXPECT_EQ(a.exact_vertices.size(), a.model.vertex_count()) << kernel_name(k);
  }
}

// The pinwheel's cycle needs splits, and at scale 1 every kernel breaks it for eyes in general position
// (from above and below every order of whole strips has a violation). Eyes exactly on a splitting
// plane are where the inexact kernels' rounded split points show (docs/robustness.md).
TEST(Kernels, AllBreakTheCycleAtUnitScale) {
  const Scene scene = generate_scene("pinwheel");
  const glm::dvec3 eyes[] = {{0.0, 0.0, 5.0}, {0.0, 0.0, -5.0}, {0.3, -0.2, 4.0}, {-40.0, 25.0, 33.0}};
  for (ArithmeticKernel k : kAll) {
    BuildResult r = build_with(scene, k);
    EXPECT_GT(r.stats.splits, 0u) << kernel_name(k);
    for (const glm::dvec3& eye : eyes)
      EXPECT_EQ(test::violations(r.model, r.exact_vertices, OrderMethod::Bsp, eye), 0u) << kernel_name(k);
  }
  // The same eyes catch an unsplit order: whole strips by centroid have a violation from above.
  const BspModel flat = flat_model(scene);
  EXPECT_GT(test::violations(flat, test::scene_points(scene), OrderMethod::Triangle, eyes[0]), 0u);
}

// The double kernel's tolerance is relative to the bounds diagonal by default, absolute on request.
TEST(Kernels, EpsilonIsRelativeUnlessAbsolute) {
  const Scene scene = scaled_and_moved(generate_scene("crossing"), 1e3, glm::dvec3(0.0));
  const double diagonal = scene.bounds().diagonal();
  EXPECT_DOUBLE_EQ(build_with(scene, ArithmeticKernel::Double, 1e-5).model.info.epsilon, 1e-5 * diagonal);
  EXPECT_DOUBLE_EQ(build_with(scene, ArithmeticKernel::Double, 1e-5, true).model.info.epsilon, 1e-5);
  EXPECT_EQ(build_with(scene, ArithmeticKernel::Filtered).model.info.epsilon, 0.0);
}

// The failure the issue describes: an absolute epsilon of 1e-5 on a model 1e-6 across puts every point
// within the tolerance of every plane, so nothing is split and the crossing quads, which have no
// correct order as whole quads, are drawn whole. The exact kernel splits them at any scale.
TEST(Kernels, AbsoluteEpsilonStopsSplittingSmallModels) {
  const Scene scene = scaled_and_moved(generate_scene("crossing"), 1e-6, glm::dvec3(0.0));
  BuildResult dbl = build_with(scene, ArithmeticKernel::Double, 1e-5, true);
  EXPECT_EQ(dbl.stats.splits, 0u);
  EXPECT_EQ(dbl.stats.nodes, 1u);  // all "coplanar" with the first splitter
  EXPECT_EQ(dbl.stats.fragments, dbl.stats.input_triangles);
  EXPECT_GT(total_violations(scene, dbl), 0u);

  BuildResult exact = build_with(scene, ArithmeticKernel::Exact);
  EXPECT_GT(exact.stats.splits, 0u);
  EXPECT_EQ(total_violations(scene, exact), 0u);
  // The relative default scales with the model and splits it too.
  EXPECT_GT(build_with(scene, ArithmeticKernel::Double).stats.splits, 0u);
}

// Limits hold for every kernel: the fragment cap is a clear BuildError naming the kernel.
TEST(Kernels, FragmentLimitIsAClearError) {
  Scene scene = generate_scene("soup", R"({"n": 200})");
  scene.source = "soup200";
  for (ArithmeticKernel k : {ArithmeticKernel::Filtered, ArithmeticKernel::Double}) {
    BuildOptions o;
    o.kernel = k;
    o.max_fragments = 300;
    try {
      build_bsp(scene, o);
      ADD_FAILURE() << kernel_name(k) << ": expected a BuildError";
    } catch (const BuildError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("soup200"), std::string::npos) << what;
      EXPECT_NE(what.find("--max-fragments"), std::string::npos) << what;
      EXPECT_NE(what.find(kernel_name(k)), std::string::npos) << what;
    }
  }
}

// Opaque objects never enter the tree, whatever the kernel.
TEST(Kernels, OpaqueObjectsPassThrough) {
  Scene scene = generate_scene("crossing");
  scene.objects[0].translucent = false;
  for (ArithmeticKernel k : kAll) {
    BuildResult r = build_with(scene, k);
    EXPECT_EQ(r.stats.opaque_triangles, scene.objects[0].mesh.triangles.size()) << kernel_name(k);
    EXPECT_EQ(r.model.opaque_triangles(), scene.objects[0].mesh.triangles.size()) << kernel_name(k);
    EXPECT_EQ(r.stats.splits, 0u) << kernel_name(k);  // one translucent quad alone needs no split
  }
}

}  // namespace
}  // namespace lucent
