// Internal: exact side-of-plane predicates on vertices defined from the input (no CGAL type here).
//
// Every plane is the support plane of an input triangle, given by three input points. Every fragment
// vertex is defined by what made it, never by constructed coordinates:
//   Input      an input point p
//   EdgePlane  the input edge (p, q) cut by plane Q
//   ThreePlane the intersection of planes S (a triangle's support), Q1 and Q2
// so every predicate is a polynomial of bounded degree in the input doubles. Each is evaluated first in
// interval arithmetic and, only when the interval cannot decide, exactly with rationals (CGAL); the
// side of an input point is orient3d of four input doubles, decided by Shewchuk's filter and
// expansions instead. The signs are therefore exact, whatever the scale or the distance from the origin.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "lucent/build.hpp"
#include "robust_orient3d.hpp"

namespace lucent::exact {

enum class VertexKind : uint8_t { Input = 0, EdgePlane = 1, ThreePlane = 2 };

/// What defines a vertex. Input: a = point. EdgePlane: a, b = edge end points (a < b), c = plane.
/// ThreePlane: a = support plane, b < c = the two cutting planes.
struct VertexDef {
  VertexKind kind = VertexKind::Input;
  uint32_t a = 0, b = 0, c = 0;
  bool operator==(const VertexDef& o) const { return kind == o.kind && a == o.a && b == o.b && c == o.c; }
};

struct KernelStats {
  std::size_t side_tests = 0;       ///< side-of-plane predicates evaluated
  std::size_t exact_fallbacks = 0;  ///< of those on constructed vertices (and of comparisons), decided by
                                    ///< rational arithmetic
};

class Kernel {
 public:
  /// `points` are the welded input points; they must outlive the kernel.
  explicit Kernel(const std::vector<glm::dvec3>& points);
  ~Kernel();
  /// A copy of `other` (its planes and what it knows of them) over `points`, a copy of its points.
  Kernel(const Kernel& other, const std::vector<glm::dvec3>& points);
  Kernel(const Kernel&) = delete;
  Kernel& operator=(const Kernel&) = delete;

  /// Registers the plane through points a, b, c (oriented by (b-a) x (c-a)); returns its id.
  uint32_t add_plane(uint32_t a, uint32_t b, uint32_t c);
  std::size_t plane_count() const;
  const std::array<uint32_t, 3>& plane_points(uint32_t plane) const;

  /// Exact sign of the plane's value at the vertex: +1 in front, -1 behind, 0 on it.
  int side(uint32_t plane, const VertexDef& v) { return side(plane, v, stats_); }
  /// Exact sign at an input point (fast path of side()).
  int side_of_point(uint32_t plane, uint32_t point) { return side_of_point(plane, point, stats_); }
  /// The same, counting into `stats` (the caller's, one per thread): safe to call from several threads
  /// at once while no plane is added.
  int side(uint32_t plane, const VertexDef& v, KernelStats& stats) const;
  int side_of_point(uint32_t plane, uint32_t point, KernelStats& stats) const;
  /// A plane through three input points that is not registered (a candidate being scored): its side
  /// tests are exact like those of registered planes, without adding the plane to the kernel.
  struct Probe {
    std::array<uint32_t, 3> points;
    std::array<uint32_t, 3> sorted;  // the points ascending (a registered plane through the same three)
    double interval[14];             // the interval plane (normal, point, offset), as the kernel keeps it
  };
  Probe probe(uint32_t a, uint32_t b, uint32_t c) const;
  int side(const Probe& plane, const VertexDef& v, KernelStats& stats) const;

  /// The side of an EdgePlane vertex where the sides of its edge's ends settle it: the point is strictly
  /// between them, so the plane's value there is a positive mix of theirs. 2 when they are strictly
  /// opposite (then the cut point itself must be tested).
  static int side_from_edge_ends(int sa, int sb) { return sa == 0 ? sb : (sb == 0 || sa == sb) ? sa : 2; }
  /// side() of a vertex that no input point settles: a ThreePlane vertex, or an EdgePlane vertex whose
  /// edge ends are strictly on opposite sides. Interval arithmetic, then rationals.
  int side_of_constructed(uint32_t plane, const VertexDef& v, KernelStats& stats) const;
  int side_of_constructed(const Probe& plane, const VertexDef& v, KernelStats& stats) const;

  /// Adds counts gathered by the const overloads.
  void add_stats(const KernelStats& s) {
    stats_.side_tests += s.side_tests;
    stats_.exact_fallbacks += s.exact_fallbacks;
  }
  /// True when planes p and q are the same geometric plane (either orientation).
  bool same_plane(uint32_t p, uint32_t q);
  /// Records that an input point lies exactly on the plane (known by construction, e.g. the corners of
  /// triangles merged into it), so that its side test is answered without evaluation.
  void add_point_on_plane(uint32_t plane, uint32_t point);
  /// The same for many points at once (any order, repeats allowed).
  void add_points_on_plane(uint32_t plane, const std::vector<uint32_t>& points);

  /// Exact comparison of coordinate `axis` (0, 1, 2) of two vertices: -1, 0, +1.
  int compare_coordinate(int axis, const VertexDef& u, const VertexDef& v);

  /// Double approximation of the vertex: a deterministic function of the definition alone, so two
  /// fragments that share a definition get bit-identical positions. Within a few ulps of exact; where
  /// `error` is given, a bound on |position(v) - exact point| per coordinate for this v goes there (0
  /// for an input point).
  glm::dvec3 position(const VertexDef& v, double* error = nullptr);
  /// A bound on |position(v) - exact point| per coordinate, for every v.
  double position_error() const;
  /// Unit normal and offset of the plane in double (n.p + d), for the runtime file.
  std::array<double, 4> plane_equation(uint32_t plane) const;

  /// True when every point of the ball (center, radius) is proven strictly on side `side` (+1 in front,
  /// -1 behind) of the plane; false when it is not or when interval arithmetic cannot prove it.
  bool ball_on_side(uint32_t plane, const glm::dvec3& center, double radius, int side) const;

  /// Exact points for the order checker: one per definition, then the `extra` points (exact doubles).
  /// `planes` (empty, or one sorted list per definition) are the plane ids known to contain each point.
  ExactPoints exact_points(const std::vector<VertexDef>& defs, const std::vector<glm::dvec3>& extra = {},
                           std::vector<std::vector<uint32_t>> planes = {});

  const KernelStats& stats() const { return stats_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  KernelStats stats_;
};

/// A proven upper bound on the distance |p - c| of two doubles from s, the value of
/// (p.x-c.x)^2 + (p.y-c.y)^2 + (p.z-c.z)^2 evaluated in double, differences included. Taking the largest
/// s over a point set bounds its radius about c.
double distance_bound(double computed_squared_distance);

}  // namespace lucent::exact
