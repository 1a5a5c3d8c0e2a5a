// Numerical stability at the extremes: the exact builder must give a correct order (0 exact violations)
// and sound fragments whatever the scale, the distance from the origin, and for near-coplanar, sliver
// and touching configurations, with eyes on, next to and far from splitting planes.
#include <gtest/gtest.h>

#include <cmath>

#include "lucent/build.hpp"
#include "lucent/geometry.hpp"
#include "support/invariants.hpp"
#include "support/scenes.hpp"

namespace lucent {
namespace {

using test::triangle_object;

// Builds, checks the fragments, and checks the order exactly for the standard eyes plus `extra`.
void expect_sound(const Scene& scene, const std::vector<glm::dvec3>& extra = {}) {
  BuildResult r = build_bsp(scene);
  const BspModel& m = r.model;
  ASSERT_TRUE(test::finite_and_in_range(m)) << scene.source;
  EXPECT_EQ(count_zero_area(r.exact_vertices, test::translucent_triangles(m)), 0u) << scene.source;
  EXPECT_LT(test::area_error_ratio(scene, r), 1.0) << scene.source;
  std::vector<glm::dvec3> eyes = test::test_eyes(scene, r, 12);
  eyes.insert(eyes.end(), extra.begin(), extra.end());
  for (const glm::dvec3& eye : eyes)
    EXPECT_EQ(test::violations(m, r.exact_vertices, OrderMethod::Bsp, eye), 0u)
        << scene.source << " eye " << eye.x << "," << eye.y << "," << eye.z;
}

class Scales : public ::testing::TestWithParam<double> {};

TEST_P(Scales, GeneratedScenesStayExact) {
  const double scale = GetParam();
  for (const char* name : {"pinwheel", "crossing", "soup"}) {
    Scene s = scaled_and_moved(generate_scene(name), scale, glm::dvec3(0.0));
    s.source = std::string(name) + " x" + std::to_string(scale);
    expect_sound(s);
  }
}

INSTANTIATE_TEST_SUITE_P(Extremes, Scales, ::testing::Values(1e-6, 1e-3, 1.0, 1e3, 1e6));

TEST(Stability, FarFromTheOrigin) {
  for (const char* name : {"pinwheel", "crossing", "soup"}) {
    Scene s = scaled_and_moved(generate_scene(name), 1.0, glm::dvec3(1e7, -1e7, 1e7));
    s.source = std::string(name) + " at 1e7";
    expect_sound(s);
  }
}

// Two triangles crossing at a tiny dihedral angle: the intersection line must be found exactly, or one
// of them would be drawn wholly in front although they interpenetrate.
TEST(Stability, NearCoplanarCrossingPairs) {
  for (double angle : {1e-3, 1e-6, 1e-9, 1e-12}) {
    Scene s;
    s.source = "near-coplanar " + std::to_string(angle);
    const double t = std::tan(angle);
    s.objects.push_back(triangle_object("flat", {-1, -1, 0}, {1, -1, 0}, {0, 1, 0}));
    s.objects.push_back(triangle_object("tilted", {-1, 0.5, -t}, {1, 0.5, t}, {0, -0.9, t}));
    BuildResult r = build_bsp(s);
    EXPECT_GT(r.stats.splits, 0u) << s.source << ": crossing triangles must be split";
    expect_sound(s, {{0.1, 0.2, 3.0}, {0.1, 0.2, -3.0}, {0.3, 0.1, 1e-3}});
  }
}

TEST(Stability, ManyOverlappingTrianglesOnOnePlane) {
  Scene s;
  s.source = "coplanar stack";
  for (int i = 0; i < 12; ++i) {
    double d = 0.05 * i;
    s.objects.push_back(
        triangle_object("t" + std::to_string(i), {-1 + d, -1, 0}, {1, -1 + d, 0}, {0, 1 - d, 0}));
  }
  s.objects.push_back(triangle_object("crossing", {-1, 0, -1}, {1, 0, -1}, {0, 0, 1}));
  expect_sound(s, {{0.1, 0.1, 2.0}, {0.2, -0.3, -2.0}});
}

TEST(Stability, SliversWithHugeAspectRatio) {
  Scene s;
  s.source = "slivers";
  for (int i = 0; i < 6; ++i) {
    double z = 0.1 * i - 0.25;
    s.objects.push_back(triangle_object("sliver" + std::to_string(i), {-1, 1e-6 * i, z},
                                        {1, 1e-6 * i + 1e-7, -z}, {0, 1e-6 * i + 2e-6, 0.0}));
  }
  s.objects.push_back(triangle_object("wall", {0.1, -1, -1}, {0.1, 1, -1}, {0.1, 0, 1}));
  expect_sound(s, {{0.0, 3.0, 0.0}, {0.5, 1e-6, 0.01}});
}

// Planes through vertices and along edges of other triangles: zero sides must be exact, not "close".
TEST(Stability, TouchingAtVerticesAndAlongEdges) {
  Scene s;
  s.source = "touching";
  s.objects.push_back(triangle_object("base", {0, 0, 0}, {1, 0, 0}, {0, 1, 0}));
  s.objects.push_back(triangle_object("edge", {0, 0, 0}, {1, 0, 0}, {0.5, 0, 1}));    // shares an edge
  s.objects.push_back(triangle_object("vertex", {0, 1, 0}, {-1, 2, 1}, {1, 2, -1}));  // shares a vertex
  s.objects.push_back(triangle_object("through", {0.5, -1, -1}, {0.5, 2, -1}, {0.5, 0.5, 2}));  // x = 0.5
  expect_sound(s, {{0.25, 0.25, 0.0}, {0.5, 0.5, 0.5}, {0.5, -0.5, 0.25}});
}

TEST(Stability, EyesOnAndNextToASplittingPlane) {
  Scene s = generate_scene("crossing");
  BuildResult r = build_bsp(s);
  ASSERT_FALSE(r.model.nodes.empty());
  // A corner of the root's source triangle is exactly on the root plane; move it by 1e-12 of the
  // scene's size along the plane normal, both ways, and far away along it.
  const BspNode& root = r.model.nodes[0];
  glm::dvec3 n(root.plane[0], root.plane[1], root.plane[2]);
  const Object* obj = nullptr;
  uint32_t source = r.model.triangle_source[root.first_triangle], seen = 0;
  glm::dvec3 on(0.0);
  for (const Object& o : s.objects) {
    if (!o.translucent) continue;
    if (source < seen + o.mesh.triangles.size()) {
      obj = &o;
      on = o.mesh.positions[o.mesh.triangles[source - seen][0]];
      break;
    }
    seen += static_cast<uint32_t>(o.mesh.triangles.size());
  }
  ASSERT_NE(obj, nullptr);
  const double size = s.bounds().diagonal();
  expect_sound(s,
               {on, on + 1e-12 * size * n, on - 1e-12 * size * n, on + 1e6 * size * n, on - 1e6 * size * n});
}

// Outside the range where the runtime's side test is exact, the builder refuses clearly instead of
// writing a file the reader would reject (both found by fuzz_build; see tests/corpus/build/regressions).
TEST(Stability, OutOfRangeInputIsAClearError) {
  Scene tiny;
  tiny.source = "tiny";
  tiny.objects.push_back(triangle_object("t", {0, 7.75e-304, 0}, {1.5, 0, -1.5}, {0, -1.5, 1.5}));
  EXPECT_THROW(build_bsp(tiny), BuildError);
  Scene tilted;
  tilted.source = "tilted";
  tilted.objects.push_back(triangle_object("t", {0, 0, 0}, {1, 0, 0}, {0, 1, 1e-100}));
  try {
    build_bsp(tilted);
    FAIL() << "expected BuildError";
  } catch (const BuildError& e) {
    EXPECT_NE(std::string(e.what()).find("2^-300"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lucent
