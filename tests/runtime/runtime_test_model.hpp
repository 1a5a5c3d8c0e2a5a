// Hand-made BspModels for the runtime tests, and the checks every runtime test shares.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "lucent/runtime.hpp"

namespace lucent::test {

using Point = std::array<double, 3>;  // world space
using Tri = std::array<Point, 3>;
using Plane = std::array<double, 4>;  // n.x, n.y, n.z, d

// Builds a valid model node by node: each node's triangles are appended as one contiguous range, so
// the ranges tile the translucent triangles by construction. Each triangle gets its own three vertices.
class ModelBuilder {
 public:
  explicit ModelBuilder(Point origin = {0, 0, 0}) {
    for (int k = 0; k < 3; ++k) m_.origin[k] = origin[k];
  }

  uint32_t add_object(const std::string& name, uint8_t blend = 0, bool translucent = true,
                      const std::string& texture = "") {
    BspObject o;
    o.name = name;
    o.blend = blend;
    o.translucent = translucent;
    o.texture = texture;
    o.base_rgba[0] = 0.1f * static_cast<float>(m_.objects.size());
    m_.objects.push_back(o);
    return static_cast<uint32_t>(m_.objects.size() - 1);
  }

  // An axis-aligned plane (one non-zero normal component of +-1): its exact plane points are made here.
  int32_t add_node(const Plane& plane, const std::vector<Tri>& tris, uint32_t object = 0) {
    return add_node(plane, axis_plane_points(plane), tris, object);
  }

  // Any plane, with three points p0, p1, p2 that define it ((p1 - p0) x (p2 - p0) along the normal).
  int32_t add_node(const Plane& plane, const Tri& points, const std::vector<Tri>& tris, uint32_t object = 0) {
    BspNode n;
    for (int k = 0; k < 4; ++k) n.plane[k] = plane[k];
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) n.plane_points[3 * i + k] = points[i][k];
    n.first_triangle = static_cast<uint32_t>(m_.triangle_count());
    n.triangle_count = static_cast<uint32_t>(tris.size());
    for (const Tri& t : tris) add_triangle(t, object, {plane[0], plane[1], plane[2]});
    m_.nodes.push_back(n);
    m_.translucent_triangles = static_cast<uint32_t>(m_.triangle_count());
    return static_cast<int32_t>(m_.nodes.size() - 1);
  }

  void link(int32_t node, int32_t front, int32_t back) {
    m_.nodes[node].front = front;
    m_.nodes[node].back = back;
  }

  // Opaque triangles come after every translucent one.
  void add_opaque(const Tri& t, uint32_t object) { add_triangle(t, object, {0, 0, 1}); }

  BspModel finish(int32_t root = 0) {
    m_.root = m_.nodes.empty() ? kNoChild : root;
    for (int k = 0; k < 3; ++k) {
      m_.bounds_min[k] = m_.vertex_count() ? INFINITY : 0;
      m_.bounds_max[k] = m_.vertex_count() ? -INFINITY : 0;
    }
    for (std::size_t v = 0; v < m_.vertex_count(); ++v) {
      double p[3];
      world_position(m_, v, p);
      for (int k = 0; k < 3; ++k) {
        m_.bounds_min[k] = std::fmin(m_.bounds_min[k], p[k]);
        m_.bounds_max[k] = std::fmax(m_.bounds_max[k], p[k]);
      }
    }
    return m_;
  }

 private:
  void add_triangle(const Tri& t, uint32_t object, Point normal) {
    const uint32_t id = static_cast<uint32_t>(m_.triangle_count());
    for (int i = 0; i < 3; ++i) {
      m_.indices.push_back(static_cast<uint32_t>(m_.vertex_count()));
      for (int k = 0; k < 3; ++k) {
        m_.positions.push_back(static_cast<float>(t[i][k] - m_.origin[k]));
        m_.normals.push_back(static_cast<float>(normal[k]));
      }
      for (int k = 0; k < 4; ++k) m_.colors.push_back(static_cast<uint8_t>(40 * i + 10 * k + id));
      m_.uvs.push_back(0.5f * static_cast<float>(i));
      m_.uvs.push_back(0.25f * static_cast<float>(id));
    }
    m_.triangle_object.push_back(object);
    m_.triangle_source.push_back(id);  // submission order = triangle order unless a test changes it
  }

  static Tri axis_plane_points(const Plane& plane) {
    int axis = -1;
    for (int k = 0; k < 3; ++k)
      if (plane[k] != 0) axis = axis == -1 ? k : 3;
    if (axis < 0 || axis > 2 || std::fabs(plane[axis]) != 1) {
      ADD_FAILURE() << "add_node without plane points needs an axis-aligned unit plane";
      return {};
    }
    // p0 on the plane, then two unit steps whose cross product is +-e_axis, matching the normal's sign.
    const int i = (axis + 1) % 3, j = (axis + 2) % 3;
    Point p0 = {0, 0, 0};
    p0[axis] = -plane[3] / plane[axis];
    Point p1 = p0, p2 = p0;
    p1[plane[axis] > 0 ? i : j] += 1;
    p2[plane[axis] > 0 ? j : i] += 1;
    return {{p0, p1, p2}};
  }

  BspModel m_;
};

// The plane through a, b, c (normal along (b - a) x (c - a)), normalised in double: exact enough for
// validate_lbsp_model when the cross product is exact in double (small-integer or dyadic points).
inline Plane plane_through(const Point& a, const Point& b, const Point& c) {
  const Point u = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const Point n = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  const Plane p = {n[0] / len, n[1] / len, n[2] / len, 0};
  return {p[0], p[1], p[2], -(p[0] * a[0] + p[1] * a[1] + p[2] * a[2])};
}

// A small triangle lying in the plane x = c (for the x-split trees below).
inline Tri tri_at_x(double c, double y = 0, double z = 0) {
  return {{{c, y, z}, {c, y + 1, z}, {c, y, z + 1}}};
}
inline Tri tri_at_z(double c, double x = 0, double y = 0, double size = 1) {
  return {{{x, y, c}, {x + size, y, c}, {x, y + size, c}}};
}

// Three nodes split along x: root x = 0 (triangles 0, 1), front child x = 1 (triangle 2), back child
// x = -1 (triangle 3), then one opaque triangle (4). Three objects, one of them opaque. Origin off zero.
inline BspModel three_node_model() {
  ModelBuilder b({0.5, -0.25, 2.0});
  const uint32_t glass = b.add_object("glass", 0, true, "glass.png");
  const uint32_t smoke = b.add_object("smoke", 3);
  const uint32_t wall = b.add_object("wall", 0, false);
  const int32_t root = b.add_node({1, 0, 0, 0}, {tri_at_x(0), tri_at_x(0, 2, 0)}, glass);
  const int32_t front = b.add_node({1, 0, 0, -1}, {tri_at_x(1)}, smoke);
  const int32_t back = b.add_node({1, 0, 0, 1}, {tri_at_x(-1)}, glass);
  b.link(root, front, back);
  b.add_opaque(tri_at_z(-3), wall);
  BspModel m = b.finish(root);
  m.info.kernel = 0;
  m.info.candidates = 16;
  m.info.seed = 7;
  m.info.input_triangles = 3;
  m.info.dropped_degenerate = 1;
  m.info.depth = 2;
  m.info.build_seconds = 0.25;
  return m;
}

// n nodes in a chain: node i has plane z = i, owns triangle i (at z = i), and its front child is i + 1.
// Positions only (no attributes), to keep a 10^6-level chain small.
inline BspModel chain_model(uint32_t n) {
  BspModel m;
  m.objects.push_back(BspObject{});
  m.positions.reserve(9 * static_cast<std::size_t>(n));
  m.indices.reserve(3 * static_cast<std::size_t>(n));
  m.nodes.resize(n);
  for (uint32_t i = 0; i < n; ++i) {
    const float z = static_cast<float>(i);
    for (float p : {0.f, 0.f, z, 1.f, 0.f, z, 0.f, 1.f, z}) m.positions.push_back(p);
    for (uint32_t k = 0; k < 3; ++k) m.indices.push_back(3 * i + k);
    BspNode& node = m.nodes[i];
    node.plane[2] = 1;
    node.plane[3] = -static_cast<double>(i);
    const double points[9] = {0, 0, double(i), 1, 0, double(i), 0, 1, double(i)};
    std::copy(points, points + 9, node.plane_points);
    node.front = i + 1 < n ? static_cast<int32_t>(i + 1) : kNoChild;
    node.first_triangle = i;
    node.triangle_count = 1;
  }
  m.triangle_object.assign(n, 0);
  m.triangle_source.resize(n);
  for (uint32_t i = 0; i < n; ++i) m.triangle_source[i] = i;
  m.translucent_triangles = n;
  m.root = n ? 0 : kNoChild;
  m.bounds_max[0] = m.bounds_max[1] = 1;
  m.bounds_max[2] = n ? n - 1.0 : 0.0;
  return m;
}

inline void expect_same_model(const BspModel& a, const BspModel& b) {
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(a.origin[k], b.origin[k]);
    EXPECT_EQ(a.bounds_min[k], b.bounds_min[k]);
    EXPECT_EQ(a.bounds_max[k], b.bounds_max[k]);
  }
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.colors, b.colors);
  EXPECT_EQ(a.uvs, b.uvs);
  EXPECT_EQ(a.indices, b.indices);
  EXPECT_EQ(a.triangle_object, b.triangle_object);
  EXPECT_EQ(a.triangle_source, b.triangle_source);
  EXPECT_EQ(a.translucent_triangles, b.translucent_triangles);
  EXPECT_EQ(a.root, b.root);
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    for (int k = 0; k < 4; ++k) EXPECT_EQ(a.nodes[i].plane[k], b.nodes[i].plane[k]) << "node " << i;
    EXPECT_EQ(a.nodes[i].front, b.nodes[i].front) << "node " << i;
    EXPECT_EQ(a.nodes[i].back, b.nodes[i].back) << "node " << i;
    EXPECT_EQ(a.nodes[i].first_triangle, b.nodes[i].first_triangle) << "node " << i;
    EXPECT_EQ(a.nodes[i].triangle_count, b.nodes[i].triangle_count) << "node " << i;
    for (int k = 0; k < 9; ++k)
      EXPECT_EQ(a.nodes[i].plane_points[k], b.nodes[i].plane_points[k]) << "node " << i;
  }
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].name, b.objects[i].name);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(a.objects[i].base_rgba[k], b.objects[i].base_rgba[k]);
    EXPECT_EQ(a.objects[i].blend, b.objects[i].blend);
    EXPECT_EQ(a.objects[i].translucent, b.objects[i].translucent);
    EXPECT_EQ(a.objects[i].texture, b.objects[i].texture);
  }
  EXPECT_EQ(a.info.kernel, b.info.kernel);
  EXPECT_EQ(a.info.candidates, b.info.candidates);
  EXPECT_EQ(a.info.seed, b.info.seed);
  EXPECT_EQ(a.info.epsilon, b.info.epsilon);
  EXPECT_EQ(a.info.input_triangles, b.info.input_triangles);
  EXPECT_EQ(a.info.dropped_degenerate, b.info.dropped_degenerate);
  EXPECT_EQ(a.info.depth, b.info.depth);
  EXPECT_EQ(a.info.build_seconds, b.info.build_seconds);
}

// Every order method must emit each translucent triangle exactly once.
inline void expect_permutation(const std::vector<uint32_t>& order, std::size_t n) {
  ASSERT_EQ(order.size(), n);
  std::vector<uint8_t> seen(n, 0);
  for (uint32_t t : order) {
    ASSERT_LT(t, n);
    EXPECT_FALSE(seen[t]) << "triangle " << t << " emitted twice";
    seen[t] = 1;
  }
}

inline View perspective(double x, double y, double z) {
  View v;
  v.eye[0] = x;
  v.eye[1] = y;
  v.eye[2] = z;
  return v;
}

inline View orthographic(double x, double y, double z) {
  View v;
  v.orthographic = true;
  v.direction[0] = x;
  v.direction[1] = y;
  v.direction[2] = z;
  return v;
}

}  // namespace lucent::test
