// The exact kernel's unregistered planes (Kernel::Probe, used to score candidate splitters) decide
// every side exactly as the same plane registered with add_plane does, for all three kinds of vertex,
// including the vertices that lie exactly on the plane (where only the rational fallback can decide).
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

}  // namespace
