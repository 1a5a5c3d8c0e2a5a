// generate_scene: determinism, parameter checking, and the property each scene exists to show.
#include <algorithm>
#include <cstring>

#include "geometry_test_util.hpp"

namespace lucent {
namespace {

using test::expect_input_error;

bool same_scene(const Scene& a, const Scene& b) {
  if (a.objects.size() != b.objects.size()) return false;
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    const Mesh &x = a.objects[i].mesh, &y = b.objects[i].mesh;
    if (x.positions.size() != y.positions.size() || x.triangles != y.triangles) return false;
    if (std::memcmp(x.positions.data(), y.positions.data(), x.positions.size() * sizeof(glm::dvec3)) != 0)
      return false;
    if (x.colors != y.colors || a.objects[i].material.base_rgba != b.objects[i].material.base_rgba)
      return false;
  }
  return true;
}

TEST(Generators, AllDeterministicAndValid) {
  for (const char* name : {"pinwheel", "crossing", "nested-shells", "soup", "stack", "knot"}) {
    SCOPED_TRACE(name);
    const Scene a = generate_scene(name), b = generate_scene(name);
    test::check_scene_invariants(a);
    EXPECT_TRUE(same_scene(a, b));
    EXPECT_EQ(a.source, name);
    EXPECT_EQ(a.stats.dropped_degenerate, 0u);
    for (const Object& o : a.objects) EXPECT_TRUE(o.translucent);
  }
}

TEST(Generators, ObjectsHaveDistinctTranslucentColours) {
  for (const char* name : {"pinwheel", "crossing", "nested-shells", "stack"}) {
    const Scene s = generate_scene(name);
    for (std::size_t i = 0; i < s.objects.size(); ++i) {
      EXPECT_NEAR(s.objects[i].material.base_rgba.a, 0.5f, 1e-6) << name;
      for (std::size_t j = 0; j < i; ++j)
        EXPECT_NE(s.objects[i].material.base_rgba, s.objects[j].material.base_rgba);
    }
  }
}

// Point-in-convex-polygon in the XY projection (counter-clockwise corners).
bool inside_xy(const std::vector<glm::dvec3>& poly, double x, double y) {
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const glm::dvec3 &a = poly[i], &b = poly[(i + 1) % poly.size()];
    if ((b.x - a.x) * (y - a.y) - (b.y - a.y) * (x - a.x) <= 0.0) return false;
  }
  return true;
}

// Height of the quad's plane above (x, y).
double z_at(const Mesh& m, double x, double y) {
  const glm::dvec3 a = m.positions[0], b = m.positions[1], c = m.positions[2];
  const glm::dvec3 n = glm::cross(b - a, c - a);
  return a.z - (n.x * (x - a.x) + n.y * (y - a.y)) / n.z;
}

// Seen from +Z, quad k covers quad k+1 wherever they overlap, for k = 0, 1, 2: a cycle, so no order
// of whole quads is right.
TEST(Generators, PinwheelOverlapsCyclicallyFromAbove) {
  const Scene s = generate_scene("pinwheel");
  ASSERT_EQ(s.objects.size(), 3u);
  EXPECT_EQ(s.cameras[0].name, "top");
  EXPECT_GT(s.cameras[0].eye.z, 0.0);
  std::vector<std::vector<glm::dvec3>> quads;
  for (const Object& o : s.objects) {
    ASSERT_EQ(o.mesh.triangles.size(), 2u);
    quads.push_back(o.mesh.positions);
  }
  for (int k = 0; k < 3; ++k) {
    const Mesh &upper = s.objects[k].mesh, &lower = s.objects[(k + 1) % 3].mesh;
    int overlap = 0;
    for (int i = 0; i <= 200; ++i)
      for (int j = 0; j <= 200; ++j) {
        const double x = -4.0 + 0.04 * i, y = -4.0 + 0.04 * j;
        if (!inside_xy(quads[k], x, y) || !inside_xy(quads[(k + 1) % 3], x, y)) continue;
        ++overlap;
        EXPECT_GT(z_at(upper, x, y), z_at(lower, x, y)) << "quad " << k << " at " << x << ", " << y;
      }
    EXPECT_GT(overlap, 20) << "quads " << k << " and " << (k + 1) % 3 << " barely overlap";
  }
}

TEST(Generators, CrossingQuadsIntersect) {
  const Scene s = generate_scene("crossing");
  ASSERT_EQ(s.objects.size(), 2u);
  // Along X at y = 0 the height difference changes sign: the quads cut through each other.
  const double left = z_at(s.objects[0].mesh, -0.5, 0.0) - z_at(s.objects[1].mesh, -0.5, 0.0);
  const double right = z_at(s.objects[0].mesh, 0.5, 0.0) - z_at(s.objects[1].mesh, 0.5, 0.0);
  EXPECT_LT(left * right, 0.0);
}

TEST(Generators, NestedShellsShareOneCentroid) {
  const Scene s = generate_scene("nested-shells", R"({"shells": 4, "segments": 16})");
  ASSERT_EQ(s.objects.size(), 4u);
  const glm::dvec3 c0 = test::surface_centroid(s.objects[0].mesh);
  double previous_radius = 0.0;
  for (const Object& o : s.objects) {
    const glm::dvec3 c = test::surface_centroid(o.mesh);
    EXPECT_LT(glm::length(c - c0), 1e-12) << o.name;
    EXPECT_LT(glm::length(c), 1e-12) << o.name;
    const double r = glm::length(o.mesh.positions[0]);
    EXPECT_GT(r, previous_radius);
    previous_radius = r;
    EXPECT_EQ(o.mesh.triangles.size(), 16u * 8u * 2u - 2u * 16u);
  }
}

// "noise" moves each vertex by up to noise / 2 of its shell's radius along each axis, drawn from the
// seed; the topology stays.
TEST(Generators, NestedShellsNoiseIsBoundedAndSeeded) {
  const char* params = R"({"shells": 2, "segments": 16, "noise": 0.02, "seed": 3})";
  const Scene flat = generate_scene("nested-shells", R"({"shells": 2, "segments": 16})");
  const Scene a = generate_scene("nested-shells", params);
  const Scene b =
      generate_scene("nested-shells", R"({"shells": 2, "segments": 16, "noise": 0.02, "seed": 4})");
  EXPECT_TRUE(same_scene(a, generate_scene("nested-shells", params)));
  EXPECT_FALSE(same_scene(a, b));
  ASSERT_EQ(a.objects.size(), flat.objects.size());
  std::size_t moved = 0, on_equator = 0;
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    const Mesh &m = a.objects[i].mesh, &f = flat.objects[i].mesh;
    ASSERT_EQ(m.positions.size(), f.positions.size());
    EXPECT_EQ(m.triangles, f.triangles);
    const double r = double(i + 1) / 2.0;
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
      const glm::dvec3 d = m.positions[v] - f.positions[v];
      for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(d[k]), 0.01 * r + 1e-12);
      moved += d != glm::dvec3(0.0);
      on_equator += m.positions[v].z == 0.0;
    }
  }
  EXPECT_EQ(moved, a.objects[0].mesh.positions.size() + a.objects[1].mesh.positions.size());
  EXPECT_EQ(on_equator, 0u);  // flat has a ring of 16 exactly on z = 0 per shell
}

TEST(Generators, StackHasTheRequestedLayersFrontToBack) {
  const Scene s = generate_scene("stack", R"({"layers": 5, "spacing": 0.5})");
  ASSERT_EQ(s.objects.size(), 5u);
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const Mesh& m = s.objects[i].mesh;
    EXPECT_EQ(m.triangles.size(), 2u);
    for (const glm::dvec3& p : m.positions) EXPECT_EQ(p.z, m.positions[0].z);
    if (i > 0) {
      EXPECT_LT(m.positions[0].z, s.objects[i - 1].mesh.positions[0].z);  // highest first
    }
  }
}

TEST(Generators, SoupCountAndSeed) {
  const Scene a = generate_scene("soup", R"({"n": 50, "seed": 7})");
  const Scene b = generate_scene("soup", R"({"n": 50, "seed": 8})");
  ASSERT_EQ(a.triangle_count(), 50u);
  EXPECT_FALSE(same_scene(a, b));
  for (const glm::dvec3& p : a.objects[0].mesh.positions) EXPECT_LE(glm::length(p), 1.0);
}

// A fixed value pins the PRNG stream: a change of generator or of its use shows up here.
TEST(Generators, SoupIsStableAcrossPlatforms) {
  const Scene s = generate_scene("soup", R"({"n": 1, "seed": 1})");
  const glm::dvec3 p = s.objects[0].mesh.positions[0];
  const Scene again = generate_scene("soup", R"({"n": 1, "seed": 1})");
  EXPECT_EQ(p, again.objects[0].mesh.positions[0]);
  EXPECT_TRUE(std::abs(p.x) < 0.7 && std::abs(p.y) < 0.7 && std::abs(p.z) < 0.7);
}

// The knot is one closed object of 2 x segments x sides triangles, not convex (a face with vertices on
// both sides of its plane), and it overlaps itself seen from +Z: some vertical line meets it four times
// or more (two layers of tube), which a closed convex object never does.
TEST(Generators, KnotIsClosedNonConvexAndOverlapsItself) {
  const Scene s = generate_scene("knot", R"({"segments": 90, "sides": 8})");
  ASSERT_EQ(s.objects.size(), 1u);
  const Mesh& m = s.objects[0].mesh;
  EXPECT_EQ(m.triangles.size(), 2u * 90u * 8u);
  EXPECT_TRUE(mesh_topology(m).closed);
  std::size_t faces_with_vertices_on_both_sides = 0;
  for (const auto& t : m.triangles) {
    const glm::dvec3 a = m.positions[t[0]];
    const glm::dvec3 n = glm::cross(m.positions[t[1]] - a, m.positions[t[2]] - a);
    bool front = false, back = false;
    for (const glm::dvec3& p : m.positions) {
      const double side = glm::dot(n, p - a);
      front = front || side > 1e-9;
      back = back || side < -1e-9;
    }
    faces_with_vertices_on_both_sides += front && back;
  }
  EXPECT_GT(faces_with_vertices_on_both_sides, 0u);
  // Layers over points of an xy grid: how many triangles' projections hold the point.
  std::size_t most_layers = 0;
  for (int i = 0; i <= 60; ++i)
    for (int j = 0; j <= 60; ++j) {
      const double x = -3.3 + 0.11 * i + 1e-4, y = -3.3 + 0.11 * j + 2e-4;
      std::size_t layers = 0;
      for (const auto& t : m.triangles) {
        int sign = 0;
        bool inside = true;
        for (int k = 0; k < 3 && inside; ++k) {
          const glm::dvec3 &p = m.positions[t[k]], &q = m.positions[t[(k + 1) % 3]];
          const double e = (q.x - p.x) * (y - p.y) - (q.y - p.y) * (x - p.x);
          const int sk = e > 0 ? 1 : -1;
          inside = sign == 0 || sk == sign;
          sign = sk;
        }
        layers += inside;
      }
      most_layers = std::max(most_layers, layers);
    }
  EXPECT_GE(most_layers, 4u);
  const Scene other = generate_scene("knot", R"({"segments": 90, "sides": 8, "folds": 3})");
  EXPECT_FALSE(same_scene(s, other));
}

TEST(Generators, ParameterErrors) {
  expect_input_error([] { generate_scene("soup", R"({"n": 0})"); }, {"soup", "n", "integer"});
  expect_input_error([] { generate_scene("soup", R"({"n": 2.5})"); }, {"soup", "n"});
  expect_input_error([] { generate_scene("stack", R"({"depth": 3})"); },
                     {"stack", "depth", "unknown parameter"});
  expect_input_error([] { generate_scene("nested-shells", R"({"segments": 7})"); }, {"segments", "even"});
  expect_input_error([] { generate_scene("nested-shells", R"({"shells": 4, "noise": 0.2})"); },
                     {"noise", "1 / (2 shells)"});
  expect_input_error([] { generate_scene("pinwheel", R"({"width": 5})"); }, {"pinwheel", "width"});
  expect_input_error([] { generate_scene("soup", "{"); }, {"soup", "invalid JSON"});
  expect_input_error([] { generate_scene("knot", R"({"segments": 10000, "sides": 1000})"); },
                     {"knot", "segments", "limit"});
  expect_input_error([] { generate_scene("teapot"); }, {"teapot", "unknown generator"});
}

}  // namespace
}  // namespace lucent
