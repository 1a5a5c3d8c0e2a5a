// SceneOrder: moving models ordered among themselves. Separated models give an exact combined order
// (the exact checker on all triangles); overlapping pairs and cycles are reported, none missed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "lucent/runtime.hpp"
#include "scene_test_models.hpp"

namespace lucent::test {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Rotations by quarter turns about z, then x: integer entries, so transformed coordinates stay exact.
RigidTransform quarter_turns(int about_z, int about_x, const glm::dvec3& t) {
  const int cz[4] = {1, 0, -1, 0}, sz[4] = {0, 1, 0, -1};
  const double c = cz[about_z % 4], s = sz[about_z % 4], cx = cz[about_x % 4], sx = sz[about_x % 4];
  // Rx * Rz
  const double rz[9] = {c, -s, 0, s, c, 0, 0, 0, 1};
  const double rx[9] = {1, 0, 0, 0, cx, -sx, 0, sx, cx};
  RigidTransform out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      out.rotation[3 * i + j] = rx[3 * i] * rz[j] + rx[3 * i + 1] * rz[3 + j] + rx[3 * i + 2] * rz[6 + j];
  out.translation[0] = t.x;
  out.translation[1] = t.y;
  out.translation[2] = t.z;
  return out;
}

// A rotation about the unit axis by angle (generic: rounded entries).
RigidTransform axis_angle(glm::dvec3 axis, double angle, const glm::dvec3& t) {
  axis = glm::normalize(axis);
  const double c = std::cos(angle), s = std::sin(angle), k = 1 - c;
  const double x = axis.x, y = axis.y, z = axis.z;
  RigidTransform out;
  const double r[9] = {c + x * x * k,     x * y * k - z * s, x * z * k + y * s,
                       y * x * k + z * s, c + y * y * k,     y * z * k - x * s,
                       z * x * k - y * s, z * y * k + x * s, c + z * z * k};
  std::copy(r, r + 9, out.rotation);
  out.translation[0] = t.x;
  out.translation[1] = t.y;
  out.translation[2] = t.z;
  return out;
}

double dyadic(double x) {
  return std::round(x * 64) / 64;
}

View eye_at(const glm::dvec3& e) {
  View v;
  v.eye[0] = e.x;
  v.eye[1] = e.y;
  v.eye[2] = e.z;
  return v;
}

double radius(const BspModel& m) {
  double r = 0;
  for (std::size_t v = 0; v < m.vertex_count(); ++v) {
    double p[3];
    world_position(m, v, p);
    r = std::max(r, std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]));
  }
  return r;
}

TEST(SceneOrder, SeparatedMovingModelsHaveNoOrderViolationsOver100Frames) {
  // Small models (the exact checker on moved exact points costs about 1 ms per 10 triangles): two
  // random soups (many splits) and two nested spheres.
  const BuildResult& soup1 = built_generated("soup", R"({"n": 60, "seed": 3})");
  const BuildResult& shells = built_generated("nested-shells", R"({"shells": 2, "segments": 8})");
  const BuildResult& soup2 = built_generated("soup", R"({"n": 60, "seed": 4})");
  SceneOrder scene({&soup1.model, &shells.model, &soup2.model});
  const std::vector<const ExactPoints*> exact = {&soup1.exact_vertices, &shells.exact_vertices,
                                                 &soup2.exact_vertices};
  const double r = std::max({radius(soup1.model), radius(shells.model), radius(soup2.model)});
  const double spacing = dyadic(2.5 * r);
  std::size_t total_violations = 0, eyes_between = 0;
  for (int f = 0; f < 100; ++f) {
    for (int i = 0; i < 3; ++i) {
      const double wobble = dyadic(0.2 * r * std::sin(0.1 * f + i));
      scene.set_transform(i,
                          quarter_turns(f / 7 + i, f / 11 + 2 * i,
                                        {spacing * (i - 1) + wobble, wobble, dyadic(0.1 * r * i) - wobble}));
    }
    glm::dvec3 eye;
    if (f % 10 == 9) {  // in the gap between two models
      eye = {spacing * ((f / 10) % 2 - 0.5), 0, 0};
      ++eyes_between;
    } else {
      const double a = 2 * kPi * f / 100;
      eye = {dyadic(4 * r * std::cos(a)), dyadic(r * std::sin(3 * a)), dyadic(4 * r * std::sin(a))};
    }
    const View view = eye_at(eye);
    const SceneOrderResult& result = scene.order(view);
    ASSERT_TRUE(result.exact()) << "frame " << f;
    ASSERT_EQ(result.models.size(), 3u);
    total_violations += scene_violations(scene, exact, result.models, view);
  }
  EXPECT_EQ(total_violations, 0u);
  EXPECT_EQ(eyes_between, 10u);
}

TEST(SceneOrder, InterpenetratingMovingElephantsAreReported) {
  const BspModel& elephant = built_mesh("elephant.off");
  const BspModel& pig = built_mesh("pig.off");
  SceneOrder scene({&elephant, &elephant, &pig});
  const double r = radius(elephant);
  for (int f = 0; f < 100; ++f) {
    const double a = 0.05 * f;
    scene.set_transform(0, axis_angle({0, 1, 0}, a, {0, 0, 0}));
    scene.set_transform(1,
                        axis_angle({1, 1, 0}, -a, {0.3 * r * std::cos(a), 0.1 * r, 0.3 * r * std::sin(a)}));
    scene.set_transform(2, axis_angle({0, 0, 1}, a, {10 * r, 0, 0}));
    const SceneOrderResult& result = scene.order(eye_at({3 * r * std::cos(a), r, 3 * r * std::sin(a)}));
    ASSERT_EQ(result.overlapping.size(), 1u) << "frame " << f;
    EXPECT_EQ(result.overlapping[0], std::make_pair(0u, 1u));
    EXPECT_FALSE(result.exact());
    EXPECT_TRUE(result.cycles.empty());
    double plane[4];
    EXPECT_FALSE(scene.separating_plane(0, 1, plane));
    EXPECT_TRUE(scene.separating_plane(0, 2, plane));
  }
}

TEST(SceneOrder, MovingPinwheelShowsACycle) {
  const std::vector<BspModel>& strips = pinwheel_strips();
  SceneOrder scene({&strips[0], &strips[1], &strips[2]});
  for (int f = 0; f < 100; ++f) {
    const double a = 2 * kPi * f / 100;
    const glm::dvec3 t(0.5 * std::cos(a), 0.5 * std::sin(a), 0.1 * f);
    for (int i = 0; i < 3; ++i) scene.set_transform(i, axis_angle({0, 0, 1}, a, t));
    for (double height : {10.0, -10.0}) {  // from above and from below
      const SceneOrderResult& result = scene.order(eye_at(t + glm::dvec3(0.2, -0.1, height)));
      EXPECT_TRUE(result.overlapping.empty()) << "frame " << f;
      ASSERT_EQ(result.cycles.size(), 1u) << "frame " << f;
      EXPECT_EQ(result.cycles[0], (std::vector<uint32_t>{0, 1, 2}));
      EXPECT_EQ(result.models.size(), 3u);
    }
  }
}

// Many models at random places and rotations: every pair not reported as overlapping has a plane that
// really separates their vertices, and every constraint the order breaks is inside a reported cycle.
TEST(SceneOrder, NoOverlapOrCycleIsMissed) {
  const BspModel& pig = built_mesh("pig.off");
  const std::size_t n = 8;
  SceneOrder scene(std::vector<const BspModel*>(n, &pig));
  const double r = radius(pig);
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::size_t overlapping = 0, separated = 0;
  for (int f = 0; f < 20; ++f) {
    for (std::size_t i = 0; i < n; ++i)
      scene.set_transform(i, axis_angle({u(random), u(random), u(random) + 2}, 3 * u(random),
                                        {3 * r * u(random), 3 * r * u(random), 1.5 * r * u(random)}));
    const View view = eye_at({8 * r * u(random), 8 * r * u(random), 8 * r});
    const SceneOrderResult& result = scene.order(view);
    std::vector<std::size_t> position(n), cycle_of(n, SIZE_MAX);
    for (std::size_t k = 0; k < n; ++k) position[result.models[k]] = k;
    for (std::size_t c = 0; c < result.cycles.size(); ++c)
      for (uint32_t m : result.cycles[c]) cycle_of[m] = c;
    for (uint32_t a = 0; a < n; ++a)
      for (uint32_t b = a + 1; b < n; ++b) {
        const bool reported = std::find(result.overlapping.begin(), result.overlapping.end(),
                                        std::make_pair(a, b)) != result.overlapping.end();
        double plane[4];
        ASSERT_EQ(scene.separating_plane(a, b, plane), !reported);
        if (reported) {
          ++overlapping;
          continue;
        }
        ++separated;
        for (uint32_t model : {a, b})
          for (std::size_t t = 0; t < 3 * std::size_t(pig.translucent_triangles); ++t) {
            const glm::dvec3 p = world_vertex(pig, scene.transform(model), pig.indices[t]);
            const double s = plane[0] * p.x + plane[1] * p.y + plane[2] * p.z + plane[3];
            ASSERT_TRUE(model == a ? s > 0 : s < 0) << "frame " << f << " pair " << a << " " << b;
          }
        const double eye_side =
            plane[0] * view.eye[0] + plane[1] * view.eye[1] + plane[2] * view.eye[2] + plane[3];
        const bool a_first = eye_side < 0;  // the eye on b's side: a is farther
        if (eye_side != 0 && (position[a] < position[b]) != a_first) {
          EXPECT_NE(cycle_of[a], SIZE_MAX) << "frame " << f;
          EXPECT_EQ(cycle_of[a], cycle_of[b]) << "frame " << f;
        }
      }
  }
  EXPECT_GT(overlapping, 0u);
  EXPECT_GT(separated, 0u);
}

TEST(SceneOrder, RejectsReflectionsAndEmptyModels) {
  const BspModel& pig = built_mesh("pig.off");
  SceneOrder scene({&pig});
  RigidTransform mirror;
  mirror.rotation[0] = -1;
  EXPECT_THROW(scene.set_transform(0, mirror), std::invalid_argument);
  RigidTransform skew;
  skew.rotation[1] = 0.5;
  EXPECT_THROW(scene.set_transform(0, skew), std::invalid_argument);
  EXPECT_THROW(scene.set_transform(1, RigidTransform{}), std::out_of_range);
  BspModel empty;
  EXPECT_THROW(SceneOrder({&empty}), std::invalid_argument);
  EXPECT_THROW(SceneOrder({nullptr}), std::invalid_argument);
}

}  // namespace
}  // namespace lucent::test
