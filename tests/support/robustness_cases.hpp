// robustness_cases.hpp — the robustness suite: named scenes that break common BSP builders
// (extreme scales, far from the origin, near-coplanar crossings, coplanar overlaps, slivers, planes
// through vertices and along edges, degenerate input mixed into real meshes), the views each one is
// checked from (eyes on, next to and far from splitting planes; orthographic directions), and the
// measurement of one build: status, fragments, exact order violations, coverage defects, time.
//
// Shared by bench/robustness_bench.cpp (the sweep and docs/robustness.md) and
// tests/builder/kernel_robustness_test.cpp (the pass/fail part in CTest). Every case is deterministic.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "child_process.hpp"
#include "lucent/build.hpp"
#include "lucent/geometry.hpp"
#include "lucent/runtime.hpp"

namespace lucent::robustness {

/// Kinds of views, as bits: a case checks its order from the kinds it names.
enum ViewKind : uint32_t {
  kInside = 1u << 0,    ///< the centre of the bounds and random points inside
  kAround = 1u << 1,    ///< 0.6 to 1.6 diagonals from the centre
  kOnPlane = 1u << 2,   ///< corners of input triangles: exactly on their planes, which split the tree
  kOffPlane = 1u << 3,  ///< those corners moved 1e-12 diagonals along the plane normal, both ways
  kFar = 1u << 4,       ///< 1e6 diagonals away
  kOrtho = 1u << 5,     ///< orthographic directions (see order_violations)
  kAllViews = (1u << 6) - 1,
};

/// One case of the suite.
struct Case {
  std::string name;             ///< "family/variant", e.g. "scale-1e-6/pinwheel"
  std::string family;           ///< the class of case (scale, near-coplanar, ...), one per issue bullet
  std::string description;      ///< one line for the report
  bool quick = false;           ///< part of --quick and of the CTest suite (small and fast)
  uint32_t views = kAllViews;   ///< ViewKind bits
  std::size_t view_count = 0;   ///< views to check; 0 = MeasureOptions::view_count
  std::string required_file;    ///< the mesh file it reads; empty for synthetic scenes
  std::function<Scene()> make;  ///< throws InputError when required_file is unreadable
};

/// Every case, cheapest family first. Meshes are read from `mesh_dir` (a folder such as the repository's
/// data/meshes, see support/data.hpp) when a case is made.
std::vector<Case> all_cases(const std::string& mesh_dir);

/// The views of `kinds` for a scene, deterministic, about `count` of them: at least one of each kind
/// named, the rest spread over those kinds.
std::vector<View> case_views(const Scene& scene, uint32_t kinds, std::size_t count = 12);

/// Cameras for coverage: the three default cameras around the bounds and one orthographic camera.
std::vector<Camera> coverage_cameras(const Scene& scene);

/// Exact order violations of the model's BSP order seen from `view`, counted by
/// count_order_violations against `points` (BuildResult::exact_vertices). An orthographic view's order
/// is checked from the nearest eye 1e3, 1e4, 1e5, 1e6 or 1e9 diagonals back along its direction for
/// which the traversal gives the same order (the last one if none does: a plane within about 1e-9 of
/// the direction). Eyes farther than 4 diagonals are checked pair by pair, after a projected
/// bounding-box broad phase, since the checker's own broad phase loses its power from far away.
std::size_t order_violations(const BspModel& model, const ExactPoints& points, const View& view);

// ---- kernels ------------------------------------------------------------------------------------

/// A kernel of `lucent build --kernel` with its options: the three kernels at their defaults, and
/// "double-abs", the double kernel with the fixed absolute tolerance common BSP libraries use
/// (--epsilon 1e-5 absolute).
struct KernelVariant {
  std::string name;  ///< "exact", "filtered", "double", "double-abs"
  ArithmeticKernel kernel = ArithmeticKernel::Exact;
  double epsilon = 1e-5;
  bool epsilon_absolute = false;
  /// `options` with this kernel, epsilon and epsilon_absolute.
  BuildOptions apply(BuildOptions options) const;
};
/// The four, exact first.
std::vector<KernelVariant> kernel_variants();
/// One of kernel_variants() by name. Throws std::invalid_argument naming the accepted ones.
KernelVariant find_kernel_variant(const std::string& name);

// ---- measuring one build ------------------------------------------------------------------------

enum class Status : uint8_t { Ok = 0, Error = 1, Crash = 2, Timeout = 3 };
/// "ok", "error", "crash", "timeout".
const char* status_name(Status status);

/// The kind of a build failure from its message: "fragment limit", "memory limit", "coordinate
/// range", "plane range", "not implemented", "out of memory", "input" (InputError), or "other".
std::string error_kind(const std::string& message, bool build_error);

struct MeasureOptions {
  BuildOptions build;           ///< kernel and limits; exact_vertices is forced on
  std::size_t view_count = 12;  ///< views per case (case_views)
  bool coverage = true;         ///< also count coverage defects (needs an OSMesa context)
  int coverage_size = 256;      ///< coverage image edge in pixels
};

/// What one build of one case gave. Plain bytes (trivially copyable), so that it crosses a pipe.
struct Measurement {
  Status status = Status::Error;
  uint8_t build_error = 0;    ///< Error: 1 when build_bsp threw BuildError (it refused, clearly)
  int32_t signal = 0;         ///< Crash: the signal number
  char error_kind[32] = {0};  ///< Error: error_kind() of the message
  char message[400] = {0};    ///< Error, Crash, Timeout: one line
  uint64_t input_triangles = 0;
  uint64_t fragments = 0;
  uint64_t depth = 0;
  uint8_t checks_complete = 0;   ///< Ok: every view and camera was checked (see measure_in_child)
  uint64_t views_planned = 0;    ///< views the case has
  uint64_t views = 0;            ///< views checked
  uint64_t violations = 0;       ///< order violations summed over the views
  uint64_t violating_views = 0;  ///< views with at least one violation
  uint64_t coverage_cameras = 0;
  uint64_t coverage_differing = 0;  ///< coverage defects: pixels whose layer count differs from the
                                    ///< input's (ideal rasteriser, see coverage_defects), summed over cameras
  uint64_t coverage_fewer = 0;      ///< ... covered fewer times than by the input (cracks)
  uint64_t coverage_more = 0;       ///< ... more times (double coverage)
  uint64_t coverage_covered = 0;    ///< pixels covered at all, summed over cameras
  uint64_t coverage_gpu_differing = 0;  ///< the same comparison on the GPU (OSMesa)
  uint64_t coverage_gpu_noise = 0;      ///< pixels where the GPU's count of the input is not the ideal one
  uint64_t coverage_saturated = 0;      ///< pixels at 255 GPU layers (not exact; should stay 0)
  double build_seconds = 0.0;           ///< build_bsp alone
  double check_seconds = 0.0;           ///< order and coverage checks
  uint64_t peak_rss_bytes = 0;          ///< measure_in_child only
};

/// Makes the case's scene, builds it and checks it, in this process. Build failures (BuildError,
/// InputError, std::bad_alloc, other exceptions) come back as Status::Error, never as exceptions.
Measurement measure(const Case& c, const MeasureOptions& options);

/// measure() in a forked child process with `limits` (a deadline and an address-space limit), so a
/// crash or a hang of the builder is a Status::Crash or Status::Timeout of the case. Timeout means the
/// build did not finish; when only the checks did not, the status is the build's (Ok) and the counts
/// are those of the views and cameras checked by then (checks_complete = 0).
Measurement measure_in_child(const Case& c, const MeasureOptions& options, const bench::ChildLimits& limits);

}  // namespace lucent::robustness
