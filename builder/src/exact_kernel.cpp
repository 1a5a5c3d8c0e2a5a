// Exact side-of-plane predicates on vertices defined from the input.
//
// The predicates are the classic filtered ones (Shewchuk 1997; CGAL's filtered kernels): evaluate the
// polynomial in interval arithmetic, and only when the interval contains zero, again with rationals.
// Planes are the support planes of input triangles: n = (b - a) x (c - a), value(x) = n . (x - a).
//
//   Input p:             value = n . (p - a)                                     (degree 3)
//   EdgePlane (p, q, Q): with A = Q(p), B = Q(q), C = P(p), D = P(q), the cut point is
//                        p + A / (A - B) (q - p), so P there = (A D - B C) / (A - B)  (degree 6)
//   ThreePlane (S,Q1,Q2): with M the 4x4 matrix of rows [n, d] of S, Q1, Q2, P and N its 3x3 normal
//                        block, Cramer's rule gives P(x) = det M / det N             (degree 11)
//
// No predicate ever sees a constructed coordinate, so none depends on an earlier rounding, and exact
// evaluation stays bounded in size whatever the depth of the tree.
#include "exact_kernel.hpp"

#include <CGAL/Exact_rational.h>
#include <CGAL/Interval_nt.h>
#include <CGAL/Mpzf.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "exact_points_impl.hpp"
#include "huge_pages.hpp"
#include "robust_orient3d.hpp"

namespace lucent::exact {
namespace {

using Interval = CGAL::Interval_nt<false>;
using Rational = CGAL::Exact_rational;

template <class NT>
struct Vec {
  NT x, y, z;
};
template <class NT>
Vec<NT> sub(const Vec<NT>& u, const Vec<NT>& v) {
  return {u.x - v.x, u.y - v.y, u.z - v.z};
}
template <class NT>
Vec<NT> cross(const Vec<NT>& u, const Vec<NT>& v) {
  return {u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x};
}
template <class NT>
NT dot(const Vec<NT>& u, const Vec<NT>& v) {
  return u.x * v.x + u.y * v.y + u.z * v.z;
}
template <class NT>
NT det3(const Vec<NT>& r0, const Vec<NT>& r1, const Vec<NT>& r2) {
  return dot(r0, cross(r1, r2));
}

template <class NT>
Vec<NT> to_vec(const glm::dvec3& p) {
  return {NT(p.x), NT(p.y), NT(p.z)};
}

/// Plane with normal n through point a: value(x) = n . (x - a) = n . x + d.
template <class NT>
struct Plane {
  Vec<NT> n;
  Vec<NT> a;
  NT d;
};

template <class NT>
Plane<NT> make_plane(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  Vec<NT> va = to_vec<NT>(a);
  Vec<NT> n = cross(sub(to_vec<NT>(b), va), sub(to_vec<NT>(c), va));
  NT d = -dot(n, va);
  return {n, va, d};
}

template <class NT>
NT value_at(const Plane<NT>& P, const Vec<NT>& x) {
  return dot(P.n, sub(x, P.a));
}

// 4x4 determinant of rows [n, d] of four planes, expanded along the last column.
template <class NT>
NT det4(const Plane<NT>& r0, const Plane<NT>& r1, const Plane<NT>& r2, const Plane<NT>& r3) {
  return -r0.d * det3(r1.n, r2.n, r3.n) + r1.d * det3(r0.n, r2.n, r3.n) - r2.d * det3(r0.n, r1.n, r3.n) +
         r3.d * det3(r0.n, r1.n, r2.n);
}

// Sign of the plane P at a vertex, in number type NT. Interval results may be uncertain.
template <class NT, class PlaneOf, class PointOf>
NT signed_value(const Plane<NT>& P, const VertexDef& v, PlaneOf plane_of, PointOf point_of, NT* denominator) {
  *denominator = NT(1);
  switch (v.kind) {
    case VertexKind::Input:
      return value_at(P, point_of(v.a));
    case VertexKind::EdgePlane: {
      const Plane<NT> Q = plane_of(v.c);
      Vec<NT> p = point_of(v.a), q = point_of(v.b);
      NT A = value_at(Q, p), B = value_at(Q, q), C = value_at(P, p), D = value_at(P, q);
      *denominator = A - B;
      return A * D - B * C;
    }
    case VertexKind::ThreePlane: {
      const Plane<NT> S = plane_of(v.a), Q1 = plane_of(v.b), Q2 = plane_of(v.c);
      *denominator = det3(S.n, Q1.n, Q2.n);
      return det4(S, Q1, Q2, P);
    }
  }
  return NT(0);
}

// Coordinate `axis` of a vertex as num / den, with ring operations only (NT need not divide): what
// coordinates() computes, the division left undone.
template <class NT, class PlaneOf, class PointOf>
void coordinate_fraction(int axis, const VertexDef& v, PlaneOf plane_of, PointOf point_of, NT* num, NT* den) {
  auto at = [axis](const Vec<NT>& u) -> const NT& { return axis == 0 ? u.x : axis == 1 ? u.y : u.z; };
  switch (v.kind) {
    case VertexKind::Input:
      *num = at(point_of(v.a));
      *den = NT(1);
      return;
    case VertexKind::EdgePlane: {  // p + A / (A - B) (q - p) = (A q - B p) / (A - B)
      const Plane<NT> Q = plane_of(v.c);
      const Vec<NT> p = point_of(v.a), q = point_of(v.b);
      const NT A = value_at(Q, p), B = value_at(Q, q);
      *num = A * at(q) - B * at(p);
      *den = A - B;
      return;
    }
    case VertexKind::ThreePlane: {  // Cramer's rule, as in coordinates()
      const Plane<NT> S = plane_of(v.a), Q1 = plane_of(v.b), Q2 = plane_of(v.c);
      Vec<NT> c[3] = {{S.n.x, Q1.n.x, Q2.n.x}, {S.n.y, Q1.n.y, Q2.n.y}, {S.n.z, Q1.n.z, Q2.n.z}};
      c[axis] = {-S.d, -Q1.d, -Q2.d};
      *num = dot(c[0], cross(c[1], c[2]));
      *den = det3(S.n, Q1.n, Q2.n);
      return;
    }
  }
}

// Coordinates of a vertex in number type NT (division included: used for positions and comparisons).
template <class NT, class PlaneOf, class PointOf>
Vec<NT> coordinates(const VertexDef& v, PlaneOf plane_of, PointOf point_of) {
  switch (v.kind) {
    case VertexKind::Input:
      return point_of(v.a);
    case VertexKind::EdgePlane: {
      const Plane<NT> Q = plane_of(v.c);
      Vec<NT> p = point_of(v.a), q = point_of(v.b);
      NT A = value_at(Q, p), B = value_at(Q, q);
      NT t = A / (A - B);
      Vec<NT> e = sub(q, p);
      return {p.x + t * e.x, p.y + t * e.y, p.z + t * e.z};
    }
    case VertexKind::ThreePlane: {
      const Plane<NT> S = plane_of(v.a), Q1 = plane_of(v.b), Q2 = plane_of(v.c);
      // Solve N x = -d by Cramer's rule on the columns of N (rows are the plane normals).
      NT det = det3(S.n, Q1.n, Q2.n);
      Vec<NT> c0{S.n.x, Q1.n.x, Q2.n.x}, c1{S.n.y, Q1.n.y, Q2.n.y}, c2{S.n.z, Q1.n.z, Q2.n.z};
      Vec<NT> rhs{-S.d, -Q1.d, -Q2.d};
      // det of columns (u, v, w) = u . (v x w)
      NT x = dot(rhs, cross(c1, c2)) / det;
      NT y = dot(c0, cross(rhs, c2)) / det;
      NT z = dot(c0, cross(c1, rhs)) / det;
      return {x, y, z};
    }
  }
  return {NT(0), NT(0), NT(0)};
}

// Sign of an interval, or 2 when it contains zero but is not exactly zero.
int certain_sign(const Interval& x) {
  if (x.inf() > 0) return 1;
  if (x.sup() < 0) return -1;
  if (x.inf() == 0 && x.sup() == 0) return 0;
  return 2;
}

}  // namespace

struct Kernel::Impl {
  const std::vector<glm::dvec3>& points;
  detail::BigVector<std::array<uint32_t, 3>> plane_points;
  detail::BigVector<Plane<Interval>> interval_planes;
  detail::BigVector<std::vector<uint32_t>> extra_points;  // sorted; input points known to lie on the plane

  double extent = 0.0;  // largest side of the input's bounding box: positions are judged against it

  explicit Impl(const std::vector<glm::dvec3>& pts) : points(pts) {
    if (pts.empty()) return;
    glm::dvec3 lo = pts[0], hi = pts[0];
    for (const auto& p : pts) lo = glm::min(lo, p), hi = glm::max(hi, p);
    extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  }
  Impl(const Impl& other, const std::vector<glm::dvec3>& pts)
      : points(pts),
        plane_points(other.plane_points),
        interval_planes(other.interval_planes),
        extra_points(other.extra_points),
        extent(other.extent) {}

  // Planes and points in an exact number type: Rational where a division is needed (coordinates),
  // CGAL::Mpzf where none is (side tests, coordinate comparisons), which takes no gcds.
  template <class NT>
  Plane<NT> exact_plane(uint32_t id) const {
    const auto& t = plane_points[id];
    return make_plane<NT>(points[t[0]], points[t[1]], points[t[2]]);
  }
  template <class NT>
  auto exact_plane_of() const {
    return [this](uint32_t id) { return exact_plane<NT>(id); };
  }
  template <class NT>
  auto exact_point_of() const {
    return [this](uint32_t id) { return to_vec<NT>(points[id]); };
  }
  auto interval_plane_of() const {
    return [this](uint32_t id) -> const Plane<Interval>& { return interval_planes[id]; };
  }
  auto interval_point_of() const {
    return [this](uint32_t id) { return to_vec<Interval>(points[id]); };
  }
  Vec<Rational> rational_coordinates(const VertexDef& v) const {
    return coordinates<Rational>(v, exact_plane_of<Rational>(), exact_point_of<Rational>());
  }
};

Kernel::Kernel(const std::vector<glm::dvec3>& points) : impl_(std::make_unique<Impl>(points)) {}
Kernel::Kernel(const Kernel& other, const std::vector<glm::dvec3>& points)
    : impl_(std::make_unique<Impl>(*other.impl_, points)), stats_(other.stats_) {}
Kernel::~Kernel() = default;

uint32_t Kernel::add_plane(uint32_t a, uint32_t b, uint32_t c) {
  impl_->plane_points.push_back({a, b, c});
  impl_->extra_points.emplace_back();
  CGAL::Protect_FPU_rounding<true> rounding;
  impl_->interval_planes.push_back(
      make_plane<Interval>(impl_->points[a], impl_->points[b], impl_->points[c]));
  return static_cast<uint32_t>(impl_->plane_points.size() - 1);
}

std::size_t Kernel::plane_count() const {
  return impl_->plane_points.size();
}

const std::array<uint32_t, 3>& Kernel::plane_points(uint32_t plane) const {
  return impl_->plane_points[plane];
}

int Kernel::side_of_point(uint32_t plane, uint32_t point, KernelStats& stats) const {
  const auto& t = impl_->plane_points[plane];
  if (point == t[0] || point == t[1] || point == t[2]) return 0;
  const auto& extra = impl_->extra_points[plane];
  if (!extra.empty() && std::binary_search(extra.begin(), extra.end(), point)) return 0;
  ++stats.side_tests;
  // value_at is orient3d of the plane's three points and the point, all four input doubles: Shewchuk's
  // filter (plain double arithmetic with a proven error bound, no change of rounding mode) decides it
  // almost always, and his expansions exactly otherwise.
  const auto& pts = impl_->points;
  return detail::orient3d_sign(&pts[t[0]][0], &pts[t[1]][0], &pts[t[2]][0], &pts[point][0]);
}

// The side of a constructed vertex (no input point): interval arithmetic, then exactly. P is the
// plane in intervals, exact() makes it exactly. The sign needs no division (signed_value keeps the
// denominator apart), so the exact numbers are CGAL's Mpzf, sums and products of the input doubles
// without the gcds of rationals.
namespace {
template <class KernelImpl, class ExactPlane>
int constructed_side(const KernelImpl& impl, const Plane<Interval>& P, ExactPlane exact, const VertexDef& v,
                     KernelStats& stats) {
  ++stats.side_tests;
  int s;
  {
    CGAL::Protect_FPU_rounding<true> rounding;
    Interval den;
    Interval num = signed_value(P, v, impl.interval_plane_of(), impl.interval_point_of(), &den);
    int sn = certain_sign(num), sd = certain_sign(den);
    s = (sn == 2 || sd == 2) ? 2 : sn * sd;
  }
  if (s != 2) return s;
  ++stats.exact_fallbacks;
  CGAL::Mpzf den;
  const CGAL::Mpzf num = signed_value(exact(), v, impl.template exact_plane_of<CGAL::Mpzf>(),
                                      impl.template exact_point_of<CGAL::Mpzf>(), &den);
  return CGAL::sign(num) * CGAL::sign(den);
}
}  // namespace

int Kernel::side(uint32_t plane, const VertexDef& v, KernelStats& stats) const {
  switch (v.kind) {
    case VertexKind::Input:
      return side_of_point(plane, v.a, stats);
    case VertexKind::EdgePlane: {
      if (v.c == plane) return 0;
      // The edge ends' signs (side_from_edge_ends) also settle the common degenerate case of a
      // neighbour's plane through the whole edge without any rational arithmetic.
      const int s = side_from_edge_ends(side_of_point(plane, v.a, stats), side_of_point(plane, v.b, stats));
      if (s != 2) return s;
      break;
    }
    case VertexKind::ThreePlane:
      if (v.a == plane || v.b == plane || v.c == plane) return 0;
      break;
  }
  return side_of_constructed(plane, v, stats);
}

int Kernel::side_of_constructed(uint32_t plane, const VertexDef& v, KernelStats& stats) const {
  return constructed_side(
      *impl_, impl_->interval_planes[plane], [&] { return impl_->exact_plane<CGAL::Mpzf>(plane); }, v, stats);
}

Kernel::Probe Kernel::probe(uint32_t a, uint32_t b, uint32_t c) const {
  Probe p;
  p.points = {a, b, c};
  p.sorted = p.points;
  std::sort(p.sorted.begin(), p.sorted.end());
  CGAL::Protect_FPU_rounding<true> rounding;
  const Plane<Interval> P = make_plane<Interval>(impl_->points[a], impl_->points[b], impl_->points[c]);
  const Interval* parts[7] = {&P.n.x, &P.n.y, &P.n.z, &P.a.x, &P.a.y, &P.a.z, &P.d};
  for (int k = 0; k < 7; ++k) p.interval[2 * k] = parts[k]->inf(), p.interval[2 * k + 1] = parts[k]->sup();
  return p;
}

int Kernel::side(const Probe& plane, const VertexDef& v, KernelStats& stats) const {
  const auto& pts = impl_->points;
  const auto& t = plane.points;
  auto point_side = [&](uint32_t q) {
    if (q == t[0] || q == t[1] || q == t[2]) return 0;
    ++stats.side_tests;
    return detail::orient3d_sign(&pts[t[0]][0], &pts[t[1]][0], &pts[t[2]][0], &pts[q][0]);
  };
  switch (v.kind) {
    case VertexKind::Input:
      return point_side(v.a);
    case VertexKind::EdgePlane: {
      const int s = side_from_edge_ends(point_side(v.a), point_side(v.b));
      if (s != 2) return s;
      break;
    }
    case VertexKind::ThreePlane:
      break;
  }
  // A vertex made by a registered plane through the probe's three points (a point plane that cut an
  // ancestor, drawn again) lies on it: known without arithmetic (the intervals cannot decide a zero,
  // the rationals would).
  auto through_same = [&](uint32_t q) {
    std::array<uint32_t, 3> s = impl_->plane_points[q];
    std::sort(s.begin(), s.end());
    return s == plane.sorted;
  };
  if (v.kind == VertexKind::EdgePlane ? through_same(v.c)
                                      : through_same(v.a) || through_same(v.b) || through_same(v.c))
    return 0;
  return side_of_constructed(plane, v, stats);
}

int Kernel::side_of_constructed(const Probe& plane, const VertexDef& v, KernelStats& stats) const {
  const auto& pts = impl_->points;
  const auto& t = plane.points;
  auto in = [&](int k) { return Interval(plane.interval[2 * k], plane.interval[2 * k + 1]); };
  const Plane<Interval> P{{in(0), in(1), in(2)}, {in(3), in(4), in(5)}, in(6)};
  return constructed_side(
      *impl_, P, [&] { return make_plane<CGAL::Mpzf>(pts[t[0]], pts[t[1]], pts[t[2]]); }, v, stats);
}

void Kernel::add_point_on_plane(uint32_t plane, uint32_t point) {
  const auto& t = impl_->plane_points[plane];
  if (point == t[0] || point == t[1] || point == t[2]) return;
  auto& extra = impl_->extra_points[plane];
  auto it = std::lower_bound(extra.begin(), extra.end(), point);
  if (it == extra.end() || *it != point) extra.insert(it, point);
}

void Kernel::add_points_on_plane(uint32_t plane, const std::vector<uint32_t>& points) {
  const auto& t = impl_->plane_points[plane];
  auto& extra = impl_->extra_points[plane];
  for (uint32_t p : points)
    if (p != t[0] && p != t[1] && p != t[2]) extra.push_back(p);
  std::sort(extra.begin(), extra.end());
  extra.erase(std::unique(extra.begin(), extra.end()), extra.end());
}

bool Kernel::same_plane(uint32_t p, uint32_t q) {
  if (p == q) return true;
  for (uint32_t point : impl_->plane_points[q])
    if (side_of_point(p, point) != 0) return false;
  return true;
}

int Kernel::compare_coordinate(int axis, const VertexDef& u, const VertexDef& v) {
  if (u == v) return 0;
  {
    CGAL::Protect_FPU_rounding<true> rounding;
    Vec<Interval> cu = coordinates<Interval>(u, impl_->interval_plane_of(), impl_->interval_point_of());
    Vec<Interval> cv = coordinates<Interval>(v, impl_->interval_plane_of(), impl_->interval_point_of());
    const Interval& a = axis == 0 ? cu.x : axis == 1 ? cu.y : cu.z;
    const Interval& b = axis == 0 ? cv.x : axis == 1 ? cv.y : cv.z;
    if (a.sup() < b.inf()) return -1;
    if (a.inf() > b.sup()) return 1;
  }
  ++stats_.exact_fallbacks;
  // a / da against b / db, exactly and without division: the sign of a db - b da, times those of the
  // denominators.
  CGAL::Mpzf a, da, b, db;
  coordinate_fraction(axis, u, impl_->exact_plane_of<CGAL::Mpzf>(), impl_->exact_point_of<CGAL::Mpzf>(), &a,
                      &da);
  coordinate_fraction(axis, v, impl_->exact_plane_of<CGAL::Mpzf>(), impl_->exact_point_of<CGAL::Mpzf>(), &b,
                      &db);
  return CGAL::sign(a * db - b * da) * CGAL::sign(da) * CGAL::sign(db);
}

glm::dvec3 Kernel::position(const VertexDef& v, double* error) {
  if (error) *error = 0.0;
  if (v.kind == VertexKind::Input) return impl_->points[v.a];
  Vec<Interval> c;
  {
    CGAL::Protect_FPU_rounding<true> rounding;
    c = coordinates<Interval>(v, impl_->interval_plane_of(), impl_->interval_point_of());
  }
  // Accept the interval midpoint when the interval is narrow against the scene's extent (2^-40 of it,
  // far below the float offsets the file keeps, even for scenes far from the origin); otherwise round
  // the exact value. Either way the result depends on the definition only.
  const double scale = std::max(impl_->extent, 1e-300);
  auto tight = [scale](const Interval& x) {
    return std::isfinite(x.inf()) && std::isfinite(x.sup()) &&
           x.sup() - x.inf() <= std::ldexp(1.0, -40) * scale;
  };
  glm::dvec3 p;
  if (tight(c.x) && tight(c.y) && tight(c.z)) {
    p = {0.5 * (c.x.inf() + c.x.sup()), 0.5 * (c.y.inf() + c.y.sup()), 0.5 * (c.z.inf() + c.z.sup())};
    // The exact coordinate is in [inf, sup], the midpoint too: their distance is at most the larger
    // rounded difference, which rounds down by at most a factor 1 - u.
    if (error) {
      const Interval* axes[3] = {&c.x, &c.y, &c.z};
      for (int k = 0; k < 3; ++k) *error = std::max({*error, axes[k]->sup() - p[k], p[k] - axes[k]->inf()});
      *error *= 1.0 + 0x1p-50;
    }
    return p;
  }
  ++stats_.exact_fallbacks;
  Vec<Rational> r = impl_->rational_coordinates(v);
  p = {CGAL::to_double(r.x), CGAL::to_double(r.y), CGAL::to_double(r.z)};
  // A rational rounds to a neighbouring double: within an ulp, 2^-52 of the coordinate (2^-1074 for
  // a subnormal one).
  if (error) *error = std::ldexp(std::max({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)}), -51) + 0x1p-1070;
  return p;
}

// position() keeps an interval midpoint only when the interval is at most 2^-40 * extent wide (half of
// that away from the exact value), else rounds the exact value (half an ulp of a coordinate). The
// bound is doubled for the roundings of this expression.
double Kernel::position_error() const {
  double largest = 0.0;
  for (const glm::dvec3& p : impl_->points)
    largest = std::max({largest, std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)});
  return std::ldexp(impl_->extent, -40) + std::ldexp(largest, -51);
}

std::array<double, 4> Kernel::plane_equation(uint32_t plane) const {
  // The normal (b - a) x (c - a) rounded to double: the interval's midpoint when the interval is within
  // 2^-50 of its magnitude (or exactly zero), else the exact value rounded. Either is far inside the
  // 2^-46 the runtime's validation allows (normal_fits_points).
  double n[3];
  bool tight = true;
  {
    const Plane<Interval>& I = impl_->interval_planes[plane];
    const Interval* c[3] = {&I.n.x, &I.n.y, &I.n.z};
    for (int k = 0; k < 3; ++k) {
      const double lo = c[k]->inf(), hi = c[k]->sup();
      n[k] = 0.5 * lo + 0.5 * hi;
      const bool zero = lo == 0 && hi == 0;
      tight &= zero || ((lo > 0 || hi < 0) && hi - lo <= std::ldexp(std::fabs(n[k]), -50));
    }
  }
  if (!tight) {  // exact in CGAL's Mpzf (products and differences of doubles, no division), then rounded
    const auto& t = impl_->plane_points[plane];
    const Vec<CGAL::Mpzf> a = to_vec<CGAL::Mpzf>(impl_->points[t[0]]);
    const Vec<CGAL::Mpzf> N = cross(sub(to_vec<CGAL::Mpzf>(impl_->points[t[1]]), a),
                                    sub(to_vec<CGAL::Mpzf>(impl_->points[t[2]]), a));
    n[0] = N.x.to_double(), n[1] = N.y.to_double(), n[2] = N.z.to_double();
  }
  // Normalise in long double so tiny (1e-6 scale) and huge (1e6) inputs keep full precision.
  long double len = std::sqrt((long double)n[0] * n[0] + (long double)n[1] * n[1] + (long double)n[2] * n[2]);
  const glm::dvec3& a = impl_->points[impl_->plane_points[plane][0]];
  std::array<double, 4> out;
  for (int k = 0; k < 3; ++k) out[k] = static_cast<double>(n[k] / len);
  out[3] = -(out[0] * a.x + out[1] * a.y + out[2] * a.z);
  return out;
}

bool Kernel::ball_on_side(uint32_t plane, const glm::dvec3& center, double radius, int side) const {
  CGAL::Protect_FPU_rounding<true> rounding;
  const Plane<Interval>& P = impl_->interval_planes[plane];
  const Interval value = value_at(P, to_vec<Interval>(center));
  const Interval norm2 = CGAL::square(P.n.x) + CGAL::square(P.n.y) + CGAL::square(P.n.z);
  const Interval reach = CGAL::sqrt(norm2) * Interval(radius);
  return side < 0 ? (value + reach).sup() < 0 : (value - reach).inf() > 0;
}

// Each difference, square and sum of the double evaluation is one rounding of a non-negative result, so
// the exact sum of squares is at most s / (1 - u)^5 plus the underflow of the three squares (each below
// 2^-1074): s (1 + 6u) + 2^-1072 with u = 2^-53. The factors 1 + 2^-40 and the added 2^-1000 cover
// that and the roundings of this bound itself (its product, sum and square root).
double distance_bound(double computed_squared_distance) {
  const double s = computed_squared_distance * (1.0 + 0x1p-40) + 0x1p-1000;
  return std::sqrt(s) * (1.0 + 0x1p-40);
}

ExactPoints Kernel::exact_points(const std::vector<VertexDef>& defs, const std::vector<glm::dvec3>& extra,
                                 std::vector<std::vector<uint32_t>> planes_hint) {
  // Lazy exact constructions (CGAL Epeck) from the input: each point is one construction deep, and its
  // exact value is only computed if a predicate of the checker cannot decide on intervals.
  using EK = ExactKernel;
  auto impl = std::make_shared<ExactPoints::Impl>();
  impl->exact.reserve(defs.size() + extra.size());
  impl->approx.reserve(defs.size() + extra.size());
  std::vector<std::unique_ptr<EK::Plane_3>> planes(impl_->plane_points.size());
  auto point = [&](uint32_t id) {
    const glm::dvec3& p = impl_->points[id];
    return EK::Point_3(p.x, p.y, p.z);
  };
  auto plane = [&](uint32_t id) -> const EK::Plane_3& {
    if (!planes[id]) {
      const auto& t = impl_->plane_points[id];
      planes[id] = std::make_unique<EK::Plane_3>(point(t[0]), point(t[1]), point(t[2]));
    }
    return *planes[id];
  };
  for (const VertexDef& v : defs) {
    switch (v.kind) {
      case VertexKind::Input:
        impl->exact.push_back(point(v.a));
        break;
      case VertexKind::EdgePlane: {
        auto x = CGAL::intersection(plane(v.c), EK::Line_3(point(v.a), point(v.b)));
        const EK::Point_3* p = x ? boost::get<EK::Point_3>(&*x) : nullptr;
        if (!p) throw std::logic_error("exact_points: edge parallel to its cutting plane");
        impl->exact.push_back(*p);
        break;
      }
      case VertexKind::ThreePlane: {
        auto x = CGAL::intersection(plane(v.a), plane(v.b), plane(v.c));
        const EK::Point_3* p = x ? boost::get<EK::Point_3>(&*x) : nullptr;
        if (!p) throw std::logic_error("exact_points: three planes without a common point");
        impl->exact.push_back(*p);
        break;
      }
    }
    impl->approx.push_back(position(v));
  }
  for (const glm::dvec3& p : extra) {
    impl->exact.emplace_back(p.x, p.y, p.z);
    impl->approx.push_back(p);
  }
  if (!planes_hint.empty()) {
    planes_hint.resize(impl->exact.size());
    impl->planes = std::move(planes_hint);
  }
  return ExactPoints(std::move(impl));
}

}  // namespace lucent::exact

namespace lucent {

std::size_t count_zero_area(const ExactPoints& points, const std::vector<Triangle>& triangles) {
  const auto& p = points.impl().exact;
  std::size_t n = 0;
  for (const Triangle& t : triangles) n += CGAL::collinear(p.at(t[0]), p.at(t[1]), p.at(t[2]));
  return n;
}

}  // namespace lucent
