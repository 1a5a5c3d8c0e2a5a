// The robustness suite, the pass/fail part: one small case of each class (scale, far from
// the origin, near-coplanar, coplanar, slivers, touching, planes through vertices, degenerate input,
// eyes on / next to / far from splitting planes and orthographic, real meshes) built with each kernel
// in a child process (bench/robustness_cases.hpp; the long sweep is bench/robustness_bench.cpp).
// - exact: builds, 0 exact order violations, 0 coverage defects.
// - filtered, double (relative and absolute epsilon): no crash, no hang: they build (and then every
//   count is computed) or refuse with a BuildError. Their counts are not asserted: docs/robustness.md reports
//   them.
// Plus the coverage measure itself: it sees a crack and double coverage, and nothing where there is none.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <functional>
#include <ostream>
#include <string>
#include <type_traits>
#include <vector>

#include "lucent/build.hpp"
#include "lucent/render.hpp"
#include "robustness_cases.hpp"
#include "support/data.hpp"
#include "support/scenes.hpp"

namespace lucent {
namespace {

using robustness::Measurement;
using robustness::Status;

// One representative per class (the quick cases of the bench are a superset), each measured in
// well under a second.
const char* const kCases[] = {
    "scale-1e-6/pinwheel",
    "scale-1e-3/shells",
    "scale-1e3/crossing",
    "scale-1e6/shells",
    "offset-1e7/pinwheel",
    "offset-1e7/shells",
    "near-coplanar/pair-1e-3",
    "near-coplanar/pair-1e-12",
    "near-coplanar/fan-1e-12",
    "coplanar/stack-12",
    "coplanar/random-100",
    "sliver/aspect-1e6",
    "sliver/aspect-1e12",
    "touching/vertex-edge",
    "through-vertices/lattice-24",
    "through-vertices/apex-fan-12",
    "degenerate/pig",
    "eyes-on-plane/lattice-24",
    "eyes-off-plane/lattice-24",
    "eyes-far/lattice-24",
    "eyes-ortho/lattice-24",
    "mesh/tetra_intersected_by_triangle",
    "mesh/pig-scale-1e-6",
};

const std::vector<robustness::Case>& cases() {
  static const std::vector<robustness::Case> all = robustness::all_cases(test::data_dir() + "/meshes");
  return all;
}

const robustness::Case* find_case(const std::string& name) {
  for (const robustness::Case& c : cases())
    if (c.name == name) return &c;
  return nullptr;
}

struct Param {
  std::string name;
  robustness::KernelVariant kernel;
};

// What CTest shows after a test's name: the case and the kernel, not the object's bytes.
void PrintTo(const Param& p, std::ostream* os) {
  *os << p.name << " [" << p.kernel.name << "]";
}

std::vector<Param> params() {
  std::vector<Param> out;
  for (const char* name : kCases)
    for (const robustness::KernelVariant& k : robustness::kernel_variants()) out.push_back({name, k});
  return out;
}

std::string param_name(const ::testing::TestParamInfo<Param>& info) {
  std::string s = info.param.name + "_" + info.param.kernel.name;
  for (char& ch : s)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return s;
}

std::string describe(const Measurement& m) {
  return std::string(robustness::status_name(m.status)) + " [" + m.error_kind + "] " + m.message +
         ", fragments " + std::to_string(m.fragments) + ", violations " + std::to_string(m.violations) +
         " over " + std::to_string(m.views) + " views, coverage defects " +
         std::to_string(m.coverage_differing) + " (GPU " + std::to_string(m.coverage_gpu_differing) + ")";
}

class KernelRobustness : public ::testing::TestWithParam<Param> {};

TEST_P(KernelRobustness, BuildsAndIsCounted) {
  const Param& p = GetParam();
  const robustness::Case* c = find_case(p.name);
  ASSERT_NE(c, nullptr) << p.name << " is not a case of bench/robustness_cases.cpp";
  robustness::MeasureOptions options;
  options.build = p.kernel.apply(options.build);
  options.view_count = 10;
  options.coverage_size = 192;
  // A hang is a failure of its own: the child is killed well before CTest's timeout.
  const Measurement m = robustness::measure_in_child(*c, options, {30.0, 4096.0});
  SCOPED_TRACE(p.name + " [" + p.kernel.name + "]: " + describe(m));
  ASSERT_NE(m.status, Status::Crash);
  ASSERT_NE(m.status, Status::Timeout);
  if (p.kernel.kernel == ArithmeticKernel::Exact) {
    ASSERT_EQ(m.status, Status::Ok);
    EXPECT_GT(m.fragments, 0u);
    EXPECT_TRUE(m.checks_complete);
    EXPECT_GE(m.views, options.view_count);
    EXPECT_EQ(m.violations, 0u);
    EXPECT_EQ(m.coverage_cameras, 4u);
    EXPECT_EQ(m.coverage_differing, 0u);
    EXPECT_EQ(m.coverage_saturated, 0u);
    return;
  }
  if (m.status == Status::Error) {
    EXPECT_TRUE(m.build_error) << "a failure other than BuildError";
    return;
  }
  ASSERT_EQ(m.status, Status::Ok);
  EXPECT_GT(m.fragments, 0u);
  EXPECT_TRUE(m.checks_complete);
  EXPECT_GE(m.views, options.view_count);
  EXPECT_EQ(m.coverage_cameras, 4u);
  EXPECT_GT(m.coverage_covered, 0u);
}

INSTANTIATE_TEST_SUITE_P(Cases, KernelRobustness, ::testing::ValuesIn(params()), param_name);

// Every case of the bench can be made (the scene generators and mesh paths stay valid), has a
// unique name, and gets views of each kind it names.
TEST(RobustnessCases, AllCasesMakeScenesWithViews) {
  std::vector<std::string> names;
  for (const robustness::Case& c : cases()) {
    names.push_back(c.name);
    if (!c.quick) continue;  // the full sweep's meshes are large; the quick ones stand for them here
    const Scene s = c.make();
    EXPECT_GT(s.translucent_triangle_count(), 0u) << c.name;
    const std::vector<View> views = robustness::case_views(s, c.views, 12);
    EXPECT_GE(views.size(), 1u) << c.name;
    if (c.views & robustness::kOrtho) {
      EXPECT_TRUE(std::any_of(views.begin(), views.end(), [](const View& v) { return v.orthographic; }))
          << c.name;
    }
  }
  std::sort(names.begin(), names.end());
  EXPECT_EQ(std::adjacent_find(names.begin(), names.end()), names.end()) << "duplicate case name";
  for (const char* name : kCases) EXPECT_NE(find_case(name), nullptr) << name;
}

// Eyes on a plane are exactly on it; eyes off it are off it (at scale 1, 1e-12 diagonals is representable).
TEST(RobustnessCases, OnAndOffPlaneEyes) {
  const Scene s = generate_scene("crossing");
  const std::vector<View> on = robustness::case_views(s, robustness::kOnPlane, 4);
  const std::vector<View> off = robustness::case_views(s, robustness::kOffPlane, 4);
  ASSERT_EQ(on.size(), 4u);
  ASSERT_EQ(off.size(), 4u);
  auto is_corner = [&](const View& v) {
    for (const Object& o : s.objects)
      for (const glm::dvec3& p : o.mesh.positions)
        if (p.x == v.eye[0] && p.y == v.eye[1] && p.z == v.eye[2]) return true;
    return false;
  };
  for (const View& v : on) EXPECT_TRUE(is_corner(v));
  for (const View& v : off) EXPECT_FALSE(is_corner(v));
}

// ---- the coverage measure can fail --------------------------------------------------------------

// The GL context starts threads (llvmpipe), and a child forked from a process with such threads may
// deadlock; the measurements above fork, so this file uses GL in children only.
template <class Result>
Result in_child(const std::function<Result()>& work) {
  static_assert(std::is_trivially_copyable<Result>::value, "the result crosses a pipe as bytes");
  const bench::ChildRun run = bench::run_in_child(
      [&] {
        const Result r = work();
        return std::string(reinterpret_cast<const char*>(&r), sizeof r);
      },
      {60.0, 4096.0});
  Result r{};
  EXPECT_EQ(run.outcome, bench::ChildRun::Outcome::Returned) << run.error;
  if (run.bytes.size() == sizeof r) std::memcpy(&r, run.bytes.data(), sizeof r);
  return r;
}

Scene quad_scene(const std::vector<std::array<glm::dvec3, 3>>& triangles) {
  Scene s;
  s.source = "quad";
  int i = 0;
  for (const auto& t : triangles)
    s.objects.push_back(test::triangle_object("t" + std::to_string(i++), t[0], t[1], t[2]));
  return s;
}

Camera front_camera() {
  Camera c;
  c.eye = {0.1, 0.05, 3.0};
  c.target = {0.0, 0.0, 0.0};
  return c;
}

struct QuadCoverage {
  CoverageDefects ideal_split, tjunction_crack, doubled_fragment;
};

// The square [-1, 1]^2 as two triangles along its diagonal (the reference); split at the diagonal's
// midpoint (0, 0) with the T-junction repaired (both sides use the new vertex); split with the lower
// triangle's copy of the new vertex moved off the diagonal by about 2 pixels (an unrepaired
// T-junction whose vertex is off the edge: a crack); and with a fragment replaced by its whole triangle.
QuadCoverage quad_coverage() {
  return in_child<QuadCoverage>([]() -> QuadCoverage {
    const glm::dvec3 a(-1, -1, 0), b(1, -1, 0), c(1, 1, 0), d(-1, 1, 0), m(0, 0, 0), moved(0.03, -0.03, 0);
    const BspModel reference = flat_model(quad_scene({{a, b, c}, {a, c, d}}));
    const BspModel split = flat_model(quad_scene({{a, b, m}, {m, b, c}, {a, m, d}, {m, c, d}}));
    const BspModel crack = flat_model(quad_scene({{a, b, moved}, {moved, b, c}, {a, m, d}, {m, c, d}}));
    const BspModel doubled = flat_model(quad_scene({{a, b, m}, {m, b, c}, {a, m, d}, {a, c, d}}));
    Renderer renderer;
    RenderSettings settings;
    settings.width = settings.height = 128;
    return QuadCoverage{coverage_defects(renderer, reference, split, front_camera(), settings),
                        coverage_defects(renderer, reference, crack, front_camera(), settings),
                        coverage_defects(renderer, reference, doubled, front_camera(), settings)};
  });
}

TEST(CoverageDefects, NoneWhereFragmentsTileTheirTriangles) {
  const QuadCoverage q = quad_coverage();
  EXPECT_GT(q.ideal_split.pixels_covered, 1000u);
  EXPECT_EQ(q.ideal_split.max_layers, 1);
  EXPECT_EQ(q.ideal_split.pixels_differing, 0u);
  // The split point is exact in float, so the GPU sees the same edges too.
  EXPECT_EQ(q.ideal_split.gpu_pixels_differing, 0u);
}

TEST(CoverageDefects, SeesATJunctionCrack) {
  const QuadCoverage q = quad_coverage();
  // (0.03, -0.03) is inside the lower triangle: its fragments pull back from the diagonal, leaving the
  // thin triangle between the diagonal and the moved vertex (about 0.06 square units) uncovered.
  EXPECT_GT(q.tjunction_crack.pixels_fewer, 20u);
  EXPECT_EQ(q.tjunction_crack.pixels_more, 0u);
  EXPECT_EQ(q.tjunction_crack.pixels_differing, q.tjunction_crack.pixels_fewer);
  EXPECT_GT(q.tjunction_crack.gpu_pixels_differing, 20u);
}

TEST(CoverageDefects, SeesDoubleCoverage) {
  const QuadCoverage q = quad_coverage();
  // {m, c, d} replaced by the whole {a, c, d}: {a, m, d} is covered twice.
  EXPECT_EQ(q.doubled_fragment.pixels_fewer, 0u);
  EXPECT_GT(q.doubled_fragment.pixels_more, 1000u);
  EXPECT_EQ(q.doubled_fragment.max_layers, 2);
  EXPECT_GT(q.doubled_fragment.gpu_pixels_differing, 1000u);
}

struct RemovedFragment {
  std::size_t intact_differing = 0;  // the build against the input
  std::size_t removed_pixels = 0;    // pixels the removed fragment covers alone
  CoverageDefects cracked;           // the build without it against the input
};

TEST(CoverageDefects, SeesAFragmentRemovedFromABuild) {
  const RemovedFragment f = in_child<RemovedFragment>([]() -> RemovedFragment {
    RemovedFragment out;
    const Scene s = generate_scene("crossing");
    BspModel built = build_bsp(s).model;
    const BspModel flat = flat_model(s);
    Renderer renderer;
    RenderSettings settings;
    settings.width = settings.height = 128;
    const Camera camera = default_cameras(s.bounds())[0];
    out.intact_differing = coverage_defects(renderer, flat, built, camera, settings).pixels_differing;
    // Drop the largest fragment (as seen from the camera: the one covering most pixels when drawn alone).
    std::size_t best = 0, best_pixels = 0;
    for (uint32_t t = 0; t < built.translucent_triangles; ++t) {
      BspModel one = built;
      one.indices.assign(built.indices.begin() + 3 * t, built.indices.begin() + 3 * t + 3);
      one.triangle_object = {built.triangle_object[t]};
      one.triangle_source = {built.triangle_source[t]};
      one.translucent_triangles = 1;
      one.nodes.clear();
      one.root = kNoChild;
      std::vector<uint32_t> counts;
      depth_complexity(one, camera, settings, &counts);
      const std::size_t pixels =
          std::size_t(std::count_if(counts.begin(), counts.end(), [](uint32_t n) { return n > 0; }));
      if (pixels > best_pixels) best = t, best_pixels = pixels;
    }
    out.removed_pixels = best_pixels;
    BspModel cracked = built;
    cracked.indices.erase(cracked.indices.begin() + 3 * best, cracked.indices.begin() + 3 * best + 3);
    cracked.triangle_object.erase(cracked.triangle_object.begin() + best);
    cracked.triangle_source.erase(cracked.triangle_source.begin() + best);
    cracked.translucent_triangles -= 1;
    cracked.nodes.clear();
    cracked.root = kNoChild;
    out.cracked = coverage_defects(renderer, flat, cracked, camera, settings);
    return out;
  });
  EXPECT_EQ(f.intact_differing, 0u);
  ASSERT_GT(f.removed_pixels, 100u);
  EXPECT_EQ(f.cracked.pixels_fewer, f.removed_pixels);
  EXPECT_EQ(f.cracked.pixels_more, 0u);
}

// Found by this suite (degenerate/pig-unvalidated): a scene that did not go through validate_scene and
// holds exactly collinear triangles built with a wrong order (a zero-area triangle's plane is no
// plane). The builders now drop such triangles exactly as load_scene does.
TEST(KernelRobustness, ExactRefusesOrOrdersUnvalidatedCollinearTriangles) {
  const robustness::Case* c = find_case("degenerate/pig-unvalidated");
  ASSERT_NE(c, nullptr);
  robustness::MeasureOptions options;
  options.view_count = 6;
  options.coverage = false;
  const Measurement m = robustness::measure_in_child(*c, options, {30.0, 4096.0});
  SCOPED_TRACE(describe(m));
  if (m.status == Status::Error) {
    EXPECT_TRUE(m.build_error);
    return;
  }
  ASSERT_EQ(m.status, Status::Ok);
  EXPECT_EQ(m.violations, 0u);
}

}  // namespace
}  // namespace lucent
