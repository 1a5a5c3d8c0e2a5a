// The splitter's floating-point side tests (builder/src/float_scoring.hpp): a side they prove is the
// exact side, for input points and for constructed vertices at their rounded positions, including
// the many vertices that lie exactly on a plane (those must stay undecided); the scalar and AVX2
// variants give the same codes; and a build gives the same file whichever variant scores it.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include <glm/glm.hpp>

#include "exact_kernel.hpp"
#include "float_scoring.hpp"
#include "lucent/build.hpp"
#include "lucent/geometry.hpp"
#include "order_kernels.hpp"
#include "support/data.hpp"

namespace {

using lucent::detail::OrderKernel;
using lucent::exact::Kernel;
using lucent::exact::VertexDef;
using lucent::exact::VertexKind;

std::vector<OrderKernel> variants() {
  std::vector<OrderKernel> out;
  for (OrderKernel k : {OrderKernel::Scalar, OrderKernel::Avx2})
    if (lucent::detail::order_kernel_supported(k)) out.push_back(k);
  return out;
}

// Grid points (many exactly on planes through others), far from the origin so that the positions'
// rounding is large against the grid; planes through them; cut points of edges crossing a plane and
// three-plane vertices (both exactly on planes), each at Kernel::position with its error bound.
TEST(FloatScoring, ProvenSidesAreExactAndVariantsAgree) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> grid(-4, 4);
  std::vector<glm::dvec3> points;
  const double offset = 1e6;
  for (int i = 0; i < 60; ++i) points.push_back(glm::dvec3(grid(rng), grid(rng), grid(rng)) * 0.25 + offset);
  Kernel kernel(points);
  const auto n = static_cast<uint32_t>(points.size());
  std::uniform_int_distribution<uint32_t> pick(0, n - 1);
  std::vector<uint32_t> planes;
  while (planes.size() < 16) {
    const uint32_t a = pick(rng), b = pick(rng), c = pick(rng);
    int cross[3];
    lucent::detail::cross_signs(&points[a][0], &points[b][0], &points[c][0], cross);
    if (cross[0] == 0 && cross[1] == 0 && cross[2] == 0) continue;
    planes.push_back(kernel.add_plane(a, b, c));
  }
  std::vector<VertexDef> vertices;
  for (uint32_t p = 0; p < n; ++p) vertices.push_back({VertexKind::Input, p, 0, 0});
  for (int tries = 0; tries < 2000 && vertices.size() < n + 150; ++tries) {
    uint32_t p = pick(rng), q = pick(rng);
    const uint32_t plane = planes[rng() % planes.size()];
    if (p >= q || kernel.side_of_point(plane, p) * kernel.side_of_point(plane, q) >= 0) continue;
    vertices.push_back({VertexKind::EdgePlane, p, q, plane});
  }
  for (int k = 0; k < 200; ++k) {
    uint32_t s = planes[rng() % planes.size()], q1 = planes[rng() % planes.size()],
             q2 = planes[rng() % planes.size()];
    if (s == q1 || s == q2 || q1 >= q2) continue;
    auto normal = [&](uint32_t plane) {
      const auto& t = kernel.plane_points(plane);
      return glm::cross(points[t[1]] - points[t[0]], points[t[2]] - points[t[0]]);
    };
    if (std::fabs(glm::dot(normal(s), glm::cross(normal(q1), normal(q2)))) < 1e-6) continue;
    vertices.push_back({VertexKind::ThreePlane, s, q1, q2});
  }
  std::vector<double> x, y, z, e;
  for (const VertexDef& v : vertices) {
    double error;
    const glm::dvec3 p = kernel.position(v, &error);
    x.push_back(p.x), y.push_back(p.y), z.push_back(p.z), e.push_back(error);
  }
  // In groups of four lanes (the last padded with copies of vertex 0), as the splitter lays them out.
  std::vector<double> gx = x, gy = y, gz = z, ge = e;
  while (gx.size() % 4) gx.push_back(x[0]), gy.push_back(y[0]), gz.push_back(z[0]), ge.push_back(e[0]);
  std::size_t on = 0, on_constructed = 0, decided = 0, off = 0;
  for (uint32_t plane : planes) {
    const auto& t = kernel.plane_points(plane);
    const lucent::detail::ScoringPlane sp =
        lucent::detail::scoring_plane(&points[t[0]][0], &points[t[1]][0], &points[t[2]][0]);
    std::vector<std::vector<uint8_t>> codes;
    for (OrderKernel k : variants()) {
      std::vector<uint8_t> groups(gx.size() / 4);
      lucent::detail::scoring_groups(sp, gx.data(), gy.data(), gz.data(), ge.data(), groups.size(),
                                     groups.data(), k);
      codes.emplace_back();
      for (std::size_t i = 0; i < vertices.size(); ++i) {
        const unsigned lane = groups[i / 4] >> (i % 4) & 0x11u;
        EXPECT_NE(lane, 0x11u) << "vertex " << i << " both in front and behind";
        codes.back().push_back(lane == 1u    ? lucent::detail::kScoredFront
                               : lane == 16u ? lucent::detail::kScoredBehind
                                             : lucent::detail::kScoredOpen);
        EXPECT_EQ(codes.back().back(), lucent::detail::scoring_code(sp, x[i], y[i], z[i], e[i]))
            << "vertex " << i << " differs from scoring_code";
      }
    }
    for (std::size_t i = 0; i < vertices.size(); ++i) {
      const int exact = kernel.side(plane, vertices[i]);
      const uint8_t code = codes[0][i];
      for (const auto& other : codes) EXPECT_EQ(other[i], code) << "variants differ at vertex " << i;
      if (code == lucent::detail::kScoredFront) {
        EXPECT_EQ(exact, 1) << "plane " << plane << " vertex " << i;
      }
      if (code == lucent::detail::kScoredBehind) {
        EXPECT_EQ(exact, -1) << "plane " << plane << " vertex " << i;
      }
      on += exact == 0;
      on_constructed += exact == 0 && vertices[i].kind != VertexKind::Input;
      off += exact != 0;
      decided += exact != 0 && code != lucent::detail::kScoredOpen;
    }
  }
  // The case must hold what can go wrong: vertices exactly on the planes, constructed ones among them
  // (rounded off the plane by their positions); and the filter must decide nearly all others.
  EXPECT_GT(on, 100u);
  EXPECT_GT(on_constructed, 50u);
  EXPECT_GT(decided, off * 9 / 10);
}

// The splitter scores with whichever variant the runtime picked; the tree must not depend on it.
TEST(FloatScoring, SameFileWithEveryVariant) {
  const lucent::Scene scene =
      lucent::load_scene(lucent::test::mesh_path("bones.off"), lucent::LoadOptions{lucent::ColorBy::Face});
  const OrderKernel chosen = lucent::detail::order_kernel();
  std::vector<std::vector<uint8_t>> files;
  for (OrderKernel k : variants()) {
    lucent::detail::use_order_kernel(k);
    files.push_back(lucent::encode_lbsp(lucent::build_bsp(scene).model));
  }
  lucent::detail::use_order_kernel(chosen);
  for (std::size_t i = 1; i < files.size(); ++i) EXPECT_EQ(files[i], files[0]);
  if (files.size() < 2) GTEST_SKIP() << "this processor runs only the scalar variant";
}

}  // namespace
