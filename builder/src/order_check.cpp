// order_check.cpp — the exact order checker, the oracle of every order test.
//
// count_order_violations() counts pairs (A, B), A drawn before B, such that A occludes B: a set of rays
// from the eye e of positive solid angle meets A and then B behind it: the "does P obscure Q" question of
// depth sorting (Newell, Newell & Sancha 1972), answered exactly. Method: a conservative broad phase in
// double (circular bounding cones from the eye), then an exact narrow phase that clips B to the far side
// of A's plane and runs the separating-plane test on the two view cones, built only from CGAL Epeck
// orientation predicates.
//
// Why the narrow phase is exact and complete:
// - cone(T) = rays from e through T. If e lies on plane(T) (degenerate triangles included), cone(T) has no
//   solid angle: T occludes nothing and nothing occludes it, so it takes part in no pair.
// - A ray from e (not on plane(A)) crosses plane(A) once, at its point on A, and all it meets later lies
//   strictly on the far side of plane(A). So A occludes B iff cone(A) and cone(B') overlap with positive
//   solid angle, where B' is B clipped to the open far half-space of plane(A): a convex polygon of <= 4
//   vertices, whose new vertices are B's edges cut by plane(A) (Epeck constructions of depth one).
// - B' lies beyond plane(A) (cut points and touching vertices on it) and A on it, so both cones lie in
//   the open half-space through e facing plane(A): there, central projection onto plane(A) is a valid
//   perspective map, taking the cones to two convex polygons, A itself and the shadow of B'. Two convex
//   polygons have disjoint interiors iff a line along an edge of one of them has each on its own closed
//   side (the 2D separating-axis theorem; touching along an edge or at a vertex is no overlap). Lifted
//   back, the candidates are the planes through e and an edge of A or of B': at most 7, each a genuine
//   plane (e is on neither plane(A) nor plane(B)).
// - Every test is orientation() on input points, the eye (a double, so exact) and depth-one cut points.
//   Tests whose answer is 0 by construction (a point against a plane through itself, recognised by vertex
//   index) are skipped: an exactly degenerate predicate is the slow case (~25 us).
//
// Broad phase: cone(T) lies inside the circular cone around axis(T) (the mean of the unit directions to
// its vertices) whose half-angle is the largest angle to a vertex plus a bound on the rounding of those
// directions. A circular cone is convex only below pi/2, so wider (or ill-conditioned) triangles get
// half-angle pi and meet everything. Two cones can overlap only if angle(axes) <= the sum of half-angles;
// a grid over the axes (one per size class of half-angle) finds those pairs without testing all n^2.
#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>

#include "exact_points_impl.hpp"
#include "lucent/build.hpp"

namespace lucent {

ExactPoints::ExactPoints() : impl_(std::make_shared<const Impl>()) {}

ExactPoints::ExactPoints(std::shared_ptr<const Impl> impl)
    : impl_(impl ? std::move(impl) : std::make_shared<const Impl>()) {}

ExactPoints ExactPoints::from_doubles(const std::vector<glm::dvec3>& points) {
  auto impl = std::make_shared<Impl>();
  impl->exact.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const glm::dvec3& p = points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw std::invalid_argument("ExactPoints::from_doubles: point " + std::to_string(i) + " is not finite");
    impl->exact.emplace_back(p.x, p.y, p.z);
  }
  impl->approx = points;
  return ExactPoints(std::move(impl));
}

std::size_t ExactPoints::size() const {
  return impl_->exact.size();
}

glm::dvec3 ExactPoints::approx(std::size_t i) const {
  return impl_->approx[i];
}

namespace {

using Point = ExactKernel::Point_3;
constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = std::numeric_limits<double>::epsilon();

/// A polygon vertex for the narrow phase: the point and what it is, so that known zeros are skipped.
struct ConeVertex {
  const Point* p;
  int64_t id;  ///< input vertex index, or negative for a cut point (unique within one test)
  const uint32_t* planes = nullptr;  ///< sorted ids of planes known to contain the point (hints)
  uint32_t plane_count = 0;
};

/// Number of plane ids common to three sorted lists (stops counting at 2: collinear).
int common_planes(const ConeVertex& a, const ConeVertex& b, const ConeVertex& c) {
  int n = 0;
  for (uint32_t i = 0; i < a.plane_count && n < 2; ++i) {
    const uint32_t id = a.planes[i];
    if (std::binary_search(b.planes, b.planes + b.plane_count, id) &&
        std::binary_search(c.planes, c.planes + c.plane_count, id))
      ++n;
  }
  return n;
}

/// Circular cone from the eye that contains cone(T).
struct BoundingCone {
  glm::dvec3 axis{0.0};
  double half_angle = kPi;  ///< >= pi/2 means "meets everything"
  double cos_half = -1.0, sin_half = 0.0;
};

double angle_between(const glm::dvec3& u, const glm::dvec3& v) {
  // atan2 of |cross| and dot stays accurate for small and large angles alike (acos does not).
  return std::atan2(glm::length(glm::cross(u, v)), glm::dot(u, v));
}

/// Unit vectors bucketed in a uniform 3D grid: find those within one cell of a query point.
class AxisGrid {
 public:
  double cell = 1.0;

  void add(const glm::dvec3& axis, uint32_t id) { entries_.emplace_back(key(cell_of(axis)), id); }

  void finish() {
    std::sort(entries_.begin(), entries_.end());
    for (uint32_t i = 0; i < entries_.size(); ++i)
      if (i == 0 || entries_[i].first != entries_[i - 1].first) first_.emplace(entries_[i].first, i);
  }

  template <class Fn>
  void for_each_near(const glm::dvec3& axis, Fn&& fn) const {
    if (entries_.empty()) return;
    const Cell c = cell_of(axis);
    for (int64_t x = c[0] - 1; x <= c[0] + 1; ++x)
      for (int64_t y = c[1] - 1; y <= c[1] + 1; ++y)
        for (int64_t z = c[2] - 1; z <= c[2] + 1; ++z) {
          const uint64_t k = key({x, y, z});
          const auto found = first_.find(k);
          if (found == first_.end()) continue;
          for (uint32_t i = found->second; i < entries_.size() && entries_[i].first == k; ++i)
            fn(entries_[i].second);
        }
  }

 private:
  using Cell = std::array<int64_t, 3>;
  Cell cell_of(const glm::dvec3& v) const {
    return {int64_t(std::floor(v.x / cell)), int64_t(std::floor(v.y / cell)),
            int64_t(std::floor(v.z / cell))};
  }
  // Axes are unit vectors and cells >= 1e-6, so each index fits in 21 bits with an offset.
  static uint64_t key(const Cell& c) {
    constexpr int64_t kOffset = int64_t(1) << 20;
    return (uint64_t(c[0] + kOffset) << 42) | (uint64_t(c[1] + kOffset) << 21) | uint64_t(c[2] + kOffset);
  }

  std::vector<std::pair<uint64_t, uint32_t>> entries_;  ///< (cell key, id), sorted
  std::unordered_map<uint64_t, uint32_t> first_;        ///< cell key -> first entry
};

class OrderChecker {
 public:
  OrderChecker(const ExactPoints::Impl& points, const std::vector<Triangle>& tris, const glm::dvec3& eye)
      : points_(points), tris_(tris), eye_d_(eye), eye_(eye.x, eye.y, eye.z), eye_side_(tris.size(), 0) {
    // With plane hints, a plane common to a triangle's three vertices is its plane: points known to
    // be on it need no predicate.
    if (!points_.planes.empty()) {
      tri_plane_.assign(tris.size(), kNoPlane);
      for (std::size_t t = 0; t < tris.size(); ++t) {
        const auto &p0 = points_.planes[tris[t][0]], &p1 = points_.planes[tris[t][1]],
                   &p2 = points_.planes[tris[t][2]];
        for (uint32_t id : p0)
          if (std::binary_search(p1.begin(), p1.end(), id) && std::binary_search(p2.begin(), p2.end(), id)) {
            tri_plane_[t] = id;
            break;
          }
      }
    }
  }

  OrderCheckStats run(std::vector<std::pair<uint32_t, uint32_t>>* pairs) {
    OrderCheckStats stats;
    std::vector<uint32_t> live;  // draw positions of triangles that are not edge-on
    for (uint32_t t = 0; t < tris_.size(); ++t) {
      eye_side_[t] = side_of_plane(t);
      if (eye_side_[t] != 0) live.push_back(t);
    }
    std::vector<BoundingCone> cones(tris_.size());
    for (uint32_t t : live) cones[t] = bounding_cone(t);

    auto visit = [&](uint32_t s, uint32_t t) {
      ++stats.pairs_tested;
      const uint32_t a = std::min(s, t), b = std::max(s, t);
      if (occludes(a, b)) {
        ++stats.violations;
        if (pairs) pairs->emplace_back(a, b);
      }
    };

    // Wide cones meet everything.
    std::vector<uint32_t> wide, narrow;
    for (uint32_t t : live) (cones[t].half_angle >= 0.5 * kPi ? wide : narrow).push_back(t);
    for (std::size_t i = 0; i < wide.size(); ++i) {
      for (std::size_t j = i + 1; j < wide.size(); ++j) visit(wide[i], wide[j]);
      for (uint32_t t : narrow) visit(wide[i], t);
    }

    // Narrow cones: angle(axes) <= h_s + h_t bounds the chord |axis_s - axis_t|, hence every coordinate
    // difference. Axes go into 3D grids, one per size class k (cell c_k = kMinCell * 2^k holds h <=
    // 0.45 c_k), so the neighbours of s in any class k at or above its own lie within one cell of its
    // own: 27 cells. Each pair is found from its smaller class (from both ends within one class).
    constexpr double kMinCell = 1e-6;
    auto size_class = [&](double h) {
      int k = 0;
      for (double cell = kMinCell; h > 0.45 * cell; cell *= 2.0) ++k;
      return k;
    };
    std::vector<int> size_class_of(tris_.size(), 0);
    int classes = 0;
    for (uint32_t t : narrow)
      classes = std::max(classes, (size_class_of[t] = size_class(cones[t].half_angle)) + 1);
    std::vector<AxisGrid> grids(classes);
    for (int k = 0; k < classes; ++k) grids[k].cell = std::ldexp(kMinCell, k);
    for (uint32_t t : narrow) grids[size_class_of[t]].add(cones[t].axis, t);
    for (AxisGrid& grid : grids) grid.finish();
    for (uint32_t s : narrow) {
      const BoundingCone& cs = cones[s];
      for (int k = size_class_of[s]; k < classes; ++k) {
        grids[k].for_each_near(cs.axis, [&](uint32_t t) {
          if (size_class_of[t] == size_class_of[s] && t <= s) return;
          const BoundingCone& ct = cones[t];
          // dot >= cos(h_s + h_t), less a bound on the rounding of both sides: conservative.
          const double cos_sum = cs.cos_half * ct.cos_half - cs.sin_half * ct.sin_half;
          if (glm::dot(cs.axis, ct.axis) >= cos_sum - 1e-14) visit(s, t);
        });
      }
    }
    if (pairs) std::sort(pairs->begin(), pairs->end());
    return stats;
  }

 private:
  const Point& point(uint32_t v) const { return points_.exact[v]; }

  /// Sign of the eye against plane(T): 0 when T is seen edge-on or degenerate.
  int side_of_plane(uint32_t t) const {
    const Triangle& T = tris_[t];
    if (T[0] == T[1] || T[1] == T[2] || T[0] == T[2]) return 0;
    return int(CGAL::orientation(point(T[0]), point(T[1]), point(T[2]), eye_));
  }

  BoundingCone bounding_cone(uint32_t t) const {
    BoundingCone cone;
    glm::dvec3 dir[3];
    double error = 0.0;  // bound on the angle between each computed direction and the exact one
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3 v = points_.approx[tris_[t][k]];
      const glm::dvec3 d = v - eye_d_;
      const double len = glm::length(d);
      if (!(len > 0.0)) return cone;
      dir[k] = d / len;
      // approx is within one rounding of the point, the difference adds one more: relative to |d|.
      const double scale = std::abs(v.x) + std::abs(v.y) + std::abs(v.z) + std::abs(eye_d_.x) +
                           std::abs(eye_d_.y) + std::abs(eye_d_.z);
      error = std::max(error, 8.0 * kEps * (1.0 + scale / len));
    }
    const glm::dvec3 sum = dir[0] + dir[1] + dir[2];
    const double sum_len = glm::length(sum);
    if (!(sum_len > 1e-3) || !(error < 1e-6)) return cone;
    cone.axis = sum / sum_len;
    double half = 0.0;
    for (const glm::dvec3& d : dir) half = std::max(half, angle_between(cone.axis, d));
    half += error;
    if (half < 0.5 * kPi - 1e-6) {
      cone.half_angle = half;
      cone.cos_half = std::cos(half);
      cone.sin_half = std::sin(half);
    }
    return cone;
  }

  ConeVertex cone_vertex(uint32_t v) const {
    ConeVertex c{&point(v), int64_t(v)};
    if (!tri_plane_.empty()) {
      c.planes = points_.planes[v].data();
      c.plane_count = static_cast<uint32_t>(points_.planes[v].size());
    }
    return c;
  }

  bool on_plane(uint32_t v, uint32_t plane) const {
    if (plane == kNoPlane) return false;
    const auto& l = points_.planes[v];
    return std::binary_search(l.begin(), l.end(), plane);
  }

  /// orientation(e, P, Q, X), skipping the tests that are zero by construction: X is P or Q, or the
  /// three are known to lie on two common planes (a line).
  int side(const ConeVertex& P, const ConeVertex& Q, const ConeVertex& X) const {
    if (X.id == P.id || X.id == Q.id) return 0;
    if (X.plane_count && common_planes(P, Q, X) >= 2) return 0;
    return int(CGAL::orientation(eye_, *P.p, *Q.p, *X.p));
  }

  /// Whether plane(e, P, Q) has all of a on one closed side and all of b on the other.
  bool separates(const ConeVertex& P, const ConeVertex& Q, const ConeVertex* a, int na, const ConeVertex* b,
                 int nb) const {
    int side_a = 0;
    for (int k = 0; k < na; ++k) {
      const int s = side(P, Q, a[k]);
      if (s == 0) continue;
      if (side_a == 0)
        side_a = s;
      else if (s != side_a)
        return false;
    }
    assert(side_a != 0);  // A on a plane through e would mean e on plane(A)
    for (int k = 0; k < nb; ++k)
      if (side(P, Q, b[k]) == side_a) return false;
    return true;
  }

  /// Whether draw_order[a] occludes draw_order[b] (see the top of the file).
  bool occludes(uint32_t a, uint32_t b) const {
    const Triangle& A = tris_[a];
    const Triangle& B = tris_[b];
    const int far = -eye_side_[a];
    int o[3];
    bool any_far = false;
    for (int k = 0; k < 3; ++k) {
      const bool shared = B[k] == A[0] || B[k] == A[1] || B[k] == A[2] ||
                          (!tri_plane_.empty() && on_plane(B[k], tri_plane_[a]));
      o[k] = shared ? 0 : int(CGAL::orientation(point(A[0]), point(A[1]), point(A[2]), point(B[k])));
      any_far = any_far || o[k] == far;
    }
    if (!any_far) return false;

    // B' = B clipped to the far side of plane(A), in polygon order.
    Point cut[2];
    // A cut point lies on plane(A) and on every plane containing both ends of B's cut edge.
    uint32_t cut_planes[2][8];
    ConeVertex bv[4];
    int nb = 0, ncut = 0;
    for (int k = 0; k < 3; ++k) {
      const int k1 = (k + 1) % 3;
      if (o[k] != -far) bv[nb++] = cone_vertex(B[k]);
      if (o[k] != 0 && o[k1] == -o[k]) {
        cut[ncut] = ExactKernel().construct_plane_line_intersection_point_3_object()(
            point(A[0]), point(A[1]), point(A[2]), point(B[k]), point(B[k1]));
        ConeVertex c{&cut[ncut], -1 - ncut};
        if (!tri_plane_.empty()) {
          uint32_t* out = cut_planes[ncut];
          uint32_t n = 0;
          const auto &l0 = points_.planes[B[k]], &l1 = points_.planes[B[k1]];
          if (tri_plane_[a] != kNoPlane) out[n++] = tri_plane_[a];
          for (uint32_t id : l0)
            if (n < 8 && id != tri_plane_[a] && std::binary_search(l1.begin(), l1.end(), id)) out[n++] = id;
          std::sort(out, out + n);
          c.planes = out;
          c.plane_count = n;
        }
        bv[nb++] = c;
        ++ncut;
      }
    }
    const ConeVertex av[3] = {cone_vertex(A[0]), cone_vertex(A[1]), cone_vertex(A[2])};

    for (int k = 0; k < 3; ++k)
      if (separates(av[k], av[(k + 1) % 3], av, 3, bv, nb)) return false;
    for (int k = 0; k < nb; ++k)
      if (separates(bv[k], bv[(k + 1) % nb], av, 3, bv, nb)) return false;
    return true;
  }

  const ExactPoints::Impl& points_;
  const std::vector<Triangle>& tris_;
  glm::dvec3 eye_d_;
  Point eye_;
  std::vector<int> eye_side_;  ///< per draw position: side of the eye against plane(T), 0 = edge-on
  static constexpr uint32_t kNoPlane = 0xffffffffu;
  std::vector<uint32_t> tri_plane_;  ///< with plane hints: a plane known to contain the triangle
};

}  // namespace

OrderCheckStats count_order_violations(const ExactPoints& points, const std::vector<Triangle>& draw_order,
                                       const glm::dvec3& eye,
                                       std::vector<std::pair<uint32_t, uint32_t>>* violating_pairs) {
  if (!std::isfinite(eye.x) || !std::isfinite(eye.y) || !std::isfinite(eye.z))
    throw std::invalid_argument("count_order_violations: the eye is not finite");
  const std::size_t n = points.size();
  for (std::size_t t = 0; t < draw_order.size(); ++t)
    for (uint32_t v : draw_order[t])
      if (v >= n)
        throw std::invalid_argument("count_order_violations: triangle " + std::to_string(t) +
                                    " has vertex index " + std::to_string(v) + " >= " + std::to_string(n) +
                                    " points");
  if (violating_pairs) violating_pairs->clear();
  return OrderChecker(points.impl(), draw_order, eye).run(violating_pairs);
}

OrderCheckStats count_order_violations(const ExactPoints& points, const std::vector<Triangle>& draw_order,
                                       const glm::dvec3& eye) {
  return count_order_violations(points, draw_order, eye, nullptr);
}

}  // namespace lucent
