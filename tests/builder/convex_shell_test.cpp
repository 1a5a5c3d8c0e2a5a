// The builder's convex-shell fast path (convex_shells.cpp): closed components in convex position
// become one chain of nodes without pair classification. What it must show: the path is taken where it
// applies (nested UV spheres, whose quads fold by an ulp; tessellated boxes with coplanar faces; a box
// whose diagonals fold visibly inward, so that some triangles are chords of the hull), never where it
// does not (non-convex, open, inside-out, intersected), pieces of a cut shell still do, and the order
// stays exact: 0 violations for eyes
// inside each shell, between shells, outside, far away and exactly on the chain's planes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "lucent/build.hpp"
#include "lucent/geometry.hpp"
#include "support/invariants.hpp"

namespace lucent {
namespace {

Object translucent(const std::string& name, Mesh mesh) {
  Object o;
  o.name = name;
  o.mesh = std::move(mesh);
  o.material.base_rgba = {0.4f, 0.6f, 0.9f, 0.5f};
  return o;
}

// A UV sphere from the nested-shells generator (its quads are planar only before rounding).
Object sphere(const std::string& name, int segments, double radius, glm::dvec3 center = glm::dvec3(0.0)) {
  Scene s = generate_scene("nested-shells", "{\"shells\": 1, \"segments\": " + std::to_string(segments) +
                                                ", \"radius\": " + std::to_string(radius) + "}");
  Object o = s.objects.at(0);
  o.name = name;
  for (glm::dvec3& p : o.mesh.positions) p += center;
  return o;
}

// The surface of [lo, hi] with n x n cells per face, outward, on an integer lattice mapped the same way
// by every face, so that shared vertices are bit-identical.
Mesh box(glm::dvec3 lo, glm::dvec3 hi, int n) {
  Mesh m;
  auto coord = [&](int axis, int i) { return i == n ? hi[axis] : lo[axis] + (hi[axis] - lo[axis]) * i / n; };
  auto vertex = [&](glm::ivec3 q) {
    m.positions.push_back({coord(0, q.x), coord(1, q.y), coord(2, q.z)});
    return static_cast<uint32_t>(m.positions.size() - 1);
  };
  // Face: fixed axis k at index 0 or n; u, v the other axes with u x v outward.
  for (int k = 0; k < 3; ++k)
    for (int high = 0; high < 2; ++high) {
      int u = (k + 1) % 3, v = (k + 2) % 3;
      if (!high) std::swap(u, v);
      std::vector<uint32_t> grid;
      for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
          glm::ivec3 q(0);
          q[k] = high ? n : 0;
          q[u] = i;
          q[v] = j;
          grid.push_back(vertex(q));
        }
      auto at = [&](int i, int j) { return grid[std::size_t(j) * (n + 1) + i]; };
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
          m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    }
  return m;
}

// The unit box, one quad per face, whose top corners at (-1,-1) and (1,1) are lowered by e and the other
// two raised: the points stay in convex position, but the top diagonal (between the lowered corners)
// folds inward visibly, and so may the sides'.
Mesh folded_box(double e) {
  Mesh m = box(glm::dvec3(-1.0), glm::dvec3(1.0), 1);
  for (glm::dvec3& p : m.positions)
    if (p.z == 1.0) p.z += (p.x == p.y) ? -e : e;
  return m;
}

Mesh reversed(Mesh m) {
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
  return m;
}

Scene scene_of(std::vector<Object> objects, const std::string& source) {
  Scene s;
  s.source = source;
  s.objects = std::move(objects);
  return s;
}

BuildResult expect_exact_order(const Scene& scene, std::vector<glm::dvec3> eyes) {
  BuildResult r = build_bsp(scene);
  const BspModel& m = r.model;
  EXPECT_TRUE(test::finite_and_in_range(m)) << scene.source;
  EXPECT_EQ(count_zero_area(r.exact_vertices, test::translucent_triangles(m)), 0u) << scene.source;
  EXPECT_LT(test::area_error_ratio(scene, r), 1.0) << scene.source;
  std::vector<glm::dvec3> standard = test::test_eyes(scene, r, 12);
  eyes.insert(eyes.end(), standard.begin(), standard.end());
  for (const glm::dvec3& eye : eyes)
    EXPECT_EQ(test::violations(m, r.exact_vertices, OrderMethod::Bsp, eye), 0u)
        << scene.source << " eye " << eye.x << "," << eye.y << "," << eye.z;
  return r;
}

// Eyes on a shell's planes: its vertices (input doubles: exactly on every plane through them), a few.
std::vector<glm::dvec3> vertices_of(const Object& o, std::size_t count) {
  std::vector<glm::dvec3> eyes;
  const std::size_t n = o.mesh.positions.size();
  for (std::size_t i = 0; i < count && i < n; ++i) eyes.push_back(o.mesh.positions[(i * 7919) % n]);
  return eyes;
}

TEST(ConvexShells, NestedSpheresAreChainsWithoutSplits) {
  Scene scene = generate_scene("nested-shells", R"({"shells": 4, "segments": 24})");
  scene.source = "nested-shells 4x24";
  std::vector<glm::dvec3> eyes = {glm::dvec3(0.0), {0.01, -0.02, 0.03}};
  for (double r : {0.2, 0.37, 0.62, 0.88, 1.3, 40.0})
    eyes.push_back(glm::normalize(glm::dvec3(0.3, -0.5, 0.8)) * r);
  for (const Object& o : scene.objects) {
    std::vector<glm::dvec3> on = vertices_of(o, 3);
    eyes.insert(eyes.end(), on.begin(), on.end());
  }
  BuildResult r = expect_exact_order(scene, eyes);
  EXPECT_EQ(r.stats.convex_shells, 4u);
  EXPECT_EQ(r.stats.convex_shell_triangles, r.stats.input_triangles);
  EXPECT_EQ(r.stats.splits, 0u);
  EXPECT_EQ(r.stats.fragments, r.stats.input_triangles);
}

TEST(ConvexShells, NestedShellsAreDeterministic) {
  Scene scene = generate_scene("nested-shells", R"({"shells": 3, "segments": 16})");
  EXPECT_EQ(encode_lbsp(build_bsp(scene).model), encode_lbsp(build_bsp(scene).model));
}

TEST(ConvexShells, TessellatedBoxHasOneNodePerFace) {
  Object cube = translucent("cube", box(glm::dvec3(-1.0), glm::dvec3(1.0), 3));
  Scene scene = scene_of({cube}, "box 3x3");
  std::vector<glm::dvec3> eyes = {glm::dvec3(0.0), {1.0, 0.1, 0.2}, {1.0, 1.0, 0.3}, {3.0, -2.0, 0.5}};
  std::vector<glm::dvec3> on = vertices_of(cube, 6);
  eyes.insert(eyes.end(), on.begin(), on.end());
  BuildResult r = expect_exact_order(scene, eyes);
  EXPECT_EQ(r.stats.convex_shells, 1u);
  EXPECT_EQ(r.stats.nodes, 6u) << "coplanar faces share their plane's node";
  EXPECT_EQ(r.stats.splits, 0u);
}

TEST(ConvexShells, SphereInBoxInSphere) {
  Object outer = sphere("outer", 20, 2.0, {0.05, -0.03, 0.02});
  Object middle = translucent("box", box(glm::dvec3(-1.0, -0.9, -0.8), glm::dvec3(1.0, 0.9, 0.8), 2));
  Object inner = sphere("inner", 12, 0.5, {0.1, 0.2, -0.1});
  Scene scene = scene_of({inner, outer, middle}, "sphere in box in sphere");
  std::vector<glm::dvec3> eyes = {{0.1, 0.2, -0.1}, {0.75, 0.0, 0.0}, {1.2, 1.1, 0.9}, {0.0, 0.0, 5.0}};
  for (const Object* o : {&outer, &middle, &inner}) {
    std::vector<glm::dvec3> on = vertices_of(*o, 3);
    eyes.insert(eyes.end(), on.begin(), on.end());
  }
  BuildResult r = expect_exact_order(scene, eyes);
  EXPECT_EQ(r.stats.convex_shells, 3u);
  EXPECT_EQ(r.stats.splits, 0u);
}

// Chords: the top triangles of the folded box are not faces of its hull; each has a vertex of the box
// strictly in front of its plane, which the chain puts in that link's front subtree.
TEST(ConvexShells, VisiblyFoldedBoxIsAShellWithChords) {
  for (double e : {0.2, 1e-9}) {
    Object folded = translucent("folded", folded_box(e));
    Object inside = sphere("inside", 10, 0.4);
    Scene scene = scene_of({folded, inside}, "folded box e=" + std::to_string(e));
    std::vector<glm::dvec3> eyes = {glm::dvec3(0.0), {0.0, 0.0, 0.9}, {0.0, 0.0, 1.5}, {0.9, -0.9, 1.0}};
    std::vector<glm::dvec3> corners = vertices_of(folded, 8);
    eyes.insert(eyes.end(), corners.begin(), corners.end());
    BuildResult r = expect_exact_order(scene, eyes);
    EXPECT_EQ(r.stats.convex_shells, 2u) << scene.source;
    EXPECT_EQ(r.stats.splits, 0u) << scene.source;
  }
}

TEST(ConvexShells, DentedBoxIsNotAShell) {
  Mesh m = box(glm::dvec3(-1.0), glm::dvec3(1.0), 2);
  for (glm::dvec3& p : m.positions)
    if (p == glm::dvec3(1.0, 0.0, 0.0)) p.x = 0.7;  // the centre of the +x face, pushed in
  Scene scene = scene_of({translucent("dented", m)}, "dented box");
  BuildResult r = expect_exact_order(scene, {glm::dvec3(0.0), {0.7, 0.0, 0.0}, {2.0, 0.1, 0.05}});
  EXPECT_EQ(r.stats.convex_shells, 0u);
}

TEST(ConvexShells, OpenAndInsideOutShellsAreNotShells) {
  Object open = sphere("open", 12, 1.0);
  open.mesh.triangles.pop_back();
  Object inside_out = sphere("inside-out", 12, 1.0);
  inside_out.mesh = reversed(inside_out.mesh);
  for (const Object& o : {open, inside_out}) {
    Scene scene = scene_of({o}, o.name);
    BuildResult r = expect_exact_order(scene, {glm::dvec3(0.0), {0.0, 0.0, 3.0}});
    EXPECT_EQ(r.stats.convex_shells, 0u) << o.name;
  }
}

// Two interpenetrating spheres: neither holds the other, so neither becomes a chain at the root; the
// general path must cut them where they cross.
TEST(ConvexShells, InterpenetratingShellsAreCut) {
  Object a = sphere("a", 12, 1.0), b = sphere("b", 12, 0.8, {0.9, 0.1, 0.05});
  Scene scene = scene_of({a, b}, "interpenetrating spheres");
  BuildResult r = expect_exact_order(scene, {glm::dvec3(0.0), {0.9, 0.1, 0.05}, {0.5, 0.0, 0.0}});
  EXPECT_GT(r.stats.splits, 0u);
  EXPECT_LT(r.stats.convex_shell_triangles, r.stats.input_triangles);
}

// A triangle through the sphere's surface: the sphere must not be laid out as a chain around it.
TEST(ConvexShells, TrianglePokingThroughIsNotInside) {
  Object s = sphere("s", 12, 1.0);
  Object spike;
  spike.name = "spike";
  spike.mesh.positions = {{-0.2, 0.0, -0.1}, {0.2, 0.0, -0.1}, {0.0, 0.05, 1.6}};
  spike.mesh.triangles = {{0, 1, 2}};
  Scene scene = scene_of({s, spike}, "sphere and spike");
  BuildResult r = expect_exact_order(scene, {glm::dvec3(0.0), {0.0, 0.0, 1.3}, {0.0, 2.0, 0.5}});
  EXPECT_GT(r.stats.splits, 0u);
}

TEST(ConvexShells, SideBySideShellsEachBecomeAChain) {
  Object a = sphere("a", 12, 1.0, {-1.5, 0.0, 0.0}), b = sphere("b", 12, 1.0, {1.5, 0.0, 0.0});
  Scene scene = scene_of({a, b}, "side by side");
  BuildResult r = expect_exact_order(scene, {glm::dvec3(0.0), {-1.5, 0.0, 0.0}, {1.5, 0.2, 0.0}, {0, 5, 0}});
  EXPECT_EQ(r.stats.fragments, r.stats.input_triangles) << "a plane between them cuts neither";
  EXPECT_GE(r.stats.convex_shells, 2u);
}

// A big triangle through the middle of a sphere: the links whose planes have the wall behind them form
// a partial chain, the rest of the sphere (pieces of a certified shell, some of them cut) follows.
TEST(ConvexShells, ShellCutByAWall) {
  Object s = sphere("s", 16, 1.0);
  Object wall;
  wall.name = "wall";
  wall.mesh.positions = {{-3.0, -2.0, 0.013}, {3.0, -2.0, 0.021}, {0.0, 3.0, -0.017}};
  wall.mesh.triangles = {{0, 1, 2}};
  Scene scene = scene_of({s, wall}, "sphere cut by a wall");
  BuildResult r = expect_exact_order(
      scene, {glm::dvec3(0.0), {0.0, 0.0, 0.5}, {0.1, 0.0, -0.5}, {0.0, 0.3, 3.0}, {0.0, 0.0, 0.013}});
  EXPECT_GT(r.stats.splits, 0u);
  EXPECT_GE(r.stats.convex_shells, 1u);
}

TEST(ConvexShells, GridOfSpheres) {
  std::vector<Object> objects;
  for (int i = 0; i < 8; ++i)
    objects.push_back(
        sphere("s" + std::to_string(i), 10, 1.0, 2.5 * glm::dvec3(i & 1, (i >> 1) & 1, i >> 2)));
  Scene scene = scene_of(objects, "grid of spheres");
  BuildResult r = expect_exact_order(scene, {{1.25, 1.25, 1.25},
                                             {0.0, 0.0, 0.0},
                                             {2.5, 1.25, 0.0},
                                             {9, -7, 8},
                                             {1.0, 1.25, 1.25},
                                             {1.0, 0.0, 0.0},
                                             {1.25, 1.0, 3.5}});  // on separating planes
  EXPECT_GE(r.stats.convex_shells, 8u);
  EXPECT_GT(r.stats.separating_planes, 0u) << "translated copies share their extreme coordinates";
  EXPECT_EQ(r.stats.splits, 0u);
}

}  // namespace
}  // namespace lucent
