// Tests of the exact order checker (builder/src/order_check.cpp): hand-made cases whose answer is known,
// metamorphic relations, a cross-check against an independent ray-sampling checker, and a timing line.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "lucent/build.hpp"

namespace lucent {
namespace {

using PairList = std::vector<std::pair<uint32_t, uint32_t>>;

struct Soup {
  std::vector<glm::dvec3> points;
  std::vector<Triangle> triangles;
};

OrderCheckStats check(const Soup& soup, const std::vector<Triangle>& order, const glm::dvec3& eye,
                      PairList* pairs = nullptr) {
  return count_order_violations(ExactPoints::from_doubles(soup.points), order, eye, pairs);
}

std::size_t violations(const Soup& soup, const std::vector<Triangle>& order, const glm::dvec3& eye) {
  return check(soup, order, eye).violations;
}

std::vector<Triangle> reordered(const std::vector<Triangle>& tris, const std::vector<uint32_t>& perm) {
  std::vector<Triangle> out;
  for (uint32_t p : perm) out.push_back(tris[p]);
  return out;
}

std::vector<Triangle> reversed(std::vector<Triangle> tris) {
  std::reverse(tris.begin(), tris.end());
  return tris;
}

// Independent reference: casts rays from the eye through random interior points of random triangles,
// intersects every triangle in double (Moller-Trumbore) and records pairs met in the wrong order. Rays
// that come near an edge, graze a plane or have nearly tied hits are skipped, so every pair it reports is
// a true violation with room around it (an open set of rays, so positive solid angle).
std::set<std::pair<uint32_t, uint32_t>> sample_violations(const std::vector<glm::dvec3>& pts,
                                                          const std::vector<Triangle>& order,
                                                          const glm::dvec3& eye, int rays, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<std::size_t> pick(0, order.size() - 1);
  constexpr double kTol = 1e-7;
  std::set<std::pair<uint32_t, uint32_t>> found;
  std::vector<std::pair<double, uint32_t>> hits;
  for (int r = 0; r < rays; ++r) {
    const Triangle& through = order[pick(rng)];
    const double s = std::sqrt(unit(rng)), t = unit(rng);
    const glm::dvec3 target =
        (1.0 - s) * pts[through[0]] + s * (1.0 - t) * pts[through[1]] + s * t * pts[through[2]];
    const glm::dvec3 dir = target - eye;
    hits.clear();
    bool usable = glm::length(dir) > 1e-9;
    for (uint32_t k = 0; k < order.size() && usable; ++k) {
      const glm::dvec3 v0 = pts[order[k][0]];
      const glm::dvec3 e1 = pts[order[k][1]] - v0, e2 = pts[order[k][2]] - v0;
      const glm::dvec3 p = glm::cross(dir, e2);
      const double det = glm::dot(e1, p);
      const double scale = glm::length(glm::cross(e1, e2)) * glm::length(dir);
      if (std::abs(det) <= 1e-6 * scale) {  // grazing: cannot tell hit from miss safely
        if (scale > 0.0) usable = false;    // (a degenerate triangle is never hit)
        continue;
      }
      const glm::dvec3 sv = eye - v0;
      const double u = glm::dot(sv, p) / det;
      const glm::dvec3 q = glm::cross(sv, e1);
      const double v = glm::dot(dir, q) / det;
      const double w = 1.0 - u - v;
      const double dist = glm::dot(e2, q) / det;
      const double lo = std::min({u, v, w});
      if (lo < -kTol) continue;  // clear miss
      if (lo <= kTol || dist <= kTol)
        usable = false;  // near an edge, or at the eye
      else
        hits.emplace_back(dist, k);
    }
    if (!usable) continue;
    std::sort(hits.begin(), hits.end());
    for (std::size_t h = 1; h < hits.size(); ++h)
      if (hits[h].first - hits[h - 1].first <= 1e-7 * hits[h].first) usable = false;
    if (!usable) continue;
    for (std::size_t f = 0; f < hits.size(); ++f)
      for (std::size_t b = f + 1; b < hits.size(); ++b)
        if (hits[f].second < hits[b].second) found.emplace(hits[f].second, hits[b].second);
  }
  return found;
}

// Second independent reference, for eyes that see everything in front of them: project A and the part of
// B beyond A's plane onto a plane facing the eye and clip the two polygons in long double. Returns the
// overlap area, or -1 when the projection is not valid (a point near or behind the eye plane).
long double projected_overlap(const std::vector<glm::dvec3>& pts, const Triangle& A, const Triangle& B,
                              const glm::dvec3& eye, const glm::dvec3& view) {
  using L = long double;
  using P2 = std::array<L, 2>;
  auto sub = [](const std::array<L, 3>& p, const std::array<L, 3>& q) {
    return std::array<L, 3>{p[0] - q[0], p[1] - q[1], p[2] - q[2]};
  };
  auto dot = [](const std::array<L, 3>& p, const std::array<L, 3>& q) {
    return p[0] * q[0] + p[1] * q[1] + p[2] * q[2];
  };
  auto cross = [](const std::array<L, 3>& p, const std::array<L, 3>& q) {
    return std::array<L, 3>{p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0]};
  };
  auto ld = [](const glm::dvec3& p) { return std::array<L, 3>{p.x, p.y, p.z}; };
  const auto e = ld(eye), c = ld(glm::normalize(view));
  const auto u0 = cross(
      c, std::abs(view.x) < 0.9 * glm::length(view) ? std::array<L, 3>{1, 0, 0} : std::array<L, 3>{0, 1, 0});
  const auto w = cross(c, u0);
  std::array<L, 3> a[3], b[3];
  for (int k = 0; k < 3; ++k) a[k] = ld(pts[A[k]]), b[k] = ld(pts[B[k]]);
  const auto n = cross(sub(a[1], a[0]), sub(a[2], a[0]));
  const L eye_side = dot(n, sub(e, a[0]));
  std::vector<std::array<L, 3>> beyond;  // B clipped to the far side of plane(A)
  L o[3];
  for (int k = 0; k < 3; ++k) o[k] = dot(n, sub(b[k], a[0])) * (eye_side > 0 ? 1 : -1);
  for (int k = 0; k < 3; ++k) {
    const int k1 = (k + 1) % 3;
    if (o[k] <= 0) beyond.push_back(b[k]);
    if ((o[k] < 0 && o[k1] > 0) || (o[k] > 0 && o[k1] < 0)) {
      const L t = o[k] / (o[k] - o[k1]);
      beyond.push_back({b[k][0] + t * (b[k1][0] - b[k][0]), b[k][1] + t * (b[k1][1] - b[k][1]),
                        b[k][2] + t * (b[k1][2] - b[k][2])});
    }
  }
  bool valid = true;
  auto project = [&](const std::array<L, 3>& p) {
    const auto d = sub(p, e);
    const L z = dot(d, c);
    if (z < 1e-2L) valid = false;
    return P2{dot(d, u0) / z, dot(d, w) / z};
  };
  auto area = [](const std::vector<P2>& poly) {
    L sum = 0;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const P2 &p = poly[i], &q = poly[(i + 1) % poly.size()];
      sum += p[0] * q[1] - p[1] * q[0];
    }
    return sum / 2;
  };
  std::vector<P2> pa, pb;
  for (const auto& p : a) pa.push_back(project(p));
  for (const auto& p : beyond) pb.push_back(project(p));
  if (!valid) return -1;
  if (pb.size() < 3) return 0;
  if (area(pa) < 0) std::reverse(pa.begin(), pa.end());
  for (int k = 0; k < 3 && pb.size() >= 3; ++k) {  // Sutherland-Hodgman: keep pb left of each edge of pa
    const P2 p = pa[k], q = pa[(k + 1) % 3];
    auto left = [&](const P2& r) { return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]); };
    std::vector<P2> kept;
    for (std::size_t i = 0; i < pb.size(); ++i) {
      const P2 r = pb[i], s = pb[(i + 1) % pb.size()];
      const L lr = left(r), ls = left(s);
      if (lr >= 0) kept.push_back(r);
      if ((lr > 0 && ls < 0) || (lr < 0 && ls > 0)) {
        const L t = lr / (lr - ls);
        kept.push_back({r[0] + t * (s[0] - r[0]), r[1] + t * (s[1] - r[1])});
      }
    }
    pb.swap(kept);
  }
  return pb.size() >= 3 ? std::abs(area(pb)) : 0;
}

Soup random_soup(std::size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> box(0.0, 1.0), offset(-0.25, 0.25);
  Soup soup;
  for (std::size_t t = 0; t < n; ++t) {
    const glm::dvec3 c(box(rng), box(rng), box(rng));
    const uint32_t base = uint32_t(soup.points.size());
    for (int k = 0; k < 3; ++k) soup.points.push_back(c + glm::dvec3(offset(rng), offset(rng), offset(rng)));
    soup.triangles.push_back({base, base + 1, base + 2});
  }
  return soup;
}

// A UV sphere: `slices` around, `stacks` from pole to pole, 2 * slices * (stacks - 1) triangles, welded.
Soup uv_sphere(uint32_t slices, uint32_t stacks, const glm::dvec3& centre, double radius) {
  const double pi = 3.14159265358979323846;
  Soup soup;
  soup.points.push_back(centre + glm::dvec3(0, 0, radius));
  for (uint32_t i = 1; i < stacks; ++i) {
    const double theta = pi * i / stacks;
    for (uint32_t j = 0; j < slices; ++j) {
      const double phi = 2.0 * pi * j / slices;
      soup.points.push_back(centre + radius * glm::dvec3(std::sin(theta) * std::cos(phi),
                                                         std::sin(theta) * std::sin(phi), std::cos(theta)));
    }
  }
  soup.points.push_back(centre - glm::dvec3(0, 0, radius));
  const uint32_t south = uint32_t(soup.points.size() - 1);
  auto ring = [&](uint32_t i, uint32_t j) { return 1 + (i - 1) * slices + j % slices; };
  for (uint32_t j = 0; j < slices; ++j) {
    soup.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
    for (uint32_t i = 1; i + 1 < stacks; ++i) {
      soup.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      soup.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
    soup.triangles.push_back({ring(stacks - 1, j), south, ring(stacks - 1, j + 1)});
  }
  return soup;
}

// --- hand-made cases -------------------------------------------------------------------------------

TEST(OrderCheck, ParallelTrianglesOneInFront) {
  Soup soup{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}}, {{0, 1, 2}, {3, 4, 5}}};
  const glm::dvec3 eye(0.2, 0.2, 5.0);
  PairList pairs;
  EXPECT_EQ(violations(soup, soup.triangles, eye), 0u);  // back (z = 0) then front (z = 1)
  EXPECT_EQ(check(soup, reversed(soup.triangles), eye, &pairs).violations, 1u);
  EXPECT_EQ(pairs, (PairList{{0, 1}}));
  // From below the roles swap.
  EXPECT_EQ(violations(soup, soup.triangles, {0.2, 0.2, -5.0}), 1u);
  EXPECT_EQ(violations(soup, reversed(soup.triangles), {0.2, 0.2, -5.0}), 0u);
}

TEST(OrderCheck, NoOverlapInViewMeansNoViolation) {
  Soup soup{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {3, 0, 1}, {4, 0, 1}, {3, 1, 1}}, {{0, 1, 2}, {3, 4, 5}}};
  for (const glm::dvec3 eye :
       {glm::dvec3(0.2, 0.2, 5.0), glm::dvec3(2.0, 0.5, -4.0), glm::dvec3(-6, 3, 0.5)}) {
    EXPECT_EQ(violations(soup, soup.triangles, eye), 0u);
    EXPECT_EQ(violations(soup, reversed(soup.triangles), eye), 0u);
  }
}

// A folded pair sharing the edge (0,0,0)-(1,0,0): A lies in z = 0 (y >= 0), B rises to (0,-1,1).
TEST(OrderCheck, FoldedPairSharingAnEdge) {
  Soup soup{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 1}}, {{0, 1, 2}, {0, 1, 3}}};
  const std::vector<Triangle> a_then_b = soup.triangles, b_then_a = reversed(soup.triangles);
  // From above, from below and from far along +y the two only touch along the shared edge.
  for (const glm::dvec3 eye :
       {glm::dvec3(0.3, 0.2, 5.0), glm::dvec3(0.3, 0.5, -3.0), glm::dvec3(0.3, 3.0, 0.5),
        glm::dvec3(0.5, 0.0, 7.0), glm::dvec3(0.5, -2.0, 2.0)}) {
    EXPECT_EQ(violations(soup, a_then_b, eye), 0u) << eye.x << " " << eye.y << " " << eye.z;
    EXPECT_EQ(violations(soup, b_then_a, eye), 0u) << eye.x << " " << eye.y << " " << eye.z;
  }
  // Low, from -y: rays through B's lower part (z < 0.2) go on down to A, so B occludes A.
  const glm::dvec3 low(0.3, -3.0, 0.2);
  EXPECT_EQ(violations(soup, a_then_b, low), 0u);
  EXPECT_EQ(violations(soup, b_then_a, low), 1u);
  // The same fold flattened (both in z = 0) never overlaps.
  Soup flat{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}}, {{0, 1, 2}, {0, 1, 3}}};
  for (const glm::dvec3 eye :
       {glm::dvec3(0.3, 0.2, 5.0), glm::dvec3(3.0, -3.0, 0.1), glm::dvec3(0.5, 0.0, -1.0)}) {
    EXPECT_EQ(violations(flat, flat.triangles, eye), 0u);
    EXPECT_EQ(violations(flat, reversed(flat.triangles), eye), 0u);
  }
}

TEST(OrderCheck, EyeOnTheGivenPlaneOccludesNothing) {
  // A lies in z = 0 and the eye too; B (plane x = -3) is seen through A's plane; C (x = 0) is in front of B.
  Soup soup{{{0, 0, 0},
             {1, 0, 0},
             {0, 1, 0},
             {-3, -1, -1},
             {-3, 2, -1},
             {-3, 0.5, 1},
             {0, 0, -0.5},
             {0, 1, -0.5},
             {0, 0.5, 0.5}},
            {{0, 1, 2}, {3, 4, 5}, {6, 7, 8}}};
  const glm::dvec3 eye(5.0, 0.3, 0.0);
  const Triangle A = soup.triangles[0], B = soup.triangles[1], C = soup.triangles[2];
  EXPECT_EQ(check(soup, {A, B}, eye).violations, 0u);
  EXPECT_EQ(check(soup, {B, A}, eye).violations, 0u);
  EXPECT_EQ(check(soup, {A, B}, eye).pairs_tested, 0u);  // edge-on triangles take part in no pair
  PairList pairs;
  EXPECT_EQ(check(soup, {A, C, B}, eye, &pairs).violations, 1u);
  EXPECT_EQ(pairs, (PairList{{1, 2}}));
  EXPECT_EQ(violations(soup, {B, A, C}, eye), 0u);
}

TEST(OrderCheck, DegenerateTrianglesOccludeNothing) {
  Soup soup{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}, {2, 2, 1}}, {{0, 1, 2}, {3, 4, 5}}};
  const glm::dvec3 eye(0.2, 0.2, 5.0);
  EXPECT_EQ(violations(soup, {{3, 4, 5}, {0, 1, 2}}, eye), 0u);  // collinear
  EXPECT_EQ(violations(soup, {{3, 3, 4}, {0, 1, 2}}, eye), 0u);  // repeated index
}

// Coplanar overlapping triangles are at the same depth: neither is behind the other. The same triangle
// drawn twice is the extreme case.
TEST(OrderCheck, CoplanarOverlapIsNoViolation) {
  Soup soup{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.2, 0.2, 0}, {1.2, 0.2, 0}, {0.2, 1.2, 0}},
            {{0, 1, 2}, {3, 4, 5}}};
  const glm::dvec3 eye(0.3, 0.2, 5.0);
  EXPECT_EQ(violations(soup, soup.triangles, eye), 0u);
  EXPECT_EQ(violations(soup, reversed(soup.triangles), eye), 0u);
  EXPECT_EQ(violations(soup, {{0, 1, 2}, {0, 1, 2}}, eye), 0u);
}

TEST(OrderCheck, CrossingTrianglesViolateInEitherOrder) {
  // A in z = 0, B upright in y = 0.2, passing through A: each hides part of the other from an oblique eye.
  Soup soup{{{-1, -1, 0}, {2, -1, 0}, {-1, 2, 0}, {0, 0.2, -1}, {1, 0.2, -1}, {0.5, 0.2, 1}},
            {{0, 1, 2}, {3, 4, 5}}};
  const glm::dvec3 eye(0.3, -3.0, 2.0);
  EXPECT_EQ(violations(soup, soup.triangles, eye), 1u);
  EXPECT_EQ(violations(soup, reversed(soup.triangles), eye), 1u);
  const auto sampled = sample_violations(soup.points, soup.triangles, eye, 20000, 7);
  EXPECT_EQ(sampled.size(), 1u);
  const auto sampled_reversed = sample_violations(soup.points, reversed(soup.triangles), eye, 20000, 7);
  EXPECT_EQ(sampled_reversed.size(), 1u);
}

// Three sticks along the sides of a triangle, each rising from 0 to 1 along its length, so that at each
// corner the higher stick covers the lower one: 0 over 1, 1 over 2, 2 over 0 (seen from above).
Soup cyclic_sticks() {
  const glm::dvec2 corner[3] = {{0.0, 1.0}, {-0.8660254037844386, -0.5}, {0.8660254037844386, -0.5}};
  struct Stick {
    glm::dvec2 from, to;
    double z_from, z_to;
  };
  const Stick sticks[3] = {{corner[2], corner[0], 0.0, 1.0},   // 0: high at X01 = corner 0
                           {corner[1], corner[0], 1.0, 0.0},   // 1: low at X01, high at X12 = corner 1
                           {corner[2], corner[1], 1.0, 0.0}};  // 2: low at X12, high at X20 = corner 2
  Soup soup;
  for (const Stick& s : sticks) {
    const glm::dvec2 d = glm::normalize(s.to - s.from);
    const glm::dvec2 perp(-d.y, d.x);
    const double len = glm::length(s.to - s.from), w = 0.15;
    auto at = [&](double along, double side) {  // `along` in [-0.5, len + 0.5]: the stick overshoots
      const glm::dvec2 p = s.from + along * d + side * perp;
      return glm::dvec3(p, s.z_from + (s.z_to - s.z_from) * along / len);
    };
    const uint32_t base = uint32_t(soup.points.size());
    soup.points.push_back(at(-0.5, -w));
    soup.points.push_back(at(-0.5, w));
    soup.points.push_back(at(len + 0.5, 0.0));
    soup.triangles.push_back({base, base + 1, base + 2});
  }
  return soup;
}

TEST(OrderCheck, CyclicOverlapHasNoValidOrder) {
  const Soup soup = cyclic_sticks();
  const glm::dvec3 eye(0.0, 0.0, 20.0);
  std::vector<uint32_t> perm = {0, 1, 2};
  int orders = 0;
  do {
    const std::vector<Triangle> order = reordered(soup.triangles, perm);
    const std::size_t v = violations(soup, order, eye);
    EXPECT_GE(v, 1u) << perm[0] << perm[1] << perm[2];
    EXPECT_LE(v, 2u);
    const auto sampled = sample_violations(soup.points, order, eye, 20000, 3);
    EXPECT_EQ(sampled.size(), v);
    ++orders;
  } while (std::next_permutation(perm.begin(), perm.end()));
  EXPECT_EQ(orders, 6);
  PairList pairs;
  check(soup, soup.triangles, eye, &pairs);
  EXPECT_EQ(pairs, (PairList{{0, 1}, {1, 2}}));  // 0 over 1 and 1 over 2; 2 over 0 is drawn right
}

// Far eye, computed by hand: A (z = 0) lies in x <= 0 and B (z = 1) in x >= 0, both with an edge on x = 0.
// From e = (ex, 0, 1e6), B's edge projects onto z = 0 at x = ex * (1 - 1e6 / (1e6 - 1)) = -ex / (1e6 - 1):
// for ex > 0 it crosses into A by about 1e-9 (B occludes a sliver of A), for ex = 0 the two touch, and for
// ex < 0 a gap opens.
TEST(OrderCheck, FarEyeHandComputedSliver) {
  Soup soup{{{0, -1, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 1}, {0, 1, 1}, {1, 0, 1}}, {{0, 1, 2}, {3, 4, 5}}};
  const std::vector<Triangle> a_then_b = soup.triangles, b_then_a = reversed(soup.triangles);
  EXPECT_EQ(violations(soup, a_then_b, {0.0, 0.0, 1e6}), 0u);
  EXPECT_EQ(violations(soup, b_then_a, {0.0, 0.0, 1e6}), 0u);
  EXPECT_EQ(violations(soup, a_then_b, {1e-3, 0.0, 1e6}), 0u);
  EXPECT_EQ(violations(soup, b_then_a, {1e-3, 0.0, 1e6}), 1u);
  EXPECT_EQ(violations(soup, a_then_b, {-1e-3, 0.0, 1e6}), 0u);
  EXPECT_EQ(violations(soup, b_then_a, {-1e-3, 0.0, 1e6}), 0u);
  // The smallest step off the plane x = 0 is still decided.
  EXPECT_EQ(violations(soup, b_then_a, {std::nextafter(0.0, 1.0), 0.0, 1e6}), 1u);
}

TEST(OrderCheck, RejectsBadInput) {
  const ExactPoints points = ExactPoints::from_doubles({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  EXPECT_THROW(count_order_violations(points, {{0, 1, 3}}, {0, 0, 1}), std::invalid_argument);
  EXPECT_THROW(count_order_violations(points, {{0, 1, 2}}, {0, 0, NAN}), std::invalid_argument);
  EXPECT_THROW(ExactPoints::from_doubles({{0, 0, INFINITY}}), std::invalid_argument);
  EXPECT_EQ(ExactPoints().size(), 0u);
  EXPECT_EQ(count_order_violations(ExactPoints(), {}, {0, 0, 0}).pairs_tested, 0u);
  EXPECT_EQ(points.approx(1), glm::dvec3(1, 0, 0));
}

// --- metamorphic relations and the cross-check against ray sampling ----------------------------------

const glm::dvec3 kSoupEyes[] = {
    {0.5, 0.5, 3.0}, {-2.0, 0.3, 0.7}, {2.5, 2.5, -1.5}, {0.5, 0.45, 0.55}, {0.3, 0.6, 2e5}};

TEST(OrderCheck, MetamorphicRelationsOnRandomSoups) {
  for (uint32_t seed = 1; seed <= 4; ++seed) {
    const Soup soup = random_soup(30 + 10 * seed, seed);
    std::mt19937 rng(100 + seed);
    for (const glm::dvec3& eye : kSoupEyes) {
      std::vector<uint32_t> perm(soup.triangles.size());
      std::iota(perm.begin(), perm.end(), 0u);
      // count(order) + count(reversed order) = one-way pairs + 2 * mutual pairs: the same for all orders.
      std::size_t total = 0;
      for (int round = 0; round < 3; ++round) {
        std::shuffle(perm.begin(), perm.end(), rng);
        const std::vector<Triangle> order = reordered(soup.triangles, perm);
        const std::size_t sum = violations(soup, order, eye) + violations(soup, reversed(order), eye);
        if (round == 0) total = sum;
        EXPECT_EQ(sum, total) << "seed " << seed;
      }
      // Scaling by 2 and renumbering the vertices are exact and change nothing.
      const std::vector<Triangle> order = reordered(soup.triangles, perm);
      Soup scaled = soup;
      for (glm::dvec3& p : scaled.points) p *= 2.0;
      Soup renumbered = soup;
      std::reverse(renumbered.points.begin(), renumbered.points.end());
      std::vector<Triangle> renumbered_order = order;
      const uint32_t last = uint32_t(soup.points.size() - 1);
      for (Triangle& t : renumbered_order)
        for (uint32_t& v : t) v = last - v;
      const std::size_t v = violations(soup, order, eye);
      EXPECT_EQ(violations(scaled, order, 2.0 * eye), v);
      EXPECT_EQ(violations(renumbered, renumbered_order, eye), v);
    }
  }
}

TEST(OrderCheck, AgreesWithRaySampling) {
  std::size_t exact_total = 0, sampled_total = 0;
  for (uint32_t seed = 1; seed <= 4; ++seed) {
    const Soup soup = random_soup(30 + 10 * seed, seed);
    std::mt19937 rng(seed);
    for (const glm::dvec3& eye : kSoupEyes) {
      std::vector<uint32_t> perm(soup.triangles.size());
      std::iota(perm.begin(), perm.end(), 0u);
      for (int round = 0; round < 2; ++round) {
        std::shuffle(perm.begin(), perm.end(), rng);
        const std::vector<Triangle> order = reordered(soup.triangles, perm);
        PairList exact_pairs;
        const OrderCheckStats stats = check(soup, order, eye, &exact_pairs);
        EXPECT_GT(stats.violations, 0u);
        EXPECT_EQ(exact_pairs.size(), stats.violations);
        const std::set<std::pair<uint32_t, uint32_t>> exact(exact_pairs.begin(), exact_pairs.end());
        const auto sampled = sample_violations(soup.points, order, eye, 20000, seed * 31 + round);
        for (const auto& p : sampled)
          EXPECT_TRUE(exact.count(p)) << "sampled pair (" << p.first << ", " << p.second
                                      << ") missed by the exact checker, seed " << seed;
        exact_total += exact.size();
        sampled_total += sampled.size();
      }
    }
  }
  const double share = double(sampled_total) / double(exact_total);
  std::printf("ray sampling found %zu of %zu exact violation pairs (%.1f%%)\n", sampled_total, exact_total,
              100.0 * share);
  EXPECT_GT(share, 0.6);
}

// Every ordered pair (A occludes B?) of random soups, against the projected-overlap reference. Exact
// positives must have positive area (slivers down to 1e-11 occur); exact negatives must have none.
TEST(OrderCheck, AgreesWithProjectedOverlap) {
  std::size_t checked = 0;
  for (uint32_t seed = 1; seed <= 4; ++seed) {
    const Soup soup = random_soup(30 + 10 * seed, seed);
    const uint32_t n = uint32_t(soup.triangles.size());
    for (const glm::dvec3& eye : kSoupEyes) {
      // Checking an order and its reverse gives every ordered occlusion pair, as triangle indices.
      PairList forward, backward;
      check(soup, soup.triangles, eye, &forward);
      check(soup, reversed(soup.triangles), eye, &backward);
      std::set<std::pair<uint32_t, uint32_t>> occludes(forward.begin(), forward.end());
      for (const auto& p : backward) occludes.emplace(n - 1 - p.first, n - 1 - p.second);
      for (uint32_t a = 0; a < n; ++a)
        for (uint32_t b = 0; b < n; ++b) {
          if (a == b) continue;
          const long double area = projected_overlap(soup.points, soup.triangles[a], soup.triangles[b], eye,
                                                     glm::dvec3(0.5) - eye);
          if (area < 0) continue;
          ++checked;
          if (occludes.count({a, b}))
            EXPECT_GT(area, 0.0L) << a << " over " << b << ", seed " << seed;
          else
            EXPECT_LT(area, 1e-14L) << a << " over " << b << ", seed " << seed;
        }
    }
  }
  EXPECT_GT(checked, 20000u);
}

// --- a mesh-like input, and its speed -----------------------------------------------------------------

TEST(OrderCheck, ConvexMeshBackFacesFirstIsValid) {
  const Soup sphere = uv_sphere(40, 26, {0.1, -0.2, 0.3}, 1.0);  // 2000 triangles
  ASSERT_EQ(sphere.triangles.size(), 2000u);
  const glm::dvec3 eye(2.1, 1.4, 2.6);
  // Back faces (eye on the centre's side of their plane) first, then front faces: right for any convex mesh.
  std::vector<Triangle> back, front;
  for (const Triangle& t : sphere.triangles) {
    const glm::dvec3 a = sphere.points[t[0]], b = sphere.points[t[1]], c = sphere.points[t[2]];
    const glm::dvec3 n = glm::cross(b - a, c - a);
    const bool is_front = glm::dot(n, eye - a) * glm::dot(n, glm::dvec3(0.1, -0.2, 0.3) - a) < 0.0;
    (is_front ? front : back).push_back(t);
  }
  std::vector<Triangle> order = back;
  order.insert(order.end(), front.begin(), front.end());
  const ExactPoints points = ExactPoints::from_doubles(sphere.points);

  const auto start = std::chrono::steady_clock::now();
  const OrderCheckStats good = count_order_violations(points, order, eye);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("order_check: %zu tris, %zu pairs tested, %zu violations in %.1f ms (%.0f pairs/s)\n",
              order.size(), good.pairs_tested, good.violations, 1e3 * seconds,
              double(good.pairs_tested) / seconds);
  EXPECT_EQ(good.violations, 0u);
  EXPECT_GT(good.pairs_tested, 0u);

  const auto start_bad = std::chrono::steady_clock::now();
  const OrderCheckStats bad = count_order_violations(points, reversed(order), eye);
  const double seconds_bad =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_bad).count();
  std::printf("order_check: %zu tris reversed, %zu pairs tested, %zu violations in %.1f ms (%.0f pairs/s)\n",
              order.size(), bad.pairs_tested, bad.violations, 1e3 * seconds_bad,
              double(bad.pairs_tested) / seconds_bad);
  EXPECT_GT(bad.violations, 0u);
  EXPECT_EQ(bad.pairs_tested, good.pairs_tested);  // the broad phase does not depend on the order
#ifdef NDEBUG
  EXPECT_LT(seconds + seconds_bad, 5.0);  // generous: the budget for a 2,000-triangle check
#endif
}

}  // namespace
}  // namespace lucent
