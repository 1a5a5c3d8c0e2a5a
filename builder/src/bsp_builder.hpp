// The exact BSP builder's declarations, shared by its translation units (private to lucent_build).
// bsp_build.cpp's opening comment is the overview. The builder is made of parts, each with its own
// state and only the others' state it needs, passed in:
//  - Fragments: the input (welded points, triangles, merged planes in the exact kernel) and the
//    fragments cut from it, with the exact operations on them (classify, split); bsp_build.cpp.
//  - Tree and Worklist: the nodes made so far, and the nodes still to build; bsp_build.cpp.
//  - Components and ConvexShells: the input's connected components (whole-component moves, the
//    separating planes between them) and closed convex components laid out as chains;
//    convex_shells.cpp (SeparatingPlanes in bsp_build.cpp).
//  - Splitter: choosing a node's plane (sampling, scoring, the free-plane search), read-only on the
//    fragments, with per-thread scratch; bsp_splitter.cpp.
//  - Output: T-junction repair, triangulation and the model; bsp_output.cpp.
//  - Builder: the phases in order, the level-by-level growth of the tree and the limits;
//    bsp_build.cpp.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "build_common.hpp"
#include "exact_kernel.hpp"
#include "float_scoring.hpp"
#include "huge_pages.hpp"
#include "lucent/build.hpp"
#include "robust_orient3d.hpp"

namespace lucent::bsp {

using exact::Kernel;
using exact::VertexDef;
using exact::VertexKind;

// An edge label is either an input edge of the fragment's triangle (kInputEdge | k, edge from corner k
// to corner k+1) or the id of the plane that cut it.
constexpr uint32_t kInputEdge = 0x80000000u;
constexpr uint32_t kNone = 0xffffffffu;

// Exact orientation of four doubles: the sign of ((b - a) x (c - a)) . (d - a), +1 when d is on the
// side the normal points to (Shewchuk's filtered predicate with an exact expansion fallback; exact for
// coordinates that are 0 or in [2^-300, 2^300], which the builder enforces for input points).
inline int orient(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& d) {
  if (d == a || d == b || d == c) return 0;  // zero by construction; the filter would not see it
  return detail::orient3d_sign(&a[0], &b[0], &c[0], &d[0]);
}

// A computed point (an average) moved into the exact range of orient(): components below 2^-300 in
// magnitude become 0. Any double point will do where one is used, it only has to pass exact tests.
inline glm::dvec3 in_exact_range(glm::dvec3 p) {
  for (int k = 0; k < 3; ++k)
    if (!detail::in_exact_range(p[k])) p[k] = 0.0;
  return p;
}

struct InputTriangle {
  uint32_t object = 0;
  uint32_t source = 0;     // submission order among translucent triangles
  uint32_t mesh_tri = 0;   // index in the object's mesh
  uint32_t point[3] = {};  // welded point ids
  uint32_t attr[3] = {};   // vertex ids in the object's mesh (attributes)
  uint32_t plane = 0;      // canonical support plane id
};

using detail::mix;
using detail::Placement;
using detail::placement_of;

// Open addressing with linear probing for the builder's big tables (10^6 entries and more): two flat
// arrays instead of a heap node per entry. Values are ids (never kNone); nothing is erased.
template <class Key, class Hash>
class FlatMap {
 public:
  explicit FlatMap(std::size_t expected = 0) { reserve(expected); }
  void reserve(std::size_t n) {
    std::size_t capacity = 16;
    while (capacity < 2 * n) capacity *= 2;
    if (capacity > values_.size()) rehash(capacity);
  }
  /// The value stored for key; stores `value` first when there is none.
  uint32_t insert(const Key& key, uint32_t value) {
    if (2 * (size_ + 1) > values_.size()) rehash(2 * values_.size());
    std::size_t i = Hash()(key) & mask_;
    while (values_[i] != kNone) {
      if (keys_[i] == key) return values_[i];
      i = (i + 1) & mask_;
    }
    keys_[i] = key;
    values_[i] = value;
    ++size_;
    return value;
  }
  /// The value stored for key, or kNone.
  uint32_t find(const Key& key) const {
    for (std::size_t i = Hash()(key) & mask_; values_[i] != kNone; i = (i + 1) & mask_)
      if (keys_[i] == key) return values_[i];
    return kNone;
  }
  std::size_t bytes() const { return values_.capacity() * (sizeof(Key) + sizeof(uint32_t)); }

 private:
  void rehash(std::size_t capacity) {
    detail::BigVector<Key> keys(capacity);
    detail::BigVector<uint32_t> values(capacity, kNone);
    mask_ = capacity - 1;
    for (std::size_t j = 0; j < values_.size(); ++j) {
      if (values_[j] == kNone) continue;
      std::size_t i = Hash()(keys_[j]) & mask_;
      while (values[i] != kNone) i = (i + 1) & mask_;
      keys[i] = keys_[j];
      values[i] = values_[j];
    }
    keys_.swap(keys);
    values_.swap(values);
  }
  detail::BigVector<Key> keys_;
  detail::BigVector<uint32_t> values_;
  std::size_t mask_ = 0, size_ = 0;
};

struct U64Hash {
  std::size_t operator()(uint64_t x) const { return mix(x); }
};

// Two words: vertex definitions and output vertex keys.
struct Key128 {
  uint64_t hi = 0, lo = 0;
  bool operator==(const Key128& o) const { return hi == o.hi && lo == o.lo; }
};
struct Key128Hash {
  std::size_t operator()(const Key128& k) const { return mix(k.hi ^ mix(k.lo)); }
};
inline Key128 def_key(const VertexDef& v) {
  return {uint64_t(v.kind) << 32 | v.a, uint64_t(v.b) << 32 | v.c};
}

// Polygons live in flat arrays: polygon i owns vertex/label entries [first, first + count).
struct PolygonStore {
  struct Polygon {
    uint32_t tri;
    uint32_t first;
    uint32_t count;
  };
  detail::BigVector<Polygon> polygons;
  detail::BigVector<uint32_t> vertex;  // geometric vertex ids
  detail::BigVector<uint32_t> label;   // label of the edge from vertex i to vertex i+1

  uint32_t add(uint32_t tri, const uint32_t* v, const uint32_t* l, uint32_t count) {
    polygons.push_back({tri, static_cast<uint32_t>(vertex.size()), count});
    vertex.insert(vertex.end(), v, v + count);
    label.insert(label.end(), l, l + count);
    return static_cast<uint32_t>(polygons.size() - 1);
  }
};

// The input and the fragments the tree cuts from it: the welded points, the input triangles and their
// merged support planes (in the exact kernel), the vertex definitions (each interned once) and the
// polygon store; with the exact operations on fragments. Every side test of the builder is made here
// or by the kernel, on input doubles.
class Fragments {
 public:
  Fragments() = default;
  // A copy for a trial (TryPlan) has a kernel of its own, over its own points.
  Fragments(const Fragments& other);
  Fragments& operator=(const Fragments&) = delete;

  std::vector<glm::dvec3> points;
  detail::BigVector<InputTriangle> tris;
  std::unique_ptr<Kernel> kernel;
  detail::BigVector<VertexDef> defs;
  PolygonStore store;
  exact::KernelStats stats;  // side tests of classify() in the builder's own thread

  /// The support plane of polygon `poly`'s input triangle.
  uint32_t plane_of(uint32_t poly) const { return tris[store.polygons[poly].tri].plane; }
  /// The id of the vertex with that definition, made when new.
  uint32_t intern(const VertexDef& def);
  /// The vertex's position, rounded (Kernel::position, computed when the vertex is made: the
  /// splitter's scoring reads it from several threads).
  const glm::dvec3& position_of(uint32_t vertex) const { return positions_[vertex]; }
  /// A bound on |position_of(vertex) - exact vertex| per coordinate (0 for an input point).
  double position_error_of(uint32_t vertex) const { return position_errors_[vertex]; }
  /// Starts loading what the scoring sample reads of polygon `poly` at `distance` (0: its place in
  /// the store, 1: its vertex ids, 2: its vertices), so that gathering a node's scattered polygons
  /// waits less on memory.
  void prefetch(uint32_t poly, int distance) const {
    const PolygonStore::Polygon& P = store.polygons[poly];
    if (distance == 0) {
      __builtin_prefetch(&P);
    } else if (distance == 1) {
      __builtin_prefetch(&store.vertex[P.first]);
    } else {
      for (uint32_t k = 0; k < P.count; ++k) {
        const uint32_t v = store.vertex[P.first + k];
        __builtin_prefetch(&defs[v]);
        __builtin_prefetch(&positions_[v]);
        __builtin_prefetch(&position_errors_[v]);
      }
    }
  }
  /// The floating-point filters (float_scoring.hpp) of the kernel's planes added since the last call:
  /// side tests against a plane without one go to the kernel alone (the same sides, more slowly).
  void add_plane_filters();
  /// The plane's filter, null where add_plane_filters has not made it yet.
  const detail::ScoringPlane* plane_filter(uint32_t plane) const {
    return plane < plane_filters_.size() ? &plane_filters_[plane] : nullptr;
  }
  /// The polygon against `plane`, with each vertex's side in `sides` (for split()).
  Placement classify(uint32_t poly, uint32_t plane, std::vector<int>& sides);
  /// The same placement without the sides, read-only (a level's polygons are placed in parallel).
  Placement place(uint32_t poly, uint32_t plane, exact::KernelStats& side_stats) const;
  /// Cuts a spanning polygon in two by the sides classify() found.
  void split(uint32_t poly, uint32_t plane, const std::vector<int>& sides, uint32_t* front, uint32_t* back);
  unsigned vertex_sides(uint32_t poly, uint32_t plane, exact::KernelStats& stats,
                        std::vector<int>* sides) const;
  bool spans(uint32_t poly, uint32_t plane, exact::KernelStats& stats) const;
  std::size_t splits() const { return splits_; }
  /// Fragments in the tree: one per input triangle, one more per split.
  std::size_t live() const { return tris.size() + splits_; }
  /// Bytes held: the store counted at its next doubling, vertices, planes, points, triangles.
  std::size_t bytes() const;
  /// Frees what only the tree needs (the definitions' index, the plane filters, the error bounds), for
  /// the output phases, which read definitions, positions and the store but make no vertex.
  void release_tree_state();

 private:
  uint32_t vertex_on_edge(uint32_t tri, uint32_t label, uint32_t plane);

  detail::BigVector<glm::dvec3> positions_;  // per vertex, kernel->position
  detail::BigVector<double> position_errors_;
  std::vector<detail::ScoringPlane> plane_filters_;  // per plane (add_plane_filters)
  FlatMap<Key128, Key128Hash> def_ids_;              // vertices on edges and of three planes
  detail::BigVector<uint32_t> input_vertex_;         // input point -> its vertex, kNone until used
  std::vector<uint32_t> split_scratch_[4];
  std::size_t splits_ = 0;
};

struct BuildNode {
  uint32_t plane = 0;
  int32_t front = kNoChild;
  int32_t back = kNoChild;
  uint32_t first = 0,
           count = 0;  // the polygons coplanar with the plane: Tree::node_polys[first, first + count)
  // A leaf left by the split budget (BuildOptions::max_growth): its polygons are all those that
  // reached it, not coplanar; the plane is its first polygon's support plane.
  bool unresolved = false;
};

// The tree as built so far: nodes in the order made. Polygons join the newest node only, so each
// node's polygons are contiguous in node_polys.
struct Tree {
  detail::BigVector<BuildNode> nodes;
  detail::BigVector<uint32_t> node_polys;
  int32_t root = kNoChild;
  std::size_t placed = 0;  // fragments stored at a node
  std::size_t depth = 0;   // of the deepest node

  int32_t add_node(int32_t parent, bool front_side, std::size_t depth, uint32_t plane);
  void add_to_node(int32_t id, uint32_t poly) {
    node_polys.push_back(poly);
    ++nodes[id].count;
  }
  std::size_t bytes() const {
    return nodes.capacity() * sizeof(BuildNode) + node_polys.capacity() * sizeof(uint32_t);
  }
};

// A plane a node may take: a support plane, or (plane == kNone) the plane through three input points.
struct PlaneChoice {
  uint32_t plane = kNone;
  std::array<uint32_t, 3> points{kNone, kNone, kNone};
  bool operator==(const PlaneChoice& o) const { return plane == o.plane && points == o.points; }
};

// What the free-plane search knows of a support plane at a node: `poly` spans it (so it is not free
// while poly is in the node), or poly == kNone: no fragment of the node spans it (nor, then, of any node
// below: a piece of a fragment that does not span a plane does not span it either).
struct Witness {
  uint32_t plane = kNone;
  uint32_t poly = kNone;
};

// A node still to build: the polygons that reach it and where it hangs.
struct Work {
  int32_t parent;
  bool front_side;
  std::vector<uint32_t> polys;
  std::size_t depth;
  // Free cuts its parent's scoring found besides the one it took, best first: tried before scoring.
  std::vector<PlaneChoice> free_cuts;
  std::vector<Witness> witnesses;  // the parent's (SplitterChoice::witnesses)
  // Where it hangs, as a hash of the way down from the root (which child at each node): unlike a node
  // id, it does not depend on how the other subtrees were built. Seeds come from it under a TryPlan.
  uint64_t path = 1;
  // Under a TryPlan, the tried subtree it is in (TryPlan::roots), or kNone above those.
  uint32_t tried = kNone;
};

// BuildOptions::tries: every subtree whose root receives fewer than this many fragments is built
// several ways and keeps its best (measured: docs/performance.md, "Subtrees built several ways").
constexpr std::size_t kTryBelow = 256;

// A build with BuildOptions::tries > 1 builds the top of the tree once: the nodes above the tried
// subtrees, each tried subtree's root left for later (Builder::build_top). Each trial is a copy of that
// builder that builds the tried subtrees with the trial's seed and records the vertices each subtree
// made; the top then builds them itself, each with the seed of the trial in which it made the fewest
// (on a closed mesh, growth is 1 + 2 new vertices / input triangles). Every trial starts from the same
// state, so each tried subtree receives the same fragments in every trial and in the final build, and
// a root's number (the order the top made it in) names it in all of them.
struct TryPlan {
  uint32_t trial = kNone;         // the trial being run, or kNone in the top and the final build
  uint32_t roots = 0;             // tried subtrees made so far
  std::vector<std::size_t> made;  // a trial: vertices made per root
  std::vector<uint32_t> chosen;   // the final build: the trial per root
  uint64_t seed(uint64_t base, uint32_t tried) const {
    uint32_t t = trial;
    if (tried == kNone)
      t = 0;
    else if (t == kNone)
      t = tried < chosen.size() ? chosen[tried] : 0;
    return t == 0 ? base : mix(base ^ mix(t));
  }
};

// The nodes still to build, a level at a time, and (under a TryPlan) the tried subtrees they are in.
class Worklist {
 public:
  explicit Worklist(TryPlan* plan) : plan_(plan) {}
  /// A trial's copy records into its own plan.
  void set_plan(TryPlan* plan) { plan_ = plan; }
  bool empty() const { return next_.empty(); }
  /// The root, with every polygon.
  void push_root(std::vector<uint32_t> polys);
  /// A child of node `id` (made for `parent`) that receives `polys`; `which` tells it from the node's
  /// other children. Returns it, for the caller to hand it what the parent knows.
  Work& push_child(const Work& parent, int32_t id, bool front_side, std::vector<uint32_t> polys,
                   std::size_t depth, uint64_t which);
  /// The next level; with defer_tried, the tried subtrees' roots go to the deferred ones instead.
  std::vector<Work> take_level(bool defer_tried);
  /// The deferred roots become the next level (build_subtrees).
  void resume_deferred();
  bool has_deferred() const { return !deferred_.empty(); }
  /// A tried subtree made `count` more vertices (a trial records them).
  void record_made(uint32_t tried, std::size_t count) {
    if (tried != kNone && plan_->trial != kNone) plan_->made[tried] += count;
  }
  /// The seed of a node's splitter: its place in the tree (parent and side), or under a TryPlan its
  /// path, with the trial's seed in a tried subtree.
  uint64_t seed(const Work& w, uint64_t base) const;

 private:
  // The root of a tried subtree: the first node on its way down with fewer than kTryBelow fragments.
  void mark_tried(Work& w);
  TryPlan* plan_ = nullptr;
  std::vector<Work> next_;
  std::vector<Work> deferred_;  // take_level(true): the tried subtrees' roots, in order made
};

// What processing a node changes beyond the part doing it.
struct BuildContext {
  Fragments& fragments;
  Tree& tree;
  Worklist& todo;
  BuildStats& stats;
};

// A connected component of the input (triangles sharing points), a candidate convex shell.
struct Component {
  uint32_t first = 0, count = 0;  // its triangles (Components::tris), ascending
  glm::dvec3 center{0.0};
  double radius = 0.0;       // proven: every point of the component is within radius of center
  uint32_t extreme[6] = {};  // points of smallest and largest x, y, z (the first such point)
  bool eligible = true;      // not yet split, certificate not yet failed
  int8_t certified = -1;     // the convex-shell certificate: -1 not tried yet, 0 failed, 1 holds
};

// The input's connected components (convex_shells.cpp), and per node which of them have polygons
// there: a component proven on one side of a node's plane moves there whole, unclassified.
class Components {
 public:
  void find(const Fragments& f);
  std::size_t size() const { return components_.size(); }
  const Component& operator[](uint32_t c) const { return components_[c]; }
  Component& operator[](uint32_t c) { return components_[c]; }
  const std::vector<Component>& all() const { return components_; }
  uint32_t of(uint32_t tri) const { return component_of_[tri]; }
  const uint32_t* tris(const Component& c) const { return component_tris_.data() + c.first; }
  /// Components still candidate convex shells.
  std::size_t eligible() const { return eligible_; }
  void retire(uint32_t c);

  /// Per node: which components have polygons among `polys` (touched()), and how many (here()).
  void group(const Fragments& f, const std::vector<uint32_t>& polys);
  const std::vector<uint32_t>& touched() const { return touched_; }
  uint32_t here(uint32_t c) const { return count_[c]; }
  /// After group(): the components of four or more polygons at the node (of several there) whose ball
  /// is proven strictly on one side of `plane`; false when none is.
  bool sort_wholes(const Kernel& kernel, uint32_t plane);
  /// After sort_wholes(): the side (+1, -1) polygon `poly` moves to with its component, or 0.
  int8_t whole_side(const Fragments& f, uint32_t poly) const { return side_[of(f.store.polygons[poly].tri)]; }
  std::size_t bytes() const {
    return components_.capacity() * sizeof(Component) +
           (component_of_.capacity() + component_tris_.capacity()) * sizeof(uint32_t);
  }
  void release() { *this = Components(); }

 private:
  void bound(const Fragments& f, Component& c) const;
  detail::BigVector<uint32_t> component_of_;    // per input triangle
  detail::BigVector<uint32_t> component_tris_;  // input triangles grouped by component
  std::vector<Component> components_;
  std::size_t eligible_ = 0;
  std::vector<uint32_t> count_;    // per component: its polygons at the node grouped last, else 0
  std::vector<int8_t> side_;       // per component: its whole side at the node, or 0
  std::vector<uint32_t> touched_;  // components with polygons at the node grouped last
};

// Planes between components (bsp_build.cpp): x = c (or y, z) through three input points, where c is
// a component's extreme coordinate that no component at the node reaches across.
class SeparatingPlanes {
 public:
  /// After Components::group() with more than one component: the most balanced such plane, registered
  /// in the kernel; kNone if there is none.
  uint32_t find(const Components& components, Fragments& f, BuildStats& stats);

 private:
  const uint32_t* points_at(const Components& components, const Fragments& f, int axis, double c);
  struct Level {
    uint32_t point[3] = {};
    uint32_t count = 0;
  };
  FlatMap<Key128, Key128Hash> level_ids_;  // (axis, coordinate) -> levels_
  std::vector<Level> levels_;
};

// The certificate of a convex shell (see ConvexShells::certify): its surface after the edge flips that
// make it convex is the boundary of a convex body K whose vertices are exactly the component's points.
struct ConvexShell {
  glm::dvec3 inside{0.0};                // a point strictly inside K
  std::vector<uint32_t> hull_tris;       // input triangles that are faces of K's boundary, ascending
  std::vector<uint32_t> reflex_tris;     // the others (flipped away; chords of K), ascending
  std::vector<uint32_t> points;          // K's vertices (point ids) by local id
  std::vector<uint32_t> adj_first, adj;  // edges of K's triangulated boundary, CSR over local ids
};

// Closed convex components laid out as chains (convex_shells.cpp): the certificates, computed once
// per component, and the chain layout at a node.
class ConvexShells {
 public:
  /// After Components::group(): lays the node out as a chain when it holds (pieces of) a certified
  /// shell and the rest is proven inside; pushes what is left below the chain. False: nothing was made.
  bool try_chain(Work& w, Components& components, BuildContext& at);
  /// The certificates are dropped once no tried subtree is left to build.
  void release() {
    cache_.clear();
    cache_.shrink_to_fit();
  }
  /// Everything, once the tree is built.
  void release_all() {
    release();
    detail::free_vector(point_local_);
    detail::free_vector(tri_poly_);
  }
  std::size_t bytes() const { return tri_poly_.capacity() * sizeof(uint32_t); }

 private:
  class Chain;   // one node's layout
  struct Ball {  // proven to hold every polygon at the node outside the shell
    glm::dvec3 center{0.0};
    double radius = 0.0;
    bool others = false;  // there are such polygons
  };
  uint32_t pick(const Components& components) const;
  Ball others_ball(uint32_t best, const std::vector<uint32_t>& polys, const Components& components,
                   Fragments& f);
  bool certify(const Components& components, const Fragments& f, uint32_t component, ConvexShell& shell);
  const ConvexShell* shell_of(Components& components, const Fragments& f, uint32_t component);
  void retire(Components& components, uint32_t component);

  // Certified shells not yet laid out (shared by a TryPlan's copies: a shell is not changed once made).
  std::vector<std::shared_ptr<const ConvexShell>> cache_;
  detail::BigVector<uint32_t> point_local_;  // scratch: point -> local vertex of the shell at hand, or kNone
  detail::BigVector<uint32_t> tri_poly_;     // scratch: input triangle -> its polygon at the node, or kNone
  double position_error_ = -1.0;             // bound on |position_of - exact| (distance), once needed
};
// A candidate plane's placements of a node's fragments (a sample's, when scoring), and its score.
struct PlaneCounts {
  std::size_t front = 0, back = 0, spans = 0, on = 0;
  // sides: bit 0 a vertex in front, bit 1 one behind (compares, not a branch or a table: front and
  // back alternate unpredictably from polygon to polygon).
  void add_sides(unsigned sides) {
    front += sides == 1;
    back += sides == 2;
    spans += sides == 3;
    on += sides == 0;
  }
  // The splitter's score (Splitter::choose), lower is better.
  static constexpr double kOnWeight = 4.0;
  double score(const BuildOptions& o) const {
    return o.split_weight * double(spans) + std::fabs(double(front) - double(back)) - kOnWeight * double(on) -
           (spans == 0 ? o.free_cut : 0.0);
  }
  bool operator==(const PlaneCounts& o) const {
    return front == o.front && back == o.back && spans == o.spans && on == o.on;
  }
};

// What Splitter::choose decided for a node.
struct SplitterChoice {
  uint32_t plane = kNone;  // a support plane, or kNone: the plane through `points` (three input points)
  std::array<uint32_t, 3> points{kNone, kNone, kNone};
  // When the winner is a free cut: the other free cuts scored, best first, for the children to try.
  std::vector<PlaneChoice> free_cuts;
  // The winner's counts when it was scored on a sample of every polygon (for the tree's check
  // against the classification), else empty.
  std::optional<PlaneCounts> whole;
  uint32_t inherited_tried = 0;  // the parent's free cuts tested here (one pass over the sample each)
  bool inherited = false;        // the winner is one of them, taken unscored
  // The free-plane search: what the node knows of its support planes, ascending by plane, for the
  // children; the fragments it tested; whether the winner is a free plane only the search proposed.
  std::vector<Witness> witnesses;
  std::size_t search_tests = 0;
  bool searched = false;
};

// Choosing a node's splitting plane (bsp_splitter.cpp): candidates scored on a sample of the node's
// fragments, read-only on them, so that the nodes of a level are scored in parallel, each thread with
// its own Scratch.
class Splitter {
 public:
  // An evenly strided sample of a node's polygons, scored against one candidate plane after another.
  // For the floating-point side tests (float_scoring.hpp: scoring_groups) each polygon's vertices are
  // laid out in groups of four lanes, the last group padded with copies of its first vertex, so that a
  // group's code holds whole polygons' sides: a triangle or quad is one group, one AVX2 step.
  struct Sample {
    std::vector<uint32_t> polys, first;  // vertices of polys[k]: first[k] to first[k + 1]
    std::vector<uint32_t> planes;        // per polygon, its support plane
    std::vector<uint32_t> sorted_planes;
    std::size_t most_coplanar = 0;       // the most polygons of one support plane
    std::vector<uint32_t> vertices;      // the vertices' ids, polygon after polygon
    std::vector<uint32_t> inputs;        // per vertex, its input point, kNone for a cut vertex
    std::vector<uint32_t> group_first;   // groups of polys[k]: group_first[k] to group_first[k + 1]
    std::vector<double> x, y, z, error;  // per lane, its vertex's position and error bound (position_of)
    std::vector<uint32_t> lane_vertex;   // per lane, its vertex (an index of `vertices`), kNone for padding
    std::vector<uint8_t> codes;          // per group of a block, its code for the candidate being scored
    void clear();
  };
  // Per thread: what scoring needs to write.
  struct Scratch {
    exact::KernelStats stats;          // exact side tests (the draws' checks, the free-plane search)
    std::size_t scoring_tests = 0;     // floating-point side tests (BuildStats::scoring_side_tests)
    std::vector<uint32_t> candidates;  // support planes
    // The point planes drawn at a node (sorted triples): an open-addressing set with room for twice
    // the draws, a power of two of slots.
    std::vector<std::array<uint32_t, 3>> tried;
    void clear_tried(std::size_t draws) {
      std::size_t slots = 16;
      while (slots < 2 * draws) slots *= 2;
      tried.assign(slots, {kNone, kNone, kNone});
    }
    // Inserts `key` (no kNone in it); false when it was in already.
    bool insert_tried(const std::array<uint32_t, 3>& key) {
      const std::size_t mask = tried.size() - 1;
      for (std::size_t i = mix(uint64_t(key[0]) << 32 ^ uint64_t(key[1]) << 16 ^ key[2]) & mask;;
           i = (i + 1) & mask) {
        if (tried[i] == key) return false;
        if (tried[i][0] == kNone) {
          tried[i] = key;
          return true;
        }
      }
    }
    struct Shortlisted {
      double score;
      std::array<uint32_t, 3> key, points;
    };
    std::vector<Shortlisted> shortlist;
    std::vector<double> shortlist_scores;
    std::vector<std::pair<double, PlaneChoice>> free_found;  // free cuts scored, in scoring order
    Sample full, coarse;                                     // the scoring samples (see sample())
    // The free-plane search: per polygon and per plane, the stamp of the last node it was in.
    std::vector<uint32_t> in_node, plane_mark;
    uint32_t stamp = 0;
    uint32_t next_stamp() {  // a stamp no entry holds yet
      if (++stamp == 0) {
        std::fill(in_node.begin(), in_node.end(), 0u);
        std::fill(plane_mark.begin(), plane_mark.end(), 0u);
        stamp = 1;
      }
      return stamp;
    }
    std::vector<std::pair<uint32_t, uint32_t>> planes;  // (plane, place of its first polygon)
    std::vector<uint32_t> free_planes;
  };

  Splitter(const Fragments& fragments, const BuildOptions& options)
      : f_(fragments), options_(options), variant_(detail::order_kernel()) {}
  /// The plane of the node `work` (its polygons, its parent's free cuts and witnesses), into `out`.
  void choose(const Work& work, uint64_t seed, Scratch& local, SplitterChoice& out) const;

 private:
  class Node;  // one node's choice
  void sample(const std::vector<uint32_t>& polys, std::size_t step, Sample& s) const;
  void subsample(const Sample& from, std::size_t step, Sample& s) const;
  static void finish_sample(Sample& s);
  struct Cutoff {
    double stop;         // drop the candidate once its score cannot be below this
    std::size_t on_max;  // sampled polygons that can lie on it, at most
  };
  template <class Exact, class Coplanar>
  std::optional<PlaneCounts> count_sample(Sample& s, const detail::ScoringPlane& plane, Exact&& exact,
                                          Coplanar&& coplanar, const Cutoff& cutoff, Scratch& local) const;
  std::optional<PlaneCounts> count_support_plane(Sample& on, uint32_t plane, double stop,
                                                 Scratch& local) const;
  // The plane through `through`, with its filter (scoring_plane) when the caller has it.
  std::optional<PlaneCounts> count_point_plane(Sample& on, const std::array<uint32_t, 3>& through,
                                               const detail::ScoringPlane& plane, double stop,
                                               Scratch& local) const;
  std::optional<PlaneCounts> count_point_plane(Sample& on, const std::array<uint32_t, 3>& through,
                                               double stop, Scratch& local) const {
    return count_point_plane(on, through, scoring_plane(through), stop, local);
  }
  detail::ScoringPlane scoring_plane(const std::array<uint32_t, 3>& through) const;
  void search_free_planes(const std::vector<uint32_t>& polys, uint64_t seed, Scratch& local,
                          const std::vector<Witness>& inherited, SplitterChoice& out) const;
  void keep_witnesses(const std::vector<uint32_t>& polys, Scratch& local,
                      const std::vector<Witness>& inherited, std::vector<Witness>& kept) const;

  const Fragments& f_;
  const BuildOptions& options_;
  const detail::OrderKernel variant_;  // of the floating-point side tests
};

// Phases 3 and 4 (bsp_output.cpp): the tree's polygons with unique vertices along every line and
// T-junctions repaired, then triangulated into the model.
class Output {
 public:
  using Progress = std::function<void(const char* phase, double fraction)>;
  Output(const Scene& scene, Fragments& fragments, const Tree& tree, BuildStats& stats)
      : scene_(scene), f_(fragments), tree_(tree), stats_(stats) {}
  void repair_tjunctions();
  void emit_model(BuildResult& result, bool exact_vertices, const Progress& progress);

 private:
  struct Vertices;  // emit_model's output vertices
  uint64_t line_key(uint32_t tri, uint32_t label) const;
  void collect_lines();
  bool merge_equal_vertices();
  void rewrite_polygons();
  uint32_t output_vertex(Vertices& out, uint32_t tri, uint32_t g);
  std::vector<std::vector<uint32_t>> vertex_planes(const std::vector<uint32_t>& geom) const;

  const Scene& scene_;
  Fragments& f_;
  const Tree& tree_;
  BuildStats& stats_;
  // The lines of the node polygons' edges: per edge (node polygons in node order, edges in order) its
  // line, per line its vertices (CSR: line_vertex_[line_first_[l], + line_size_[l])), sorted along it
  // once merged.
  std::vector<uint32_t> edge_line_, line_first_, line_vertex_, line_size_;
  // Final polygons after T-junction repair: polygon k has input triangle final_tri_[k] and vertices
  // (with the line of the edge from each) final_vertex_/final_line_[final_first_[k], final_first_[k+1]);
  // node n owns polygons [final_node_first_[n], final_node_first_[n + 1]).
  detail::BigVector<uint32_t> final_node_first_, final_tri_, final_first_, final_vertex_, final_line_;
  detail::BigVector<uint32_t> merged_into_;  // union-find result: vertex -> canonical vertex
};

// The phases in order (bsp_build.cpp): input, planes, the tree level by level (convex chains,
// separating planes, scored splitters, classification), then Output.
class Builder {
 public:
  using Progress = std::function<void(const char* phase, double fraction)>;
  Builder(const Scene& scene, const BuildOptions& options, TryPlan* plan = nullptr)
      : scene_(scene), options_(options), progress_(options.progress), todo_(plan) {}
  /// A copy of `top` after build_top(), for a trial (plan->trial, vertices made per root in plan->made),
  /// reporting its tree's progress to `progress`.
  Builder(const Builder& top, TryPlan* plan, Progress progress);

  BuildResult run();
  /// Under a TryPlan: the input and the tree down to the tried subtrees' roots.
  void build_top();
  /// After build_top() (on the builder itself or a copy): the tried subtrees.
  void build_subtrees();
  /// After the tree: T-junctions and the model.
  BuildResult finish();

 private:
  Builder(const Builder&) = default;  // for the trials' constructor (Fragments' copy has its own kernel)
  struct Item;                        // a node of the level being built
  struct Threads;                     // where a level's splitters are scored
  void prepare();
  void gather_input();
  void set_limits();
  void merge_coplanar_planes();
  void start_tree();
  // The levels on the worklist, down to the leaves; with defer_tried, the tried subtrees' roots are
  // deferred instead (build_top).
  void grow_tree(bool defer_tried = false);
  void chains_and_separators(std::vector<Work>& level, std::vector<Item>& items);
  void score_splitters(std::vector<Item>& items, Threads& threads);
  void register_point_planes(std::vector<Item>& items);
  void place_polygons(std::vector<Item>& items, Threads& threads);
  void build_node(Item& item, std::vector<int>& sides);
  // The split budget (BuildOptions::max_growth): whether `more` new fragments pass it, and the leaf
  // that holds a node's polygons unsplit when they would.
  bool over_budget(std::size_t more) const {
    return options_.max_growth > 0 &&
           double(fragments_.live() + more) > options_.max_growth * double(fragments_.tris.size());
  }
  void make_unresolved(Work& w);
  void check_scoring(const SplitterChoice& choice, const BuildNode& node, std::size_t on_before,
                     std::size_t spans, std::size_t front, std::size_t back);
  // The time since the last lap, added to `seconds`.
  void lap(double& seconds);
  void check_limits();
  std::size_t memory_estimate() const;
  int workers() const;  // the threads a parallel level runs on: options.threads, at most one per core
  void progress(const char* phase, double fraction) const {
    if (progress_) progress_(phase, fraction);
  }

  const Scene& scene_;
  const BuildOptions& options_;
  Progress progress_;
  std::chrono::steady_clock::time_point start_, lap_;
  Fragments fragments_;
  Tree tree_;
  Worklist todo_;
  Components components_;
  SeparatingPlanes separating_;
  ConvexShells shells_;
  std::size_t next_report_ = 0;  // the placed fragments at which the tree's progress is reported next
  std::size_t max_fragments_ = 0;
  std::size_t max_memory_ = 0;
  std::size_t checked_capacity_ = 0;  // the polygon store's capacity at the last check_limits
  BuildStats stats_;
};

BuildResult build_tried(const Scene& scene, const BuildOptions& options);

}  // namespace lucent::bsp
