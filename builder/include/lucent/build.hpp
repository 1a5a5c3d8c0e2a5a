// lucent/build.hpp — the offline part: the exact BSP builder and the exact order checker (CGAL inside).
//
// build_bsp() turns the translucent objects of a Scene into a BspModel (see runtime.hpp): a BSP tree
// over their triangles, built with exact side-of-plane predicates, splitting triangles wherever an order
// needs it. Fragment vertices are defined from the input only (an input vertex, an input edge cut by a
// plane, or three planes), never constructed from constructed points, so exact evaluation stays cheap and
// no error accumulates with depth. Fragments that meet at a new vertex share it bit for bit, and
// T-junctions are repaired, so closed inputs stay closed. Opaque objects are copied after the fragments,
// untouched. Output is deterministic: the same scene and options give the same model, byte for byte.
//
// count_order_violations() is the oracle of the tests: given triangles in draw order and an eye point,
// it counts pairs (i drawn before j) where some ray from the eye meets j behind i, exactly.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "lucent/geometry.hpp"
#include "lucent/runtime.hpp"

namespace lucent {

/// The arithmetic of the builder (`lucent build --kernel`). All three write the same file format; only
/// Exact guarantees a correct order and crack-free fragments (docs/robustness.md measures the others).
enum class ArithmeticKernel : uint8_t {
  Exact = 0,     ///< plane-defined vertices, exact predicates on them (the default)
  Filtered = 1,  ///< exact predicates (CGAL Epick) on split points rounded to double
  Double = 2,    ///< plain double with a tolerance, the way common BSP libraries work
};
/// "exact", "filtered", "double".
const char* kernel_name(ArithmeticKernel kernel);
/// Parses a kernel_name. Throws std::invalid_argument naming the accepted values.
ArithmeticKernel parse_kernel(const std::string& name);

struct BuildOptions {
  ArithmeticKernel kernel = ArithmeticKernel::Exact;
  /// Double kernel only: a point is on a plane when |n.p + d| <= epsilon (n unit). Relative to the
  /// diagonal of the translucent input's bounds unless epsilon_absolute.
  double epsilon = 1e-5;
  bool epsilon_absolute = false;
  uint32_t candidates = 32;      ///< support planes sampled per node (deterministic sample)
  uint32_t score_sample = 1024;  ///< fragments each candidate is scored against
  /// Exact kernel: planes through an edge or diagonal of a sampled fragment and an input point of
  /// another, scored with the support planes (they split through vertices: lower growth, slower build).
  uint32_t point_candidates = 256;
  uint64_t seed = 1;  ///< seed of the deterministic sampling
  /// Worker threads for the exact build (0 = one per core). The output is the same for every count.
  uint32_t threads = 0;
  /// score = split_weight * splits + |front - back| (exact kernel: - 4 * fragments on the plane, and
  /// - free_cut for a plane that splits no sampled fragment)
  double split_weight = 12.0;
  /// Exact kernel: how much a free cut (a plane that splits no sampled fragment) is preferred, in units
  /// of |front - back|. Lower growth for a deeper tree and a slower build; 0 turns it off.
  double free_cut = 200.0;
  /// Exact kernel: how many of a node's other free cuts its children inherit. A child takes the first
  /// one still free on its own sample without scoring candidates (a faster build); 0: every node scores.
  uint32_t free_cut_inherit = 16;
  /// Exact kernel: how many of a node's exactly free support planes (planes of its fragments that
  /// split none of them, every fragment tested) join the sampled candidates; 0 turns the search off.
  /// Nodes keep, per plane, a fragment known to span it, so a child tests again only the planes whose
  /// spanning fragment it lost, within a budget of free_search_budget tests per fragment of the node.
  uint32_t free_search = 8;
  uint32_t free_search_budget = 16;
  /// Exact kernel: build every subtree that receives fewer than 256 fragments this many ways (seeds),
  /// each on its own, and keep for each the way that made the fewest new vertices. The nodes above
  /// those are built once. Lower growth for tries + 1 builds of those subtrees (each costs about
  /// a third to a half of a whole build); 1: one way. The seeds then follow each node's path from the
  /// root, so tries 1 and 2 give different trees for the same seed.
  uint32_t tries = 1;
  /// Exact kernel, tries 1: the split budget. Splitting stops once the fragments would pass
  /// max_growth x input triangles: a node whose plane would split past it becomes an unresolved leaf
  /// (BspNode::unresolved) holding every fragment that reached it, unsplit, which the runtime sorts by
  /// centroid depth per view; planes that split nothing are still taken. A convex chain (which splits
  /// only the reflex triangles of a closed component) is laid out only below the budget and can pass it
  /// by its own splits. 0: no budget (the order exact); otherwise at least 1.
  double max_growth = 0.0;
  std::size_t max_fragments = 0;     ///< stop with BuildError past this many; 0 = 16 * input + 10^6
  std::size_t max_memory_bytes = 0;  ///< stop with BuildError when the build's arrays would pass this;
                                     ///< 0 = three quarters of the machine's physical memory
  bool exact_vertices = true;        ///< also return exact vertex coordinates (for the order checker)
  /// Called now and then with the phase name and the share of it done (0..1); may be empty.
  std::function<void(const char* phase, double fraction)> progress;
};

/// Named settings of the splitter (`lucent build --quality`): the trade of build time against growth.
/// docs/performance.md measures each on every mesh in data/meshes (lucent_build_bench --presets).
enum class Quality : uint8_t {
  Fast = 0,     ///< fewer candidates, a smaller sample, no free-plane search: faster, more fragments
  Default = 1,  ///< BuildOptions' own defaults
  Best = 2,     ///< subtrees tried several ways, free cuts preferred more: fewer fragments, a slower build
};
/// "fast", "default", "best".
const char* quality_name(Quality quality);
/// Parses a quality_name. Throws std::invalid_argument naming the accepted values.
Quality parse_quality(const std::string& name);
/// `base` with the splitter's settings (candidates, score_sample, point_candidates, split_weight,
/// free_cut, free_cut_inherit, free_search, free_search_budget, tries) set to the preset's; its other
/// fields (kernel, seed, threads, limits, ...) are kept. Quality::Default sets them to BuildOptions{}'s.
BuildOptions quality_preset(Quality quality, BuildOptions base = {});

/// The build could not finish (fragment limit exceeded, empty input, ...).
class BuildError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct BuildStats {
  std::size_t input_triangles = 0;     ///< translucent triangles entering the tree
  std::size_t dropped_degenerate = 0;  ///< removed at load (from Scene::stats)
  std::size_t opaque_triangles = 0;    ///< copied through, never in the tree
  std::size_t polygons = 0;            ///< convex fragments before triangulation
  std::size_t fragments = 0;           ///< output translucent triangles
  std::size_t splits = 0;              ///< polygons cut in two
  std::size_t tjunction_vertices = 0;  ///< vertices inserted into neighbours' edges
  std::size_t nodes = 0;
  std::size_t depth = 0;
  /// Exact side-of-plane predicates evaluated (on what the floating-point filter left open).
  std::size_t side_tests = 0;
  /// Floating-point side tests of vertices scoring candidate splitters (the parallel part), one per
  /// sampled vertex and candidate; those the filter could not decide are also in side_tests.
  std::size_t scoring_side_tests = 0;
  /// Nodes whose scoring sample held every fragment, where the winner's sampled counts (front, back,
  /// spanning, on the plane) were checked against the node's exact classification, and how many of
  /// them differed (a bug if any: the sampled tests make the decisions classification makes); also
  /// the nodes that took a plane the free-plane search proposed, which must split nothing.
  std::size_t scoring_checked = 0, scoring_mismatches = 0;
  /// Predicates on constructed vertices (and comparisons) that the interval filter could not decide, so
  /// rationals decided them. Sides of input points go to an adaptive exact orient3d (Shewchuk) whose
  /// own fallbacks are not counted here.
  std::size_t exact_fallbacks = 0;
  std::size_t convex_shells = 0;           ///< closed components laid out whole as a chain (convex shells)
  std::size_t convex_shell_triangles = 0;  ///< input triangles (or pieces of them) laid out by those chains
  std::size_t separating_planes = 0;       ///< splitting planes through three input points between objects
  std::size_t point_planes = 0;  ///< splitting planes through a fragment's edge or diagonal and a point
  /// Free cuts handed down from a parent's scoring (BuildOptions::free_cut_inherit): how many a node
  /// tested on its sample (one pass each), and how many nodes took one unscored.
  std::size_t inherited_free_cuts_tried = 0, inherited_free_cuts = 0;
  /// The free-plane search (BuildOptions::free_search): fragments tested against a plane, and nodes
  /// whose winner was a free plane that only the search had proposed.
  std::size_t free_search_tests = 0, searched_free_cuts = 0;
  /// splits_by_node_size[b]: the splits made at nodes that received [2^b, 2^(b+1)) fragments (where in
  /// the tree the growth comes from: near the root, cuts across everything; near the leaves, local).
  std::vector<std::size_t> splits_by_node_size;
  /// BuildOptions::tries: the ways each subtree was built (1 when no subtree made a vertex in the first
  /// way: none could do better), the subtrees built that way, and the vertices their chosen ways made
  /// fewer than their first ways.
  std::size_t tries = 1, tried_subtrees = 0, tried_vertices_saved = 0;
  void add_node_splits(std::size_t node_fragments, std::size_t count) {
    if (count == 0) return;
    std::size_t b = 0;
    while (b < 63 && (std::size_t(2) << b) <= node_fragments) ++b;
    if (splits_by_node_size.size() <= b) splits_by_node_size.resize(b + 1, 0);
    splits_by_node_size[b] += count;
  }
  double seconds = 0.0;
  /// The same time by phase: input (gather, weld), planes (coplanar merge), tree, tjunctions (unique
  /// vertices along lines, T-junction repair), output (triangulation, attributes, layout).
  double input_seconds = 0.0, planes_seconds = 0.0, tree_seconds = 0.0, tjunction_seconds = 0.0,
         output_seconds = 0.0;
  /// Of tree_seconds, the wall time spent choosing the splitters (scoring candidate planes, in parallel
  /// on a level's nodes); the rest of the tree is classification, splitting, chains and separating planes.
  double scoring_seconds = 0.0;
  /// BuildOptions::tries: the trials (the tried subtrees built from a copy of the top, one per way) but
  /// the one kept, if one is kept as the build; the top and the final subtrees are in tree_seconds.
  double tries_seconds = 0.0;
  /// The split budget (BuildOptions::max_growth): leaves left unresolved, and the output triangles in
  /// them (their order is by centroid depth, not exact).
  std::size_t unresolved_nodes = 0, unresolved_triangles = 0;
  double growth() const { return input_triangles ? double(fragments) / double(input_triangles) : 0.0; }
};

/// Exact coordinates of a point set (input doubles, or the builder's constructed vertices), kept
/// opaque so that no CGAL type appears here.
class ExactPoints {
 public:
  struct Impl;
  ExactPoints();
  explicit ExactPoints(std::shared_ptr<const Impl> impl);
  /// Points given exactly by doubles.
  static ExactPoints from_doubles(const std::vector<glm::dvec3>& points);
  std::size_t size() const;
  /// Double approximation (within one rounding of the exact point).
  glm::dvec3 approx(std::size_t i) const;
  const Impl& impl() const { return *impl_; }

 private:
  std::shared_ptr<const Impl> impl_;
};

struct BuildResult {
  BspModel model;
  BuildStats stats;
  ExactPoints exact_vertices;  ///< exact world position of each model vertex
};

/// Builds the BSP of the scene's translucent objects. Throws BuildError.
BuildResult build_bsp(const Scene& scene, const BuildOptions& options = {});

/// The scene as a BspModel without a tree: translucent triangles in submission order (object by object),
/// then the opaque ones; the same vertex layout and origin as build_bsp uses. For the reference render
/// and the baseline sorts, which work on the unsplit input.
BspModel flat_model(const Scene& scene);

using Triangle = std::array<uint32_t, 3>;

/// Number of triangles whose three points are exactly collinear (zero area).
std::size_t count_zero_area(const ExactPoints& points, const std::vector<Triangle>& triangles);

struct OrderCheckStats {
  std::size_t pairs_tested = 0;  ///< pairs that passed the conservative broad phase
  std::size_t violations = 0;
};

/// Counts pairs (i, j), i drawn before j, such that some ray from `eye` meets j behind i at points of
/// positive-area overlap. Exact. Triangles that the eye sees edge-on occlude nothing.
OrderCheckStats count_order_violations(const ExactPoints& points, const std::vector<Triangle>& draw_order,
                                       const glm::dvec3& eye);

/// Same, and lists the violating pairs as draw positions (a, b), a < b: draw_order[a] occludes
/// draw_order[b] but is drawn first. Sorted ascending; `violating_pairs` is overwritten (may be null).
/// Both overloads throw std::invalid_argument for a vertex index out of range or a non-finite eye.
OrderCheckStats count_order_violations(const ExactPoints& points, const std::vector<Triangle>& draw_order,
                                       const glm::dvec3& eye,
                                       std::vector<std::pair<uint32_t, uint32_t>>* violating_pairs);

}  // namespace lucent
