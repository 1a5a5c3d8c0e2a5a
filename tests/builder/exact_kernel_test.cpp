// The exact kernel's unregistered planes (Kernel::Probe, used to score candidate splitters) decide
// every side exactly as the same plane registered with add_plane does, for all three kinds of vertex,
// including the vertices that lie exactly on the plane (where only the rational fallback can decide).
// The batched side tests of the splitter's scoring (sides_of_points, side_of_constructed) decide as
// side_of_point and side do, one by one, and the double filters on cut points and on three-plane
// vertices' boxes prove a side only where it is the exact one.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include <glm/glm.hpp>

#include "exact_kernel.hpp"
#include "robust_orient3d.hpp"

namespace {

using lucent::exact::Kernel;
using lucent::exact::KernelStats;
using lucent::exact::VertexDef;
using lucent::exact::VertexKind;

struct Fixture {
  std::vector<glm::dvec3> points;
  std::vector<VertexDef> vertices;
};

// Points on a coarse grid (so that many lie exactly on planes through others) plus a few generic ones;
// vertices of every kind defined from planes through them.
// `offset` moves every point (exactly, for the grid points while it is an integer below 2^50).
Fixture make(Kernel*& kernel, std::vector<std::unique_ptr<Kernel>>& keep, uint32_t seed, double offset = 0) {
  Fixture f;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> grid(-3, 3);
  std::uniform_real_distribution<double> real(-3.0, 3.0);
  for (int i = 0; i < 40; ++i) f.points.push_back(glm::dvec3(grid(rng), grid(rng), grid(rng)) + offset);
  for (int i = 0; i < 10; ++i) f.points.push_back(glm::dvec3(real(rng), real(rng), real(rng)) + offset);
  keep.push_back(std::make_unique<Kernel>(f.points));
  kernel = keep.back().get();
  const auto n = static_cast<uint32_t>(f.points.size());
  std::uniform_int_distribution<uint32_t> pick(0, n - 1);
  std::vector<uint32_t> planes;
  while (planes.size() < 12) {
    const uint32_t a = pick(rng), b = pick(rng), c = pick(rng);
    const glm::dvec3 normal = glm::cross(f.points[b] - f.points[a], f.points[c] - f.points[a]);
    if (glm::dot(normal, normal) < 1e-6) continue;  // (nearly) collinear: not a plane worth testing
    planes.push_back(kernel->add_plane(a, b, c));
  }
  for (uint32_t p = 0; p < n; ++p) f.vertices.push_back({VertexKind::Input, p, 0, 0});
  // Edges strictly crossing a plane: their cut points.
  for (int tries = 0; tries < 400 && f.vertices.size() < n + 60; ++tries) {
    uint32_t p = pick(rng), q = pick(rng);
    const uint32_t plane = planes[rng() % planes.size()];
    if (p == q) continue;
    if (p > q) std::swap(p, q);
    if (kernel->side_of_point(plane, p) * kernel->side_of_point(plane, q) >= 0) continue;
    f.vertices.push_back({VertexKind::EdgePlane, p, q, plane});
  }
  // Three distinct planes meeting in one point (generic planes do).
  for (int k = 0; k < 30; ++k) {
    uint32_t s = planes[rng() % planes.size()], q1 = planes[rng() % planes.size()],
             q2 = planes[rng() % planes.size()];
    if (s == q1 || s == q2 || q1 == q2) continue;
    if (q1 > q2) std::swap(q1, q2);
    // Skip (nearly) parallel normals: their "intersection" is no point.
    auto normal = [&](uint32_t plane) {
      const auto& t = kernel->plane_points(plane);
      return glm::cross(f.points[t[1]] - f.points[t[0]], f.points[t[2]] - f.points[t[0]]);
    };
    const glm::dvec3 ns = normal(s), n1 = normal(q1), n2 = normal(q2);
    if (std::fabs(glm::dot(ns, glm::cross(n1, n2))) <
        1e-3 * glm::length(ns) * glm::length(n1) * glm::length(n2))
      continue;
    f.vertices.push_back({VertexKind::ThreePlane, s, q1, q2});
  }
  return f;
}

TEST(ExactKernel, ProbePlaneDecidesLikeTheRegisteredPlane) {
  std::vector<std::unique_ptr<Kernel>> keep;
  std::size_t compared = 0, on_plane = 0, constructed_on_plane = 0;
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    Kernel* kernel = nullptr;
    Fixture f = make(kernel, keep, seed);
    std::mt19937 rng(seed * 77);
    const auto n = static_cast<uint32_t>(f.points.size());
    for (int k = 0; k < 40; ++k) {
      // Half of the probes through the points of an existing plane (so that its cut points and
      // three-plane vertices lie exactly on the probe), half through three random points.
      uint32_t a, b, c;
      if (k % 2 == 0) {
        const auto& t = kernel->plane_points(static_cast<uint32_t>(rng() % kernel->plane_count()));
        a = t[0], b = t[1], c = t[2];
      } else {
        a = rng() % n, b = rng() % n, c = rng() % n;
        const glm::dvec3 normal = glm::cross(f.points[b] - f.points[a], f.points[c] - f.points[a]);
        if (glm::dot(normal, normal) < 1e-6) continue;
      }
      const Kernel::Probe probe = kernel->probe(a, b, c);
      std::vector<int> expected;
      KernelStats stats;
      for (const VertexDef& v : f.vertices) expected.push_back(kernel->side(probe, v, stats));
      const uint32_t registered = kernel->add_plane(a, b, c);
      for (std::size_t i = 0; i < f.vertices.size(); ++i) {
        const int s = kernel->side(registered, f.vertices[i]);
        ASSERT_EQ(expected[i], s) << "seed " << seed << " probe " << k << " vertex " << i << " (kind "
                                  << int(f.vertices[i].kind) << ")";
        ++compared;
        on_plane += s == 0;
        constructed_on_plane += s == 0 && f.vertices[i].kind != VertexKind::Input;
      }
    }
  }
  std::printf("  %zu sides compared, %zu on the plane (%zu of constructed vertices)\n", compared, on_plane,
              constructed_on_plane);
  EXPECT_GT(compared, 10000u);
  EXPECT_GT(on_plane, 100u) << "the probes should pass exactly through many vertices";
  EXPECT_GT(constructed_on_plane, 20u) << "... constructed ones included, decided by rationals";
}

TEST(ExactKernel, BatchedSidesDecideLikeOneByOne) {
  std::vector<std::unique_ptr<Kernel>> keep;
  std::size_t compared = 0, on_plane = 0, constructed = 0, cut_proven = 0, cut_on_plane = 0, box_proven = 0,
              box_on_plane = 0;
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    Kernel* kernel = nullptr;
    // Far from the origin the filter leaves more to the exact arithmetic.
    const Fixture f = make(kernel, keep, seed, seed % 2 ? 0.0 : 1e7);
    const auto n = static_cast<uint32_t>(f.points.size());
    std::mt19937 rng(seed * 31);
    // Every point, shuffled, some twice: the batch's order and repeats must not matter.
    Kernel::PointBatch batch;
    for (uint32_t p = 0; p < n; ++p) batch.ids.push_back(p);
    for (uint32_t p = 0; p < n; p += 3) batch.ids.push_back(p);
    std::shuffle(batch.ids.begin(), batch.ids.end(), rng);
    kernel->gather(batch);
    std::vector<int8_t> signs(batch.ids.size());
    // Copies of some planes (either orientation): the cut points of the originals lie exactly on them.
    for (uint32_t plane = 0; plane < 4; ++plane) {
      const std::array<uint32_t, 3> t = kernel->plane_points(plane);
      kernel->add_plane(t[1], t[2], t[0]);
      kernel->add_plane(t[0], t[2], t[1]);
    }
    const auto planes = static_cast<uint32_t>(kernel->plane_count());
    // Some planes learn points on them by construction, as the builder's merged coplanar triangles do.
    for (uint32_t plane = 0; plane < planes; plane += 2) {
      std::vector<uint32_t> on;
      for (uint32_t p = 0; p < n; ++p)
        if (kernel->side_of_point(plane, p) == 0) on.push_back(p);
      kernel->add_points_on_plane(plane, on);
    }
    KernelStats stats;
    for (uint32_t plane = 0; plane < planes; ++plane) {
      const Kernel::Probe probe = kernel->probe(
          kernel->plane_points(plane)[0], kernel->plane_points(plane)[1], kernel->plane_points(plane)[2]);
      lucent::detail::PlaneFilter filter;
      for (int registered = 0; registered < 2; ++registered) {
        if (registered)
          filter = kernel->sides_of_points(plane, batch, signs.data(), stats);
        else
          filter = kernel->sides_of_points(probe.points, batch, signs.data(), stats);
        for (std::size_t i = 0; i < batch.ids.size(); ++i) {
          const int expected = kernel->side_of_point(plane, batch.ids[i]);
          ASSERT_EQ(int(signs[i]), expected)
              << "seed " << seed << " plane " << plane << " point " << batch.ids[i];
          ++compared;
          on_plane += expected == 0;
        }
      }
      // Constructed vertices that no input point settles.
      for (const VertexDef& v : f.vertices) {
        if (v.kind == VertexKind::Input) continue;
        if (v.kind == VertexKind::EdgePlane &&
            (v.c == plane || kernel->side_of_point(plane, v.a) * kernel->side_of_point(plane, v.b) >= 0))
          continue;
        if (v.kind == VertexKind::ThreePlane && (v.a == plane || v.b == plane || v.c == plane)) continue;
        const int expected = kernel->side(plane, v);
        ASSERT_EQ(kernel->side_of_constructed(plane, v, stats), expected)
            << "seed " << seed << " plane " << plane;
        ASSERT_EQ(kernel->side_of_constructed(probe, v, stats), expected)
            << "seed " << seed << " plane " << plane;
        ++constructed;
        if (v.kind == VertexKind::EdgePlane) {
          // The double filter on the cut proves a side only where it is the exact one.
          const int filtered =
              Kernel::filtered_cut_side(filter, &f.points[v.a][0], &f.points[v.b][0], kernel->edge_cut(v));
          if (filtered != 2) {
            ASSERT_EQ(filtered, expected) << "seed " << seed << " plane " << plane;
            ++cut_proven;
          }
          cut_on_plane += expected == 0;
        } else {
          // So does the filter on a three-plane vertex's enclosing box.
          const int filtered = Kernel::filtered_enclosure_side(filter, kernel->enclosure(v));
          if (filtered != 2) {
            ASSERT_EQ(filtered, expected) << "seed " << seed << " plane " << plane;
            ++box_proven;
          }
          box_on_plane += expected == 0;
        }
      }
    }
  }
  std::printf(
      "  %zu point sides compared (%zu on the plane), %zu constructed (%zu cut points proven by "
      "the double filter, %zu on the plane; %zu three-plane vertices proven by their boxes, %zu on the "
      "plane)\n",
      compared, on_plane, constructed, cut_proven, cut_on_plane, box_proven, box_on_plane);
  EXPECT_GT(compared, 5000u);
  EXPECT_GT(cut_proven, 500u) << "the filter on cut points should decide most of them";
  EXPECT_GT(cut_on_plane, 20u) << "... and leave the ones exactly on the plane to the exact path";
  EXPECT_GT(box_proven, 200u) << "the filter on three-plane vertices should decide most of them";
  EXPECT_GT(box_on_plane, 20u) << "... and leave the ones exactly on the plane to the exact path";
  EXPECT_GT(on_plane, 200u) << "the grid should put many points exactly on the planes";
  EXPECT_GT(constructed, 100u);
}

// The box filter on hand-made boxes against the plane z = 1: it proves a side only where the whole box
// is on it, and never for a box it cannot bound.
TEST(ExactKernel, EnclosureFilterProvesOnlyWholeBoxes) {
  const double a[3] = {0, 0, 1}, b[3] = {1, 0, 1}, c[3] = {0, 1, 1};  // normal +z
  const lucent::detail::PlaneFilter f = lucent::detail::plane_filter(a, b, c);
  auto side = [&](double z, double radius) {
    Kernel::Enclosure e;
    e.center[0] = 0.25, e.center[1] = -3.0, e.center[2] = z;
    for (double& r : e.radius) r = radius;
    return Kernel::filtered_enclosure_side(f, e);
  };
  EXPECT_EQ(side(2.0, 0.0), 1);
  EXPECT_EQ(side(0.0, 0.0), -1);
  EXPECT_EQ(side(2.0, 0.9), 1);
  EXPECT_EQ(side(0.0, 0.9), -1);
  EXPECT_EQ(side(2.0, 1.0), 2) << "the box touches the plane";
  EXPECT_EQ(side(1.0 + 0x1p-40, 0x1p-40), 2);
  EXPECT_EQ(side(1.0 + 0x1p-40, 0x1p-42), 1);
  EXPECT_EQ(side(1.0, 0.0), 2) << "on the plane: only the exact path can say 0";
  EXPECT_EQ(side(2.0, HUGE_VAL), 2);
  EXPECT_EQ(side(std::nan(""), 0.0), 2);
  // An infinite radius on an axis the normal does not weigh still decides nothing (0 x inf is NaN).
  Kernel::Enclosure e;
  e.center[2] = 5.0, e.radius[0] = HUGE_VAL;
  EXPECT_EQ(Kernel::filtered_enclosure_side(f, e), 2);
}

}  // namespace
