// Exact BSP construction over translucent triangles (an autopartition: every splitting plane is the
// support plane of an input triangle, except separating planes between objects, which pass through
// three input points). Fuchs, Kedem and Naylor, "On visible surface generation by a priori tree
// structures", SIGGRAPH 1980; splitter scoring after Naylor's "good trees" heuristics.
//
// Phases, each in order in this file:
//  1. Gather the translucent triangles, weld their positions exactly, and merge coplanar support planes
//     (exactly) so that every geometric plane has one id.
//  2. Build iteratively with an explicit stack. At each node, sample a bounded, deterministic set of
//     candidate planes, score each on a bounded sample of fragments (splits and balance), and classify
//     every fragment exactly against the winner: front, back, coplanar (stays in the node) or spanning
//     (cut into a front and a back part). Fragments are convex polygons whose vertices are defined from
//     the input (see exact_kernel.hpp) and whose edges remember the line they lie on. A connected
//     component whose ball is proven on one side moves there whole, unclassified; where the node
//     holds several, a plane between them that cuts none is preferred.
//     Convex shells (2a): when a node holds (pieces of) a closed component proven to be in convex
//     position and everything else is proven inside it, the component becomes one chain of nodes with
//     no pair classified, which turns nested shells from quadratic into linear work.
//  3. Make vertices unique along every line (exact comparisons) and repair T-junctions: a vertex that
//     lies strictly inside an edge of another fragment on the same line is inserted into it, so that
//     neighbouring fragments meet vertex to vertex and rasterisation leaves no crack.
//  4. Triangulate each polygon without zero-area triangles (ear clipping at strict corners; collinearity
//     is known from the edge lines, no geometry needed), interpolate attributes, lay the nodes out in
//     depth-first order with each node's triangles contiguous, and append the opaque objects.
#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iterator>
#include <numeric>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "build_common.hpp"
#include "exact_kernel.hpp"
#include "huge_pages.hpp"
#include "lucent/build.hpp"
#include "model_assembly.hpp"
#include "robust_orient3d.hpp"
#include "rounded_build.hpp"

namespace lucent {
namespace {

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
int orient(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& d) {
  if (d == a || d == b || d == c) return 0;  // zero by construction; the filter would not see it
  return detail::orient3d_sign(&a[0], &b[0], &c[0], &d[0]);
}

// A computed point (an average) moved into the exact range of orient(): components below 2^-300 in
// magnitude become 0. Any double point will do where one is used, it only has to pass exact tests.
glm::dvec3 in_exact_range(glm::dvec3 p) {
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
Key128 def_key(const VertexDef& v) {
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


struct BuildNode {
  uint32_t plane = 0;
  int32_t front = kNoChild;
  int32_t back = kNoChild;
  uint32_t first = 0, count = 0;  // the polygons coplanar with the plane: node_polys_[first, first + count)
};

// A connected component of the input (triangles sharing points), a candidate convex shell.
struct Component {
  uint32_t first = 0, count = 0;  // its triangles: component_tris_[first, first + count), ascending
  glm::dvec3 center{0.0};
  double radius = 0.0;   // proven: every point of the component is within radius of center
  uint32_t extreme[6] = {};  // points of smallest and largest x, y, z (the first such point)
  bool eligible = true;  // not yet split, certificate not yet failed
  int8_t certified = -1;  // the convex-shell certificate: -1 not tried yet, 0 failed, 1 holds
};

// The certificate of a convex shell (see certify_convex_shell): its surface after the edge flips that
// make it convex is the boundary of a convex body K whose vertices are exactly the component's points.
struct ConvexShell {
  glm::dvec3 inside{0.0};                // a point strictly inside K
  std::vector<uint32_t> hull_tris;       // input triangles that are faces of K's boundary, ascending
  std::vector<uint32_t> reflex_tris;     // the others (flipped away; chords of K), ascending
  std::vector<uint32_t> points;          // K's vertices (point ids) by local id
  std::vector<uint32_t> adj_first, adj;  // edges of K's triangulated boundary, CSR over local ids
};

// A plane a node may take: a support plane, or (plane == kNone) the plane through three input points.
struct PlaneChoice {
  uint32_t plane = kNone;
  std::array<uint32_t, 3> points{kNone, kNone, kNone};
  bool operator==(const PlaneChoice& o) const { return plane == o.plane && points == o.points; }
};

// A node still to build: the polygons that reach it and where it hangs.
struct Work {
  int32_t parent;
  bool front_side;
  std::vector<uint32_t> polys;
  std::size_t depth;
  // Free cuts its parent's scoring found besides the one it took, best first: tried before scoring.
  std::vector<PlaneChoice> free_cuts;
};

class Builder {
 public:
  Builder(const Scene& scene, const BuildOptions& options) : scene_(scene), options_(options) {}

  BuildResult run();

 private:
  void gather_input();
  void merge_coplanar_planes();
  void build_tree();
  int32_t add_node(int32_t parent, bool front_side, std::size_t depth, uint32_t plane);
  // Polygons join the newest node only, so each node's polygons are contiguous in node_polys_.
  void add_to_node(int32_t id, uint32_t poly) {
    node_polys_.push_back(poly);
    ++nodes_[id].count;
  }
  void find_components();
  bool certify_convex_shell(uint32_t component, ConvexShell& shell);
  const ConvexShell* shell_of(uint32_t component);
  void retire(uint32_t component);
  void group_node(const std::vector<uint32_t>& polys);
  bool try_convex_chain(Work& w);
  void check_limits();
  uint32_t separating_plane();
  // An evenly strided sample of a node's polygons, scored against one candidate plane after another:
  // each vertex with the input points that may settle its side, and those points gathered once, so
  // that a candidate's side tests on them are one pass of the orient3d filter (signs).
  struct Sample {
    struct Vertex {
      VertexKind kind = VertexKind::Input;
      // Indices in `signs`: the input point (twice), the ends of the cut edge, or (ThreePlane) the
      // extra 0 at the end.
      uint32_t a = kNone, b = kNone;
      uint32_t c = kNone;    // EdgePlane: the cutting plane (defs_[def].c, kept here for the inner loop)
      uint32_t def = kNone;  // cut vertices: the definition
      exact::Kernel::EdgeCut cut;  // EdgePlane: for Kernel::filtered_cut_side
      exact::Kernel::Enclosure box;  // ThreePlane: for Kernel::filtered_enclosure_side
    };
    std::vector<uint32_t> polys, first;  // vertices of polys[k]: first[k] to first[k + 1]
    std::vector<VertexKind> deepest;     // per polygon, the highest kind of its vertices
    std::vector<Vertex> vertices;
    exact::Kernel::PointBatch points;
    std::vector<int8_t> signs;  // of `points` for the candidate being scored, then a 0
  };
  void sample(const std::vector<uint32_t>& polys, std::size_t step, std::vector<uint32_t>& slot,
              Sample& s) const;
  template <class Constructed>
  Placement sampled_placement(const Sample& s, std::size_t k, uint32_t plane,
                              const detail::PlaneFilter& filter, Constructed&& constructed) const;
  // Per thread: what scoring needs to write.
  struct Scratch {
    exact::KernelStats stats;
    std::vector<uint32_t> candidates;  // support planes
    std::vector<std::array<uint32_t, 3>> tried;
    struct Shortlisted {
      double score;
      std::array<uint32_t, 3> key, points;
    };
    std::vector<Shortlisted> shortlist;
    std::vector<std::pair<double, PlaneChoice>> free_found;  // free cuts scored, in scoring order
    Sample full, coarse;  // the scoring samples (see sample())
    std::vector<uint32_t> slot;  // per input point: its index in the sample being gathered, else kNone
  };
  uint32_t choose_splitter(const std::vector<uint32_t>& polys, uint64_t seed, Scratch& local,
                           std::array<uint32_t, 3>& points, const std::vector<PlaneChoice>& inherited,
                           std::vector<PlaneChoice>& free_cuts) const;
  const uint32_t* points_at(int axis, double c);
  Placement classify(uint32_t poly, uint32_t plane, std::vector<int>& sides);
  void split(uint32_t poly, uint32_t plane, const std::vector<int>& sides, uint32_t* front, uint32_t* back);
  uint32_t vertex_on_edge(uint32_t tri, uint32_t label, uint32_t plane);
  uint32_t intern(const VertexDef& def);
  const glm::dvec3& position_of(uint32_t vertex);
  void repair_tjunctions();
  std::vector<std::vector<uint32_t>> vertex_planes(const std::vector<uint32_t>& geom) const;
  void emit_model(BuildResult& result);
  void progress(const char* phase, double fraction) const {
    if (options_.progress) options_.progress(phase, fraction);
  }
  uint64_t line_key(uint32_t tri, uint32_t label) const;

  const Scene& scene_;
  const BuildOptions& options_;
  std::vector<glm::dvec3> points_;
  detail::BigVector<InputTriangle> tris_;
  std::unique_ptr<Kernel> kernel_;
  detail::BigVector<VertexDef> defs_;
  detail::BigVector<glm::dvec3> positions_;  // cache of kernel_->position, NaN until computed
  FlatMap<Key128, Key128Hash> def_ids_;  // vertices on edges and of three planes
  detail::BigVector<uint32_t> input_vertex_;  // input point -> its vertex, kNone until used
  std::vector<uint32_t> split_scratch_[4];
  PolygonStore store_;
  detail::BigVector<BuildNode> nodes_;
  detail::BigVector<uint32_t> node_polys_;
  int32_t root_ = kNoChild;
  std::vector<Work> stack_;
  std::size_t live_ = 0;                  // fragments in the tree
  std::size_t placed_ = 0;                // of those, stored at a node
  detail::BigVector<uint32_t> component_of_;    // per input triangle
  detail::BigVector<uint32_t> component_tris_;  // input triangles grouped by component
  std::vector<Component> components_;
  std::size_t eligible_components_ = 0;
  std::vector<uint32_t> component_count_;  // scratch of try_convex_chain, zero between calls
  std::vector<int8_t> component_side_;     // scratch of the general path: a whole component's side, or 0
  std::vector<uint32_t> touched_;          // components with polygons at the node being built
  std::vector<std::unique_ptr<ConvexShell>> shell_cache_;  // certified shells not yet laid out
  detail::BigVector<uint32_t>
      point_local_;  // scratch: point -> local vertex of the shell being laid out, or kNone
  detail::BigVector<uint32_t> tri_poly_;  // scratch: input triangle -> its polygon at the node, or kNone
  double position_error_ = -1.0;       // bound on |position_of - exact| (distance), once needed
  struct Level {
    uint32_t point[3] = {};
    uint32_t count = 0;
  };
  FlatMap<Key128, Key128Hash> level_ids_;  // (axis, coordinate) -> levels_, for separating_plane
  std::vector<Level> levels_;
  std::size_t max_fragments_ = 0;
  std::size_t max_memory_ = 0;
  std::size_t checked_capacity_ = 0;  // the polygon store's capacity at the last check_limits
  std::size_t memory_estimate() const;
  BuildStats stats_;
  exact::KernelStats sequential_stats_;  // side tests of classify() in the builder's own thread
  // Final polygons after T-junction repair: polygon k has input triangle final_tri_[k] and vertices
  // (with the line of the edge from each) final_vertex_/final_line_[final_first_[k], final_first_[k+1]);
  // node n owns polygons [final_node_first_[n], final_node_first_[n + 1]).
  detail::BigVector<uint32_t> final_node_first_, final_tri_, final_first_, final_vertex_, final_line_;
  detail::BigVector<uint32_t>
      merged_into_;  // union-find result of repair_tjunctions: vertex -> canonical vertex
};

// ---------------------------------------------------------------------------------------------------
// 1. Input

void Builder::gather_input() {
  struct PointHash {
    std::size_t operator()(const glm::dvec3& p) const {
      uint64_t b[3];
      for (int k = 0; k < 3; ++k) {
        double c = p[k] == 0.0 ? 0.0 : p[k];  // -0 and +0 weld
        std::memcpy(&b[k], &c, sizeof(double));
      }
      return mix(b[0] ^ mix(b[1] ^ mix(b[2])));
    }
  };
  std::size_t corners = 0;
  for (const Object& o : scene_.objects)
    if (o.translucent) corners += 3 * o.mesh.triangles.size();
  FlatMap<glm::dvec3, PointHash> point_ids(corners / 4);
  tris_.reserve(corners / 3);
  auto weld = [&](const glm::dvec3& p) {
    const auto next = static_cast<uint32_t>(points_.size());
    const uint32_t id = point_ids.insert(p, next);
    if (id == next) points_.push_back(p);
    return id;
  };
  uint32_t source = 0;
  for (std::size_t oi = 0; oi < scene_.objects.size(); ++oi) {
    const Object& o = scene_.objects[oi];
    if (!o.translucent) {
      stats_.opaque_triangles += o.mesh.triangles.size();
      continue;
    }
    for (std::size_t ti = 0; ti < o.mesh.triangles.size(); ++ti) {
      const auto& t = o.mesh.triangles[ti];
      InputTriangle it;
      it.object = static_cast<uint32_t>(oi);
      it.source = source++;
      it.mesh_tri = static_cast<uint32_t>(ti);
      for (int k = 0; k < 3; ++k) {
        it.attr[k] = t[k];
        detail::check_coordinate_range(scene_, o, t[k]);
        it.point[k] = weld(o.mesh.positions[t[k]]);
      }
      // validate_scene drops zero-area triangles; a scene made in code may still hold some (corners that
      // weld together, or exactly collinear ones: no plane), and they are dropped here the same way.
      if (is_degenerate_triangle(points_[it.point[0]], points_[it.point[1]], points_[it.point[2]])) {
        ++stats_.dropped_degenerate;
        continue;
      }
      tris_.push_back(it);
    }
  }
  stats_.input_triangles = tris_.size();
  stats_.dropped_degenerate += scene_.stats.dropped_degenerate;
}

// Coplanar triangles get one plane id, so that lines, vertex keys and node membership agree. Candidates
// come from a hash of the rounded, normalised plane equation; equality is decided exactly. A pair that
// rounds into different cells is merely not merged, which costs a plane, not correctness.
void Builder::merge_coplanar_planes() {
  kernel_ = std::make_unique<Kernel>(points_);
  Bounds b;
  b.min = b.max = points_.empty() ? glm::dvec3(0.0) : points_[0];
  for (const auto& p : points_) {
    b.min = glm::min(b.min, p);
    b.max = glm::max(b.max, p);
  }
  const double scale = std::max(b.diagonal(), 1e-300);
  const glm::dvec3 center = b.center();
  // Each triangle's cell; then, cell by cell and in triangle order, a triangle joins the first earlier
  // triangle of its cell on exactly its plane, or defines a plane of its own.
  std::vector<std::pair<uint64_t, uint32_t>> cells(tris_.size());  // (cell hash, triangle)
  for (std::size_t i = 0; i < tris_.size(); ++i) {
    const InputTriangle& t = tris_[i];
    const glm::dvec3 &a = points_[t.point[0]], &p1 = points_[t.point[1]], &p2 = points_[t.point[2]];
    glm::dvec3 n = glm::cross(p1 - a, p2 - a);
    double len = glm::length(n);
    uint64_t h = 0x1234;
    if (len > 0.0 && std::isfinite(len)) {
      n /= len;
      // One orientation for both facings of a plane.
      int k = std::fabs(n.x) >= std::fabs(n.y) ? (std::fabs(n.x) >= std::fabs(n.z) ? 0 : 2)
                                                : (std::fabs(n.y) >= std::fabs(n.z) ? 1 : 2);
      if (n[k] < 0) n = -n;
      double d = glm::dot(n, a - center) / scale;
      const double q = 1e8;
      h = mix(uint64_t(int64_t(std::llround(n.x * q)))) ^ mix(uint64_t(int64_t(std::llround(n.y * q))) + 1) ^
          mix(uint64_t(int64_t(std::llround(n.z * q))) + 2) ^ mix(uint64_t(int64_t(std::llround(d * q))) + 3);
    }
    cells[i] = {h, static_cast<uint32_t>(i)};
  }
  std::sort(cells.begin(), cells.end());
  detail::BigVector<uint32_t> defining(tris_.size());  // triangle -> the triangle whose plane it gets
  std::vector<uint32_t> reps;
  for (std::size_t i = 0; i < cells.size();) {
    std::size_t j = i;
    while (j < cells.size() && cells[j].first == cells[i].first) ++j;
    reps.clear();
    for (std::size_t k = i; k < j; ++k) {
      const uint32_t t = cells[k].second;
      defining[t] = t;
      for (uint32_t r : reps) {
        const auto& rp = tris_[r].point;
        bool same = true;
        for (uint32_t p : tris_[t].point)
          same = same && orient(points_[rp[0]], points_[rp[1]], points_[rp[2]], points_[p]) == 0;
        if (same) {
          defining[t] = r;
          break;
        }
      }
      if (defining[t] == t) reps.push_back(t);
    }
    i = j;
  }
  // Plane ids in triangle order; the corners of merged triangles are known to lie on their plane.
  std::vector<std::pair<uint32_t, uint32_t>> on_plane;  // (plane, point)
  for (std::size_t i = 0; i < tris_.size(); ++i) {
    InputTriangle& t = tris_[i];
    if (defining[i] == i) {
      t.plane = kernel_->add_plane(t.point[0], t.point[1], t.point[2]);
      continue;
    }
    t.plane = tris_[defining[i]].plane;
    for (uint32_t p : t.point) on_plane.emplace_back(t.plane, p);
  }
  std::sort(on_plane.begin(), on_plane.end());
  on_plane.erase(std::unique(on_plane.begin(), on_plane.end()), on_plane.end());
  std::vector<uint32_t> points;
  for (std::size_t i = 0; i < on_plane.size();) {
    points.clear();
    std::size_t j = i;
    for (; j < on_plane.size() && on_plane[j].first == on_plane[i].first; ++j)
      points.push_back(on_plane[j].second);
    kernel_->add_points_on_plane(on_plane[i].first, points);
    i = j;
  }
}

// ---------------------------------------------------------------------------------------------------
// 2. Tree

uint32_t Builder::intern(const VertexDef& def) {
  const auto next = static_cast<uint32_t>(defs_.size());
  uint32_t id;
  if (def.kind == VertexKind::Input) {
    if (input_vertex_.empty()) input_vertex_.assign(points_.size(), kNone);
    uint32_t& slot = input_vertex_[def.a];
    if (slot == kNone) slot = next;
    id = slot;
  } else {
    id = def_ids_.insert(def_key(def), next);
  }
  if (id == next) defs_.push_back(def);
  return id;
}

const glm::dvec3& Builder::position_of(uint32_t vertex) {
  if (positions_.size() < defs_.size()) positions_.resize(defs_.size(), glm::dvec3(std::nan("")));
  glm::dvec3& p = positions_[vertex];
  if (std::isnan(p.x)) p = kernel_->position(defs_[vertex]);
  return p;
}

uint32_t Builder::vertex_on_edge(uint32_t tri, uint32_t label, uint32_t plane) {
  const InputTriangle& t = tris_[tri];
  VertexDef d;
  if (label & kInputEdge) {
    uint32_t k = label & 3u;
    uint32_t p = t.point[k], q = t.point[(k + 1) % 3];
    d = {VertexKind::EdgePlane, std::min(p, q), std::max(p, q), plane};
  } else {
    d = {VertexKind::ThreePlane, t.plane, std::min(label, plane), std::max(label, plane)};
  }
  return intern(d);
}

// The polygon against the node's plane, with each vertex's side in `sides` (for split()).
Placement Builder::classify(uint32_t poly, uint32_t plane, std::vector<int>& sides) {
  const auto& P = store_.polygons[poly];
  if (tris_[P.tri].plane == plane) return Placement::Coplanar;
  sides.resize(P.count);
  bool pos = false, neg = false;
  for (uint32_t i = 0; i < P.count; ++i) {
    const int s = kernel_->side(plane, defs_[store_.vertex[P.first + i]], sequential_stats_);
    sides[i] = s;
    pos |= s > 0;
    neg |= s < 0;
  }
  return placement_of(pos, neg);  // neither: all on the plane, a coplanar triangle whose plane merge was missed
}

// polys[0], polys[step], ... with their vertices and their input points (each once, in the order they are
// met; `slot` maps a point to its index while the sample is gathered and is all kNone again after).
void Builder::sample(const std::vector<uint32_t>& polys, std::size_t step, std::vector<uint32_t>& slot,
                     Sample& s) const {
  s.polys.clear(), s.first.clear(), s.deepest.clear(), s.vertices.clear();
  std::vector<uint32_t>& ids = s.points.ids;
  ids.clear();
  slot.resize(points_.size(), kNone);
  auto index = [&](uint32_t p) {
    if (slot[p] == kNone) slot[p] = static_cast<uint32_t>(ids.size()), ids.push_back(p);
    return slot[p];
  };
  for (std::size_t i = 0; i < polys.size(); i += step) {
    s.polys.push_back(polys[i]);
    s.first.push_back(static_cast<uint32_t>(s.vertices.size()));
    const PolygonStore::Polygon& P = store_.polygons[polys[i]];
    VertexKind deepest = VertexKind::Input;
    for (uint32_t k = 0; k < P.count; ++k) {
      const uint32_t id = store_.vertex[P.first + k];
      const VertexDef& d = defs_[id];
      Sample::Vertex v;
      v.kind = d.kind;
      switch (d.kind) {
        case VertexKind::Input:
          v.a = v.b = index(d.a);
          break;
        case VertexKind::EdgePlane:
          v.a = index(d.a), v.b = index(d.b), v.c = d.c, v.def = id;
          v.cut = kernel_->edge_cut(d);
          break;
        case VertexKind::ThreePlane:
          v.def = id;
          v.box = kernel_->enclosure(d);
          break;
      }
      deepest = std::max(deepest, d.kind);
      s.vertices.push_back(v);
    }
    s.deepest.push_back(deepest);
  }
  s.first.push_back(static_cast<uint32_t>(s.vertices.size()));
  for (Sample::Vertex& v : s.vertices)
    if (v.kind == VertexKind::ThreePlane) v.a = v.b = static_cast<uint32_t>(ids.size());
  for (uint32_t p : ids) slot[p] = kNone;
  kernel_->gather(s.points);
  s.signs.assign(ids.size() + 1, 0);
}

// classify() with Kernel::side for sample polygon k, its input points' signs already in s.signs: what
// the points leave open goes to constructed(v). `plane` is the candidate's id, kNone for a probe.
template <class Constructed>
Placement Builder::sampled_placement(const Sample& s, std::size_t k, uint32_t plane,
                                     const detail::PlaneFilter& filter, Constructed&& constructed) const {
  // The input points alone decide unless a cut vertex's edge ends lie strictly on both sides (the
  // points' signs then include both) or a vertex is ThreePlane.
  unsigned seen = 0;  // 1: a point in front, 2: one behind
  for (uint32_t j = s.first[k]; j < s.first[k + 1]; ++j) {
    const int sa = s.signs[s.vertices[j].a], sb = s.signs[s.vertices[j].b];
    seen |= unsigned(sa > 0) | unsigned(sb > 0) | unsigned(sa < 0) << 1 | unsigned(sb < 0) << 1;
  }
  const VertexKind deepest = s.deepest[k];
  if (deepest == VertexKind::Input || (deepest == VertexKind::EdgePlane && seen != 3)) {
    // A table, not placement_of's branches: front and back alternate unpredictably from polygon to polygon.
    constexpr Placement kBySeen[4] = {placement_of(false, false), placement_of(true, false),
                                      placement_of(false, true), placement_of(true, true)};
    return kBySeen[seen];
  }
  bool pos = false, neg = false;
  for (uint32_t j = s.first[k]; j < s.first[k + 1]; ++j) {
    const Sample::Vertex& v = s.vertices[j];
    int side;
    if (v.kind == VertexKind::Input) {
      side = s.signs[v.a];
    } else if (v.kind == VertexKind::EdgePlane) {
      side = v.c == plane ? 0 : exact::Kernel::side_from_edge_ends(s.signs[v.a], s.signs[v.b]);
      if (side == 2) {
        // The edge crosses the plane: the filter on the cut, else intervals and rationals.
        const exact::Kernel::PointBatch& p = s.points;
        const double pa[3] = {p.x[v.a], p.y[v.a], p.z[v.a]}, pb[3] = {p.x[v.b], p.y[v.b], p.z[v.b]};
        side = exact::Kernel::filtered_cut_side(filter, pa, pb, v.cut);
        if (side == 2) side = constructed(defs_[v.def]);
      }
    } else {
      const VertexDef& d = defs_[v.def];
      if (d.a == plane || d.b == plane || d.c == plane) {
        side = 0;
      } else {
        side = exact::Kernel::filtered_enclosure_side(filter, v.box);
        if (side == 2) side = constructed(d);
      }
    }
    pos |= side > 0;
    neg |= side < 0;
  }
  return placement_of(pos, neg);
}

// The splitter of a node, from two families of candidates scored alike on an evenly strided sample
// of options.score_sample polygons, split_weight * spanning + |front - back| - kOnWeight * on, less
// options.free_cut for a candidate that spans no sampled polygon (a free cut: taken even when unbalanced, it
// peels polygons off that a balanced cut would have split later; README, "How the splitter chooses"):
//  - support planes of the node's polygons (all distinct ones up to options.candidates, else a seeded
//    sample), which consume the polygons on them;
//  - options.point_candidates planes through an edge or diagonal of a sampled polygon (two of its
//    input points) and an input point of another. Such a plane cuts the first polygon through its own
//    vertices, adding no vertex and no T-junction, where a support plane cuts across (README,
//    "How the splitter chooses", has what it does to growth). It must have sampled polygons on both sides
//    (front or spanning, and back or spanning), so every such node makes progress.
// When the winner is a free cut, the other free cuts scored (up to options.free_cut_inherit, best
// first) go to `free_cuts`, for the children: a node tries those it `inherited` first, on its own
// sample, and takes the first still free (polygons on both sides, or on it) unscored, handing the rest
// on. Large nodes otherwise score all candidates anew at every level of a run of free cuts, each of
// which peels off only a few polygons (README, "How the splitter chooses").
// Returns the support plane, or kNone with `points` set to the three input points of the winner.
uint32_t Builder::choose_splitter(const std::vector<uint32_t>& polys, uint64_t seed, Scratch& local,
                                  std::array<uint32_t, 3>& points, const std::vector<PlaneChoice>& inherited,
                                  std::vector<PlaneChoice>& free_cuts) const {
  constexpr double kOnWeight = 4.0;
  struct Counts {
    std::size_t front = 0, back = 0, spans = 0, on = 0;
    void add(Placement p) {
      front += p == Placement::Front;
      back += p == Placement::Back;
      spans += p == Placement::Spanning;
      on += p == Placement::Coplanar;
    }
    double score(const BuildOptions& o) const {
      return o.split_weight * double(spans) + std::fabs(double(front) - double(back)) -
             kOnWeight * double(on) - (spans == 0 ? o.free_cut : 0.0);
    }
  };
  const std::size_t n = polys.size();
  const std::size_t stride = std::max<std::size_t>(1, n / std::max<uint32_t>(1, options_.score_sample));
  auto plane_of = [&](uint32_t p) { return tris_[store_.polygons[p].tri].plane; };
  // Counts on a sample for the unregistered plane through three input points.
  auto count_point_plane = [&](Sample& on, const std::array<uint32_t, 3>& through) {
    const detail::PlaneFilter filter =
        kernel_->sides_of_points(through, on.points, on.signs.data(), local.stats);
    std::optional<Kernel::Probe> probe;  // its interval plane, made when a cut vertex first needs it
    auto constructed = [&](const VertexDef& v) {
      if (!probe) probe = kernel_->probe(through[0], through[1], through[2]);
      return kernel_->side_of_constructed(*probe, v, local.stats);
    };
    Counts counts;
    for (std::size_t k = 0; k < on.polys.size(); ++k)
      counts.add(sampled_placement(on, k, kNone, filter, constructed));
    return counts;
  };

  // Counts on a sample for a support plane.
  auto count_support_plane = [&](Sample& on, uint32_t plane) {
    const detail::PlaneFilter filter =
        kernel_->sides_of_points(plane, on.points, on.signs.data(), local.stats);
    auto constructed = [&](const VertexDef& v) {
      return kernel_->side_of_constructed(plane, v, local.stats);
    };
    Counts counts;
    for (std::size_t k = 0; k < on.polys.size(); ++k)
      counts.add(plane_of(on.polys[k]) == plane ? Placement::Coplanar
                                                : sampled_placement(on, k, plane, filter, constructed));
    return counts;
  };
  // A free cut that is sure progress: sampled polygons on both sides, or (support planes) on it.
  auto free_progress = [](const Counts& c, bool support) {
    return c.spans == 0 && ((c.front > 0 && c.back > 0) || (support && c.on > 0));
  };
  free_cuts.clear();
  Sample& full = local.full;
  bool full_gathered = false;  // `full` holds this node's sample
  // The parent's other free cuts first: the first still free here is taken unscored.
  if (!inherited.empty() && n > 1) {
    sample(polys, stride, local.slot, full);
    full_gathered = true;
    for (std::size_t i = 0; i < inherited.size(); ++i) {
      const PlaneChoice& c = inherited[i];
      const bool support = c.plane != kNone;
      if (free_progress(support ? count_support_plane(full, c.plane) : count_point_plane(full, c.points),
                        support)) {
        free_cuts.assign(inherited.begin() + std::ptrdiff_t(i) + 1, inherited.end());
        points = c.points;
        return c.plane;
      }
    }
  }
  local.free_found.clear();
  const bool inherit = options_.free_cut > 0.0 && options_.free_cut_inherit > 0;
  auto found_free = [&](const Counts& counts, double score, const PlaneChoice& c) {
    if (inherit && free_progress(counts, c.plane != kNone)) local.free_found.push_back({score, c});
  };

  std::vector<uint32_t>& candidates = local.candidates;
  uint64_t s = detail::sample_support_planes(polys, seed, options_, plane_of, candidates);
  uint32_t best = candidates[0];
  double best_score = 0.0;
  bool best_free = false;
  const bool score_faces = candidates.size() > 1 || (options_.point_candidates > 0 && n > 1);
  if (score_faces) {
    if (!full_gathered) sample(polys, stride, local.slot, full);
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      const uint32_t plane = candidates[c];
      const Counts counts = count_support_plane(full, plane);
      const double score = counts.score(options_);
      found_free(counts, score, {plane, {kNone, kNone, kNone}});
      if (c == 0 || score < best_score) best = plane, best_score = score, best_free = counts.spans == 0;
    }
  }
  // The free cuts besides the winner, best first (ties in scoring order), when the winner is one.
  auto hand_down = [&](const PlaneChoice& winner) {
    if (!best_free) return;
    std::stable_sort(local.free_found.begin(), local.free_found.end(),
                     [](const auto& x, const auto& y) { return x.first < y.first; });
    for (const auto& [score, c] : local.free_found) {
      if (free_cuts.size() == options_.free_cut_inherit) break;
      if (!(c == winner)) free_cuts.push_back(c);
    }
  };
  if (n < 2 || options_.point_candidates == 0) {
    hand_down({best, {kNone, kNone, kNone}});
    return best;
  }

  // An input point among a polygon's vertices, drawn at random (a few tries: cut vertices are not).
  auto input_point = [&](const PolygonStore::Polygon& P, uint32_t other) {
    for (int tries = 0; tries < 8; ++tries) {
      s = mix(s);
      const VertexDef& d = defs_[store_.vertex[P.first + (s >> 20) % P.count]];
      if (d.kind == VertexKind::Input && d.a != other) return d.a;
    }
    return kNone;
  };
  local.tried.clear();
  local.shortlist.clear();
  Sample& coarse = local.coarse;
  sample(polys, 8 * stride, local.slot, coarse);
  bool point_plane = false;
  // A small node has few distinct such planes: a few draws per polygon find most of them.
  const std::size_t attempts = std::min<std::size_t>(options_.point_candidates, 8 * n);
  for (std::size_t attempt = 0; attempt < attempts; ++attempt) {
    s = mix(s);
    const PolygonStore::Polygon& A = store_.polygons[polys[s % n]];
    const uint32_t a = input_point(A, kNone);
    if (a == kNone) continue;
    const uint32_t b = input_point(A, a);
    if (b == kNone) continue;
    s = mix(s);
    const uint32_t c = input_point(store_.polygons[polys[s % n]], kNone);
    if (c == kNone || c == a || c == b) continue;
    // On A's support plane: that is a support plane (a candidate of the other family), with its id.
    if (kernel_->side_of_point(tris_[A.tri].plane, c, local.stats) == 0) continue;
    std::array<uint32_t, 3> key{a, b, c};
    std::sort(key.begin(), key.end());
    const auto at = std::lower_bound(local.tried.begin(), local.tried.end(), key);  // kept sorted
    if (at != local.tried.end() && *at == key) continue;
    local.tried.insert(at, key);
    int cross[3];
    detail::cross_signs(&points_[a][0], &points_[b][0], &points_[c][0], cross);
    if (cross[0] == 0 && cross[1] == 0 && cross[2] == 0) continue;  // collinear
    // First on a coarse sample (every eighth of the scoring sample); the best few get the full one.
    const std::array<uint32_t, 3> through{a, b, c};
    local.shortlist.push_back({count_point_plane(coarse, through).score(options_) * 8.0, key, through});
  }
  constexpr std::size_t kShortlist = 16;
  if (local.shortlist.size() > kShortlist) {
    std::partial_sort(local.shortlist.begin(), local.shortlist.begin() + kShortlist, local.shortlist.end(),
                      [](const auto& x, const auto& y) {
                        return x.score < y.score || (x.score == y.score && x.key < y.key);
                      });
    local.shortlist.resize(kShortlist);
  }
  for (const auto& entry : local.shortlist) {
    const Counts counts = count_point_plane(full, entry.points);
    if (counts.front + counts.spans == 0 || counts.back + counts.spans == 0) continue;  // no progress
    const double score = counts.score(options_);
    found_free(counts, score, {kNone, entry.points});
    if (score < best_score) {
      best_score = score;
      best_free = counts.spans == 0;
      points = entry.points;
      point_plane = true;
    }
  }
  hand_down(point_plane ? PlaneChoice{kNone, points} : PlaneChoice{best, {kNone, kNone, kNone}});
  return point_plane ? kNone : best;
}

// Sutherland-Hodgman on a convex polygon with exact vertex sides. A new vertex is made only where an
// edge changes side strictly; vertices on the plane go to both parts. The cut edge gets the plane label.
void Builder::split(uint32_t poly, uint32_t plane, const std::vector<int>& sides, uint32_t* front,
                    uint32_t* back) {
  const PolygonStore::Polygon P = store_.polygons[poly];
  std::vector<uint32_t>&fv = split_scratch_[0], &fl = split_scratch_[1], &bv = split_scratch_[2],
  &bl = split_scratch_[3];
  fv.clear(), fl.clear(), bv.clear(), bl.clear();
  for (uint32_t i = 0; i < P.count; ++i) {
    uint32_t j = (i + 1) % P.count;
    uint32_t vi = store_.vertex[P.first + i], li = store_.label[P.first + i];
    int si = sides[i], sj = sides[j];
    if (si >= 0) {
      fv.push_back(vi);
      fl.push_back(si == 0 && sj < 0 ? plane : li);
    }
    if (si <= 0) {
      bv.push_back(vi);
      bl.push_back(si == 0 && sj > 0 ? plane : li);
    }
    if ((si > 0 && sj < 0) || (si < 0 && sj > 0)) {
      uint32_t w = vertex_on_edge(P.tri, li, plane);
      // Front keeps the edge part on its side: entering front (si < 0) the edge continues with li.
      fv.push_back(w);
      fl.push_back(si > 0 ? plane : li);
      bv.push_back(w);
      bl.push_back(si < 0 ? plane : li);
    }
  }
  *front = store_.add(P.tri, fv.data(), fl.data(), static_cast<uint32_t>(fv.size()));
  *back = store_.add(P.tri, bv.data(), bl.data(), static_cast<uint32_t>(bv.size()));
  ++stats_.splits;
  ++live_;
}

// Bytes the build holds now, with the next doubling of the polygon store counted as already taken.
std::size_t Builder::memory_estimate() const {
  const std::size_t store = 2 * (store_.vertex.capacity() + store_.label.capacity()) * sizeof(uint32_t) +
                            2 * store_.polygons.capacity() * sizeof(PolygonStore::Polygon);
  const std::size_t vertices = defs_.capacity() * sizeof(VertexDef) + def_ids_.bytes();
  const std::size_t nodes = nodes_.capacity() * sizeof(BuildNode) + node_polys_.capacity() * sizeof(uint32_t);
  // The kernel's planes (interval plane, points, on-plane list: about 160 bytes each), the position
  // cache, the polygon ids of the levels still to build (each live fragment once, its node's front and
  // back lists once more), the components and their per-triangle tables.
  const std::size_t planes = kernel_ ? kernel_->plane_count() * 160 : 0;
  const std::size_t pending = 2 * live_ * sizeof(uint32_t) + positions_.capacity() * sizeof(glm::dvec3);
  const std::size_t components =
      components_.capacity() * sizeof(Component) +
      (component_of_.capacity() + component_tris_.capacity() + tri_poly_.capacity()) * sizeof(uint32_t);
  return store + vertices + nodes + planes + pending + components + points_.capacity() * 64 +
         tris_.capacity() * 128;
}

// Three input points, not on one line, whose coordinate `axis` is exactly c (any in the scene), for
// the values where a component has its smallest or largest coordinate; null when there are none.
const uint32_t* Builder::points_at(int axis, double c) {
  auto key = [](int a, double x) {
    x = x == 0.0 ? 0.0 : x;  // -0 is +0
    uint64_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    return Key128{uint64_t(a), bits};
  };
  if (levels_.empty()) {
    for (const Component& k : components_)
      for (int e = 0; e < 6; ++e) {
        const auto next = static_cast<uint32_t>(levels_.size());
        if (level_ids_.insert(key(e / 2, points_[k.extreme[e]][e / 2]), next) == next) levels_.push_back({});
      }
    for (uint32_t p = 0; p < points_.size(); ++p)
      for (int a = 0; a < 3; ++a) {
        const uint32_t id = level_ids_.find(key(a, points_[p][a]));
        if (id == kNone) continue;
        Level& l = levels_[id];
        if (l.count == 3 || (l.count > 0 && points_[p] == points_[l.point[0]]) ||
            (l.count > 1 && points_[p] == points_[l.point[1]]))
          continue;
        if (l.count == 2) {
          int signs[3];
          detail::cross_signs(&points_[l.point[0]][0], &points_[l.point[1]][0], &points_[p][0], signs);
          if (signs[0] == 0 && signs[1] == 0 && signs[2] == 0) continue;  // collinear
        }
        l.point[l.count++] = p;
      }
  }
  const uint32_t id = level_ids_.find(key(axis, c));
  return id != kNone && levels_[id].count == 3 ? levels_[id].point : nullptr;
}

// Components often sit apart along an axis, and copies of one mesh share their extreme coordinates
// exactly (a grid of translated spheres has the east poles of a column at one x). Three input points
// at such a coordinate c span the plane x = c itself, and when no component here reaches across c
// (its smallest coordinate below c and its largest above, on input doubles) that plane cuts nothing.
// Of those, the most balanced; kNone if none.
uint32_t Builder::separating_plane() {
  uint32_t best_plane[3] = {kNone, kNone, kNone};
  std::size_t best_imbalance = std::size_t(-1);
  std::vector<uint32_t> order(touched_);
  std::vector<double> suffix_low(order.size() + 1);
  for (int a = 0; a < 3; ++a) {
    auto low = [&](uint32_t c) { return points_[components_[c].extreme[2 * a]][a]; };
    auto high = [&](uint32_t c) { return points_[components_[c].extreme[2 * a + 1]][a]; };
    std::sort(order.begin(), order.end(),
              [&](uint32_t x, uint32_t y) { return high(x) < high(y) || (high(x) == high(y) && x < y); });
    suffix_low[order.size()] = HUGE_VAL;
    for (std::size_t i = order.size(); i-- > 0;) suffix_low[i] = std::min(suffix_low[i + 1], low(order[i]));
    std::size_t total = 0, below = 0;
    for (uint32_t c : order) total += component_count_[c];
    for (std::size_t i = 0; i + 1 < order.size(); ++i) {
      below += component_count_[order[i]];
      const double c = high(order[i]);
      if (high(order[i + 1]) == c || suffix_low[i + 1] < c) continue;  // not the last at c, or reached across
      const std::size_t imbalance = below > total - below ? 2 * below - total : total - 2 * below;
      if (imbalance >= best_imbalance) continue;
      const uint32_t* q = points_at(a, c);
      if (!q) continue;
      best_imbalance = imbalance;
      std::copy(q, q + 3, best_plane);
    }
  }
  if (best_plane[0] == kNone) return kNone;
  ++stats_.separating_planes;
  return kernel_->add_plane(best_plane[0], best_plane[1], best_plane[2]);
}

int32_t Builder::add_node(int32_t parent, bool front_side, std::size_t depth, uint32_t plane) {
  auto id = static_cast<int32_t>(nodes_.size());
  nodes_.emplace_back();
  nodes_[id].plane = plane;
  nodes_[id].first = static_cast<uint32_t>(node_polys_.size());
  if (parent == kNoChild) {
    root_ = id;
  } else if (front_side) {
    nodes_[parent].front = id;
  } else {
    nodes_[parent].back = id;
  }
  stats_.depth = std::max(stats_.depth, depth);
  return id;
}

void Builder::check_limits() {
  if (live_ > max_fragments_)
    throw BuildError(scene_.source + ": more than " + std::to_string(max_fragments_) +
                     " fragments (--max-fragments); the input needs more splitting than allowed");
  // The polygon store only grows; check it before it can outgrow the machine (an out-of-memory kill
  // would give the user nothing to go on). Doubling growth: check when a vector is about to grow, and
  // whenever it grew since the last check (one node's splits can pass a whole doubling).
  const std::size_t capacity = store_.vertex.capacity();
  const bool grew = capacity != checked_capacity_;
  checked_capacity_ = capacity;
  if ((grew || store_.vertex.size() + 64 >= capacity) && memory_estimate() > max_memory_)
    throw BuildError(scene_.source + ": the build would need more than " + std::to_string(max_memory_ >> 20) +
                     " MB (--max-memory-mb) at " + std::to_string(live_) +
                     " fragments; the input needs more splitting than fits");
}

void Builder::build_tree() {
  for (uint32_t i = 0; i < tris_.size(); ++i) {
    const auto& t = tris_[i];
    const uint32_t v[3] = {intern({VertexKind::Input, t.point[0], 0, 0}),
                           intern({VertexKind::Input, t.point[1], 0, 0}),
                           intern({VertexKind::Input, t.point[2], 0, 0})};
    const uint32_t l[3] = {kInputEdge | 0u, kInputEdge | 1u, kInputEdge | 2u};
    store_.add(i, v, l, 3);
  }
  if (tris_.empty()) return;
  find_components();

  std::vector<uint32_t> all(tris_.size());
  std::iota(all.begin(), all.end(), 0u);
  stack_.push_back({kNoChild, false, std::move(all), 1, {}});
  std::vector<int> sides;
  live_ = tris_.size();
  std::size_t next_report = 0;
  // Level by level: the nodes of one level are independent, so their splitters (the scoring is most
  // of the side tests: BuildStats::scoring_side_tests) are chosen in parallel, read-only; everything that
  // creates vertices, polygons, nodes or planes runs in one thread, in the level's order. The tree is
  // therefore the same for any thread count.
  struct Item {
    Work work;
    uint32_t plane;              // kNone: the plane through `points`, registered when the node is made
    std::array<uint32_t, 3> points;
    std::vector<PlaneChoice> free_cuts;  // for the children to try first (choose_splitter)
  };
  std::vector<Item> items;
  std::vector<uint32_t> to_score;
  // Made at the first level worth threads (starting TBB costs about a millisecond). More threads than
  // cores would only wait (and make TBB warn): the count is capped, which changes nothing in the result.
  std::optional<tbb::task_arena> arena;
  std::optional<tbb::enumerable_thread_specific<Scratch>> scratch;  // parallel levels only
  Scratch own;
  while (!stack_.empty()) {
    std::vector<Work> level = std::move(stack_);
    stack_.clear();
    // 1. Convex chains (they push what is left below them to the next level) and separating planes.
    items.clear();
    for (Work& w : level) {
      group_node(w.polys);
      if (eligible_components_ > 0 && try_convex_chain(w)) {
        check_limits();
        continue;
      }
      const uint32_t separating = touched_.size() > 1 ? separating_plane() : kNone;
      items.push_back({std::move(w), separating, {kNone, kNone, kNone}, {}});
    }
    level.clear();
    level.shrink_to_fit();
    // 2. The scored splitters. The seed is the node's place in the tree (its parent and side).
    to_score.clear();
    for (uint32_t i = 0; i < items.size(); ++i)
      if (items[i].plane == kNone) to_score.push_back(i);
    auto score = [&](uint32_t i, Scratch& local) {
      const Work& w = items[i].work;
      const uint64_t place = uint64_t(int64_t(w.parent) + 1) * 2 + (w.front_side ? 1 : 0);
      items[i].plane = choose_splitter(w.polys, mix(options_.seed ^ mix(place)), local, items[i].points,
                                       w.free_cuts, items[i].free_cuts);
    };
    // Worth threads (and starting TBB's) only when the level has some scoring to share out.
    std::size_t level_work = 0;
    for (uint32_t i : to_score)
      level_work += std::min<std::size_t>(items[i].work.polys.size(), options_.score_sample);
    if (options_.threads == 1 || to_score.size() < 2 || level_work < 1024) {
      for (uint32_t i : to_score) score(i, own);
    } else {
      if (!arena) {
        const int cores = tbb::info::default_concurrency();
        arena.emplace(options_.threads ? std::min(int(options_.threads), cores) : cores);
        scratch.emplace();
      }
      arena->execute([&] {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, to_score.size(), 8),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                            Scratch& local = scratch->local();
                            for (std::size_t k = r.begin(); k != r.end(); ++k) score(to_score[k], local);
                          });
      });
    }
    // 3. Nodes, classification and splits, in order.
    for (Item& item : items) {
      Work& w = item.work;
      group_node(w.polys);
      if (item.plane == kNone) {
        item.plane = kernel_->add_plane(item.points[0], item.points[1], item.points[2]);
        ++stats_.point_planes;
      }
      const int32_t id = add_node(w.parent, w.front_side, w.depth, item.plane);
      const uint32_t plane = item.plane;
      // A component whose ball is proven strictly on one side moves there whole, unclassified.
      bool moves = false;
      for (uint32_t c : touched_) {
        component_side_[c] = 0;
        if (touched_.size() < 2 || component_count_[c] < 4) continue;
        const Component& k = components_[c];
        if (kernel_->ball_on_side(plane, k.center, k.radius, 1))
          component_side_[c] = 1;
        else if (kernel_->ball_on_side(plane, k.center, k.radius, -1))
          component_side_[c] = -1;
        moves |= component_side_[c] != 0;
      }
      std::vector<uint32_t> front, back;
      const std::size_t splits_before = stats_.splits;
      for (uint32_t p : w.polys) {
        if (moves) {
          const int8_t whole = component_side_[component_of_[store_.polygons[p].tri]];
          if (whole != 0) {
            (whole > 0 ? front : back).push_back(p);
            continue;
          }
        }
        switch (classify(p, plane, sides)) {
          case Placement::Front:
            front.push_back(p);
            break;
          case Placement::Back:
            back.push_back(p);
            break;
          case Placement::Coplanar:
            add_to_node(id, p);
            break;
          case Placement::Spanning: {
            uint32_t f, b;
            split(p, plane, sides, &f, &b);
            front.push_back(f);
            back.push_back(b);
            break;
          }
        }
      }
      stats_.add_node_splits(w.polys.size(), stats_.splits - splits_before);
      placed_ += nodes_[id].count;
      check_limits();
      if (placed_ >= next_report) {
        progress("tree", double(placed_) / double(live_));
        next_report = placed_ + std::max<std::size_t>(1, live_ / 100);
      }
      w.polys.clear();
      w.polys.shrink_to_fit();
      if (!front.empty()) stack_.push_back({id, true, std::move(front), w.depth + 1, item.free_cuts});
      if (!back.empty())
        stack_.push_back({id, false, std::move(back), w.depth + 1, std::move(item.free_cuts)});
    }
  }
  kernel_->add_stats(own.stats);
  stats_.scoring_side_tests = own.stats.side_tests;
  if (scratch)
    for (const Scratch& local : *scratch) {
      kernel_->add_stats(local.stats);
      stats_.scoring_side_tests += local.stats.side_tests;
    }
  stats_.nodes = nodes_.size();
  shell_cache_.clear();
  shell_cache_.shrink_to_fit();
}

// ---------------------------------------------------------------------------------------------------
// 2a. Convex shells
//
// Why: a closed convex shell has every other face behind each face's plane, so an autopartition makes
// a chain of one node per plane, and the top-down build classifies every polygon of the node against
// every link of that chain. Nested shells are quadratic that way. Here such a shell is recognised as
// a whole and laid out as its chain directly; the only per-plane work left is a proof, for the group
// of all the other polygons at once, that they are strictly inside.
//
// Which shells: tessellated spheres are convex only up to rounding; about half the quads of a UV
// sphere fold inward by an ulp. So the test is on the component's surface after flipping every
// reflex edge: if the flipped surface M' bounds a convex body K, the component's triangles split into
// faces of M' (their planes support K: nothing of the shell is in front) and "reflex" triangles, chords
// of K whose planes have a few vertices of K in front, found exactly by a walk on M' (below).
//
// The certificate that M' bounds a convex body, all exact predicates on input doubles:
//  (1) the component is a closed oriented 2-manifold (every directed edge once, its reverse once, one
//      fan per vertex) with Euler characteristic 2, and the flips keep it one;
//  (2) a point c is strictly behind every face of M';
//  (3) every edge of M' is convex (the neighbour's apex on or behind the face's plane);
//  (4) a ray from c through a generic point meets exactly one face.
// By (2) the radial projection from c maps every face onto a positively oriented spherical triangle,
// so it is a branched covering of the sphere; (4) says its degree is 1, and Riemann-Hurwitz with
// Euler characteristic 2 then leaves no branch point: M' is embedded and star-shaped about c. With (3)
// its body is locally convex everywhere, hence convex (Tietze-Nakajima), and every face's plane
// supports it. The vertices of M' are the component's points, all on the boundary of K.
//
// The walk: for a plane P through a vertex s of K, the vertices strictly in front of P are connected
// to s through M' edges among themselves (the simplex method's argument: a vertex that is not a
// maximum of a linear function on a polytope has an improving neighbour, and every improving path ends
// on the maximal face, which M' triangulates connectedly). Since every fragment lies inside its input
// triangle, a fragment whose input triangle has no vertex in that set is on or behind P.
//
// Layout at the node: first one node per plane of the M' faces (coplanar faces share it), then the
// reflex triangles' planes in an order that lets each one's front neighbours (usually the other half
// of its quad) go into its front subtree without a split, then, below the last link, the subtree of
// everything else at the node. That rest is proven behind every link at once: a ball around it (its
// components' balls, or the vertices of pieces) on the inner side, decided in interval arithmetic,
// or, for a few polygons, by exact classification. A link it is not proven behind waits below the
// chain with it (a partial chain; with a face waiting, every chord waits too, since the chords'
// proof assumes the faces placed). All of this holds for any subset of the shell's triangles and for
// pieces of them (each lies inside its triangle), so the pieces of a cut shell are chains too.
// Anything the proofs cannot settle goes back to the general path.

void Builder::find_components() {
  const auto n = static_cast<uint32_t>(tris_.size());
  detail::BigVector<uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  {
    detail::BigVector<uint32_t> at_point(points_.size(), kNone);
    for (uint32_t t = 0; t < n; ++t)
      for (uint32_t p : tris_[t].point) {
        if (at_point[p] == kNone) {
          at_point[p] = t;
          continue;
        }
        const uint32_t a = find(at_point[p]), b = find(t);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the root is the smallest triangle
      }
  }
  component_of_.assign(n, kNone);
  for (uint32_t t = 0; t < n; ++t) {
    const uint32_t r = find(t);
    if (component_of_[r] == kNone) {
      component_of_[r] = static_cast<uint32_t>(components_.size());
      components_.emplace_back();
    }
    component_of_[t] = component_of_[r];
    ++components_[component_of_[t]].count;
  }
  uint32_t first = 0;
  for (Component& c : components_) c.first = first, first += c.count, c.count = 0;
  component_tris_.resize(n);
  for (uint32_t t = 0; t < n; ++t) {
    Component& c = components_[component_of_[t]];
    component_tris_[c.first + c.count++] = t;
  }
  for (Component& c : components_) {
    const uint32_t* tri = component_tris_.data() + c.first;
    glm::dvec3 lo = points_[tris_[tri[0]].point[0]], hi = lo;
    for (uint32_t i = 0; i < c.count; ++i)
      for (uint32_t p : tris_[tri[i]].point) lo = glm::min(lo, points_[p]), hi = glm::max(hi, points_[p]);
    c.center = 0.5 * lo + 0.5 * hi;
    for (uint32_t i = 0; i < c.count; ++i)
      for (uint32_t p : tris_[tri[i]].point)
        for (int a = 0; a < 3; ++a) {
          uint32_t& low = c.extreme[2 * a];
          uint32_t& high = c.extreme[2 * a + 1];
          if (i == 0 && p == tris_[tri[0]].point[0]) low = high = p;
          if (points_[p][a] < points_[low][a] || (points_[p][a] == points_[low][a] && p < low)) low = p;
          if (points_[p][a] > points_[high][a] || (points_[p][a] == points_[high][a] && p < high)) high = p;
        }
    double far = 0.0;
    for (uint32_t i = 0; i < c.count; ++i)
      for (uint32_t p : tris_[tri[i]].point) {
        const glm::dvec3 d = points_[p] - c.center;
        far = std::max(far, d.x * d.x + d.y * d.y + d.z * d.z);
      }
    c.radius = exact::distance_bound(far);
    // A closed surface has at least four triangles; a radius that is not finite cannot prove anything.
    c.eligible = c.count >= 4 && std::isfinite(c.radius);
    eligible_components_ += c.eligible;
  }
  component_count_.assign(components_.size(), 0);
  component_side_.assign(components_.size(), 0);
}

bool Builder::certify_convex_shell(uint32_t component, ConvexShell& shell) {
  const Component& comp = components_[component];
  const uint32_t* tri = component_tris_.data() + comp.first;
  const uint32_t faces = comp.count, half_edges = 3 * faces;
  // Local vertex ids in order of first use (point_local_ is reset by the caller).
  if (point_local_.empty()) point_local_.assign(points_.size(), kNone);
  shell.points.clear();
  for (uint32_t f = 0; f < faces; ++f)
    for (uint32_t p : tris_[tri[f]].point)
      if (point_local_[p] == kNone)
        point_local_[p] = static_cast<uint32_t>(shell.points.size()), shell.points.push_back(p);
  const auto vertices = static_cast<uint32_t>(shell.points.size());
  auto P = [&](uint32_t v) -> const glm::dvec3& { return points_[shell.points[v]]; };

  // Half-edge h = 3 f + k runs from corner k of face f to corner k + 1.
  std::vector<uint32_t> fv(half_edges), original(faces), twin(half_edges);
  for (uint32_t f = 0; f < faces; ++f) {
    original[f] = tri[f];
    for (int k = 0; k < 3; ++k) fv[3 * f + k] = point_local_[tris_[tri[f]].point[k]];
  }
  auto next = [](uint32_t h) { return h % 3 == 2 ? h - 2 : h + 1; };
  auto prev = [](uint32_t h) { return h % 3 == 0 ? h + 2 : h - 1; };

  // (1) Closed, oriented, manifold, Euler characteristic 2. Half-edges by origin (CSR); the twin of
  // u -> v is the one v -> u, which must exist once, as u -> v itself.
  std::vector<uint32_t> out_first(vertices + 1, 0), out_edges(half_edges);
  for (uint32_t h = 0; h < half_edges; ++h) ++out_first[fv[h] + 1];
  for (uint32_t v = 0; v < vertices; ++v) out_first[v + 1] += out_first[v];
  {
    std::vector<uint32_t> fill(out_first.begin(), out_first.end() - 1);
    for (uint32_t h = 0; h < half_edges; ++h) out_edges[fill[fv[h]]++] = h;
  }
  for (uint32_t h = 0; h < half_edges; ++h) {
    const uint32_t u = fv[h], v = fv[next(h)];
    uint32_t found = 0, same = 0;
    for (uint32_t i = out_first[v]; i < out_first[v + 1]; ++i)
      if (fv[next(out_edges[i])] == u) twin[h] = out_edges[i], ++found;
    for (uint32_t i = out_first[u]; i < out_first[u + 1]; ++i) same += fv[next(out_edges[i])] == v;
    if (found != 1 || same != 1) return false;  // a border, a flipped face or an edge used twice
  }
  if (int64_t(vertices) - int64_t(half_edges / 2) + int64_t(faces) != 2) return false;
  for (uint32_t v = 0; v < vertices; ++v) {
    const uint32_t start = out_edges[out_first[v]], degree = out_first[v + 1] - out_first[v];
    uint32_t h = start, fan = 0;
    do {
      h = twin[prev(h)];
      if (++fan > degree) return false;
    } while (h != start);
    if (fan != degree) return false;  // two fans meet at the vertex
  }

  // (3) Flip reflex edges until none is left. Each flip adds the positive volume of the tetrahedron of
  // its quad to the enclosed volume, so no configuration repeats; the budget only bounds the work.
  // Worklist: an edge is tested again only when a face beside it changes. The new diagonal of a flip
  // needs no test: its determinant is the flipped edge's with the sign reversed (an odd permutation of
  // the same four points), so it is strictly convex.
  auto reflex = [&](uint32_t h) {
    const uint32_t f = h - h % 3;
    return orient(P(fv[f]), P(fv[f + 1]), P(fv[f + 2]), P(fv[prev(twin[h])])) > 0;
  };
  auto flip = [&](uint32_t h) {
    const uint32_t g = twin[h], f1 = h - h % 3, f2 = g - g % 3;
    const uint32_t u = fv[h], v = fv[next(h)], x = fv[prev(h)], y = fv[prev(g)];
    if (x == y) return false;
    // The new edge x-y must not exist already: walk the fan of x.
    const uint32_t start = prev(h);  // x -> u
    uint32_t e = start, guard = 0;
    do {
      if (fv[next(e)] == y) return false;
      e = twin[prev(e)];
      if (++guard > half_edges) return false;
    } while (e != start);
    const uint32_t a1 = twin[next(h)], a2 = twin[prev(h)], b1 = twin[next(g)], b2 = twin[prev(g)];
    fv[f1] = x, fv[f1 + 1] = u, fv[f1 + 2] = y;  // (x, u, y)
    fv[f2] = y, fv[f2 + 1] = v, fv[f2 + 2] = x;  // (y, v, x)
    auto link = [&](uint32_t a, uint32_t b) { twin[a] = b, twin[b] = a; };
    link(f1, a2), link(f1 + 1, b1), link(f1 + 2, f2 + 2), link(f2, b2), link(f2 + 1, a1);
    original[f1 / 3] = original[f2 / 3] = kNone;
    return true;
  };
  {
    std::vector<uint32_t> work;
    std::vector<uint8_t> queued(half_edges, 0);
    for (uint32_t h = half_edges; h-- > 0;)
      if (h < twin[h]) work.push_back(h), queued[h] = 1;
    std::size_t flips = 0;
    while (!work.empty()) {
      const uint32_t h = work.back();
      work.pop_back();
      queued[h] = 0;
      if (!reflex(h)) continue;
      if (++flips > half_edges || !flip(h)) return false;
      const uint32_t f1 = h - h % 3, f2 = twin[f1 + 2] - 2;
      for (uint32_t e : {f1, f1 + 1, f2, f2 + 1}) {
        const uint32_t r = std::min(e, twin[e]);  // one half-edge per edge in the worklist
        if (!queued[r] && !queued[std::max(e, twin[e])]) work.push_back(r), queued[r] = 1;
      }
    }
  }

  // (2) The average of the vertices, strictly behind every face.
  glm::dvec3 sum(0.0);
  for (uint32_t v = 0; v < vertices; ++v) sum += P(v);
  shell.inside = in_exact_range(sum / double(vertices));
  const glm::dvec3& c = shell.inside;
  for (uint32_t f = 0; f < half_edges; f += 3)
    if (orient(P(fv[f]), P(fv[f + 1]), P(fv[f + 2]), c) >= 0) return false;

  // (4) The ray from c through the centre of face 0 (rounded: it need only be generic) meets one face.
  const glm::dvec3 q = in_exact_range((P(fv[0]) + P(fv[1]) + P(fv[2])) / 3.0);
  if (q == c) return false;
  uint32_t hits = 0;
  for (uint32_t f = 0; f < half_edges; f += 3) {
    const glm::dvec3 &a = P(fv[f]), &b = P(fv[f + 1]), &d = P(fv[f + 2]);
    const int s1 = orient(c, a, b, q);
    if (s1 < 0) continue;
    const int s2 = orient(c, b, d, q);
    if (s2 < 0) continue;
    const int s3 = orient(c, d, a, q);
    if (s3 < 0) continue;
    if (s1 == 0 || s2 == 0 || s3 == 0) return false;  // the ray grazes an edge: not generic
    ++hits;
  }
  if (hits != 1) return false;

  // Certified. Keep the edges of M' for the walks and sort the triangles into faces and chords.
  shell.adj_first.assign(vertices + 1, 0);
  for (uint32_t h = 0; h < half_edges; ++h) ++shell.adj_first[fv[h] + 1];
  for (uint32_t v = 0; v < vertices; ++v) shell.adj_first[v + 1] += shell.adj_first[v];
  shell.adj.resize(half_edges);
  {
    std::vector<uint32_t> fill(shell.adj_first.begin(), shell.adj_first.end() - 1);
    for (uint32_t h = 0; h < half_edges; ++h) shell.adj[fill[fv[h]]++] = fv[next(h)];
  }
  shell.hull_tris.clear();
  for (uint32_t f = 0; f < faces; ++f)
    if (original[f] != kNone) shell.hull_tris.push_back(original[f]);
  std::sort(shell.hull_tris.begin(), shell.hull_tris.end());
  shell.reflex_tris.clear();
  std::set_difference(tri, tri + faces, shell.hull_tris.begin(), shell.hull_tris.end(),
                      std::back_inserter(shell.reflex_tris));
  return true;
}

// Per node: which components have polygons here, and how many.
void Builder::group_node(const std::vector<uint32_t>& polys) {
  for (uint32_t c : touched_) component_count_[c] = 0;
  touched_.clear();
  for (uint32_t p : polys) {
    const uint32_t c = component_of_[store_.polygons[p].tri];
    if (component_count_[c]++ == 0) touched_.push_back(c);
  }
}

void Builder::retire(uint32_t component) {
  Component& c = components_[component];
  if (!c.eligible) return;
  c.eligible = false;
  --eligible_components_;
  if (!shell_cache_.empty()) shell_cache_[component].reset();
}

// The certificate, computed once per component and kept until the shell is laid out or cut.
const ConvexShell* Builder::shell_of(uint32_t component) {
  Component& c = components_[component];
  if (!c.eligible) return nullptr;
  if (shell_cache_.empty()) shell_cache_.resize(components_.size());
  if (c.certified < 0) {
    auto shell = std::make_unique<ConvexShell>();
    const bool ok = certify_convex_shell(component, *shell);
    for (uint32_t p : shell->points) point_local_[p] = kNone;
    c.certified = ok;
    if (ok) shell_cache_[component] = std::move(shell);
  }
  if (!c.certified) {
    retire(component);
    return nullptr;
  }
  return shell_cache_[component].get();
}

bool Builder::try_convex_chain(Work& w) {
  // Any component with polygons here qualifies: the pieces of a certified shell (a subset of its
  // triangles, some of them cut) keep every property the chain relies on, since each piece lies inside
  // its triangle (faces on supporting planes, chords with exact front sets). Take the largest one:
  // the others must fit inside it.
  uint32_t best = kNone;
  for (uint32_t c : touched_) {
    const Component& k = components_[c];
    if (k.eligible && (best == kNone || k.radius > components_[best].radius ||
                       (k.radius == components_[best].radius && c < best)))
      best = c;
  }
  // The planning below is linear in the shell's size: not worth it for a few leftover pieces (the front
  // subtrees of chords, usually one triangle), which the general path places as cheaply.
  if (best == kNone || component_count_[best] < std::max<uint32_t>(8, components_[best].count / 64))
    return false;

  // The ball that holds everything else here: the balls of the components wholly here, and the
  // vertices (padded by their rounding) of the pieces of the others, which may be far smaller.
  bool others = false;
  glm::dvec3 lo(0.0), hi(0.0);
  auto cover = [&](const glm::dvec3& klo, const glm::dvec3& khi) {
    lo = others ? glm::min(lo, klo) : klo;
    hi = others ? glm::max(hi, khi) : khi;
    others = true;
  };
  bool pieces = false;
  for (uint32_t c : touched_) {
    if (c == best) continue;
    const Component& k = components_[c];
    if (component_count_[c] < k.count) {
      pieces = true;
      continue;
    }
    cover(k.center - glm::dvec3(k.radius), k.center + glm::dvec3(k.radius));
  }
  auto piece = [&](uint32_t p) {
    const uint32_t t = store_.polygons[p].tri, c = component_of_[t];
    return c != best && component_count_[c] < components_[c].count;
  };
  if (pieces)
    for (uint32_t p : w.polys)
      if (piece(p)) {
        const auto& P = store_.polygons[p];
        for (uint32_t i = 0; i < P.count; ++i) {
          const glm::dvec3& x = position_of(store_.vertex[P.first + i]);
          cover(x, x);
        }
      }
  const glm::dvec3 ball_center = 0.5 * lo + 0.5 * hi;
  double ball_radius = 0.0;
  auto reach = [&](const glm::dvec3& x, double r) {
    const glm::dvec3 d = x - ball_center;
    ball_radius =
        std::max(ball_radius, std::nextafter(exact::distance_bound(d.x * d.x + d.y * d.y + d.z * d.z) + r,
                                             HUGE_VAL));  // rounded up
  };
  for (uint32_t c : touched_)
    if (c != best && component_count_[c] == components_[c].count)
      reach(components_[c].center, components_[c].radius);
  if (pieces) {
    if (position_error_ < 0)
      position_error_ = 2.0 * kernel_->position_error();  // per coordinate, so x2 > sqrt 3
    for (uint32_t p : w.polys)
      if (piece(p)) {
        const auto& P = store_.polygons[p];
        for (uint32_t i = 0; i < P.count; ++i)
          reach(position_of(store_.vertex[P.first + i]), position_error_);
      }
  }
  if (others && !std::isfinite(ball_radius)) return false;

  const ConvexShell* certified = shell_of(best);
  if (!certified) return false;
  const ConvexShell& shell = *certified;
  struct ResetLocal {  // point_local_ back to kNone on every way out
    detail::BigVector<uint32_t>& local;
    const std::vector<uint32_t>& points;
    ~ResetLocal() {
      for (uint32_t p : points) local[p] = kNone;
    }
  } reset_local{point_local_, shell.points};
  for (uint32_t v = 0; v < shell.points.size(); ++v) point_local_[shell.points[v]] = v;
  if (tri_poly_.empty()) tri_poly_.assign(tris_.size(), kNone);
  std::vector<uint32_t> here;  // the shell's triangles with a piece at this node (one piece each)
  for (uint32_t p : w.polys) {
    const uint32_t t = store_.polygons[p].tri;
    if (component_of_[t] != best) continue;
    assert(tri_poly_[t] == kNone && "the two parts of a cut go to different subtrees");
    here.push_back(t), tri_poly_[t] = p;
  }
  struct ResetHere {
    detail::BigVector<uint32_t>& poly;
    const std::vector<uint32_t>& tris;
    ~ResetHere() {
      for (uint32_t t : tris) poly[t] = kNone;
    }
  } reset_here{tri_poly_, here};
  auto present = [&](const std::vector<uint32_t>& all) {
    std::vector<uint32_t> out;
    for (uint32_t t : all)
      if (tri_poly_[t] != kNone) out.push_back(t);
    return out;
  };
  const glm::dvec3& inside = shell.inside;

  // A chain link: a plane, the triangles on it, and the sign o that turns the plane's own orientation
  // (the first triangle merged into it) into the shell's: o * side > 0 is outside.
  struct Link {
    uint32_t plane;
    int o;
    uint32_t first, count;  // its triangles in link_tris
    bool laid = true;       // false: the rest is not proven behind it, the link waits below the chain
  };
  auto make_links = [&](const std::vector<uint32_t>& tris, std::vector<Link>& links,
                        std::vector<uint32_t>& link_tris) {
    std::vector<std::pair<uint32_t, uint32_t>> by_plane;  // (plane, triangle)
    by_plane.reserve(tris.size());
    for (uint32_t t : tris) by_plane.emplace_back(tris_[t].plane, t);
    std::sort(by_plane.begin(), by_plane.end());
    links.clear();
    link_tris.clear();
    for (std::size_t i = 0; i < by_plane.size(); ++i) {
      if (i > 0 && by_plane[i].first == by_plane[i - 1].first) continue;
      links.push_back({by_plane[i].first, 0, 0, 0, true});
      links.back().first = by_plane[i].second;  // smallest triangle, for the order below
    }
    std::sort(links.begin(), links.end(), [](const Link& a, const Link& b) { return a.first < b.first; });
    std::unordered_map<uint32_t, uint32_t> index;  // plane -> link
    index.reserve(links.size());
    for (uint32_t i = 0; i < links.size(); ++i) index.emplace(links[i].plane, i);
    for (const auto& pt : by_plane) ++links[index[pt.first]].count;
    uint32_t first = 0;
    for (Link& l : links) l.first = first, first += l.count, l.count = 0;
    link_tris.resize(by_plane.size());
    for (uint32_t t : tris) {
      Link& l = links[index[tris_[t].plane]];
      link_tris[l.first + l.count++] = t;
    }
  };
  // o from the inside point: it is off every plane of the chain for the hull faces (strictly behind)
  // and must be for the chords too.
  auto orientation = [&](const Link& l, uint32_t t) {
    const auto& pp = kernel_->plane_points(l.plane);
    const auto& tp = tris_[t].point;
    const int st = orient(points_[tp[0]], points_[tp[1]], points_[tp[2]], inside);
    if (pp[0] == tp[0] && pp[1] == tp[1] && pp[2] == tp[2]) return st == 0 ? 0 : 1;
    return st * orient(points_[pp[0]], points_[pp[1]], points_[pp[2]], inside);
  };
  // The rest is proven behind a link by its ball or, when it is a few polygons (a wall through the
  // shell, say), by classifying it exactly.
  std::vector<uint32_t> rest;
  rest.reserve(w.polys.size() - here.size());
  for (uint32_t p : w.polys)
    if (component_of_[store_.polygons[p].tri] != best) rest.push_back(p);
  std::size_t exact_budget = 16 * std::size_t(here.size()) + 4096;  // polygons classified
  std::vector<int> sides;
  auto rest_behind = [&](const Link& l) {
    if (rest.empty() || kernel_->ball_on_side(l.plane, ball_center, ball_radius, -l.o)) return true;
    if (rest.size() > 64 || exact_budget < rest.size()) return false;
    exact_budget -= rest.size();
    const Placement inward = l.o > 0 ? Placement::Back : Placement::Front;
    for (uint32_t p : rest)
      if (classify(p, l.plane, sides) != inward) return false;
    return true;
  };
  auto prove = [&](std::vector<Link>& links, const std::vector<uint32_t>& link_tris) {
    std::size_t laid = 0;
    for (Link& l : links) {
      l.o = orientation(l, link_tris[l.first]);
      l.laid = l.o != 0 && rest_behind(l);
      laid += l.laid;
    }
    return laid;
  };
  std::vector<Link> hull, chords;
  std::vector<uint32_t> hull_tris, chord_tris;
  make_links(present(shell.hull_tris), hull, hull_tris);
  make_links(present(shell.reflex_tris), chords, chord_tris);
  const std::size_t hull_laid = prove(hull, hull_tris);
  // The chords rely on every face of K being placed above them: with a face waiting, they wait too.
  const bool chords_too = hull_laid == hull.size();
  const std::size_t chords_laid = chords_too ? prove(chords, chord_tris) : 0;
  if (!chords_too)
    for (Link& l : chords) l.laid = false;
  // A short partial chain is not worth its planning (linear in the shell): leave it to the general
  // path, which will split the rest off first.
  if (4 * (hull_laid + chords_laid) < hull.size() + chords.size()) return false;

  // The chords: for each, the vertices of K in front of its plane (the walk), the triangles that touch
  // them (the only ones that can be anywhere but on or behind), and among those the ones that would be
  // cut: they should get their own link first. Every chord triangle is still whole here.
  const auto nchords = static_cast<uint32_t>(chords.size());
  const auto nreflex = static_cast<uint32_t>(shell.reflex_tris.size());
  auto reflex_index = [&](uint32_t t) {
    return static_cast<uint32_t>(std::lower_bound(shell.reflex_tris.begin(), shell.reflex_tris.end(), t) -
                                 shell.reflex_tris.begin());
  };
  std::vector<uint32_t> chord_of(nreflex, kNone);  // reflex triangle -> its link (kNone: not here)
  for (uint32_t l = 0; l < nchords; ++l)
    for (uint32_t i = 0; i < chords[l].count; ++i)
      chord_of[reflex_index(chord_tris[chords[l].first + i])] = l;
  // Reflex triangles at each vertex of K (CSR), and their corners as local vertices.
  const auto nvertices = static_cast<uint32_t>(shell.points.size());
  std::vector<uint32_t> corner(3 * nreflex), at_first(nvertices + 1, 0), at(3 * nreflex);
  for (uint32_t i = 0; i < nreflex; ++i)
    for (int k = 0; k < 3; ++k)
      ++at_first[(corner[3 * i + k] = point_local_[tris_[shell.reflex_tris[i]].point[k]]) + 1];
  for (uint32_t v = 0; v < nvertices; ++v) at_first[v + 1] += at_first[v];
  {
    std::vector<uint32_t> fill(at_first.begin(), at_first.end() - 1);
    for (uint32_t i = 0; i < 3 * nreflex; ++i) at[fill[corner[i]]++] = i / 3;
  }
  // Per link, the touching triangles and whether each would be cut (else it is wholly in front). The
  // signs are taken against the link's first triangle, whose plane is the link's and whose orientation
  // is outward; each vertex's sign is computed once per link.
  struct Candidate {
    uint32_t reflex;
    bool spanning;
  };
  std::vector<uint32_t> cand_first(nchords + 1, 0);
  std::vector<Candidate> cand;
  std::vector<std::pair<uint32_t, uint32_t>> blocks;  // (blocking link, blocked link)
  std::vector<uint32_t> stamp(nvertices, kNone), seen(nreflex, kNone), front, queue;
  std::vector<int8_t> sign(nvertices, 0);
  std::size_t budget = 32 * std::size_t(components_[best].count) + 4096;  // walk steps and candidates
  for (uint32_t l = 0; l < nchords; ++l) {
    const Link& link = chords[l];
    if (!link.laid) {
      cand_first[l + 1] = static_cast<uint32_t>(cand.size());
      continue;
    }
    const uint32_t own = reflex_index(chord_tris[link.first]);
    const glm::dvec3 &a = points_[shell.points[corner[3 * own]]],
                     &b = points_[shell.points[corner[3 * own + 1]]],
                     &d = points_[shell.points[corner[3 * own + 2]]];
    auto side = [&](uint32_t v) {
      if (stamp[v] != l)
        stamp[v] = l, sign[v] = static_cast<int8_t>(orient(a, b, d, points_[shell.points[v]]));
      return sign[v];
    };
    for (int k = 0; k < 3; ++k) stamp[corner[3 * own + k]] = l, sign[corner[3 * own + k]] = 0;
    front.clear();
    queue.assign(1, corner[3 * own]);
    for (std::size_t qi = 0; qi < queue.size(); ++qi) {
      const uint32_t v = queue[qi];
      for (uint32_t e = shell.adj_first[v]; e < shell.adj_first[v + 1]; ++e) {
        const uint32_t u = shell.adj[e];
        if (stamp[u] == l) continue;
        if (budget-- == 0) return false;
        if (side(u) > 0) front.push_back(u), queue.push_back(u);
      }
    }
    for (uint32_t v : front)
      for (uint32_t e = at_first[v]; e < at_first[v + 1]; ++e) {
        const uint32_t i = at[e];
        if (seen[i] == l || chord_of[i] == l || tri_poly_[shell.reflex_tris[i]] == kNone) continue;
        seen[i] = l;
        if (budget-- == 0) return false;
        const bool spanning =
            side(corner[3 * i]) < 0 || side(corner[3 * i + 1]) < 0 || side(corner[3 * i + 2]) < 0;
        cand.push_back({i, spanning});
        if (spanning) blocks.emplace_back(chord_of[i], l);
      }
    cand_first[l + 1] = static_cast<uint32_t>(cand.size());
  }

  // All proven: lay the chain out.
  ++stats_.convex_shells;
  stats_.convex_shell_triangles += here.size();
  int32_t parent = w.parent;
  bool parent_front = w.front_side;
  std::size_t depth = w.depth;
  auto chain_node = [&](const Link& l) {
    const int32_t id = add_node(parent, parent_front, depth, l.plane);
    parent = id;
    parent_front = l.o < 0;  // the inner side
    ++depth;
    return id;
  };
  for (const Link& l : hull) {
    if (!l.laid) {
      for (uint32_t k = 0; k < l.count; ++k) rest.push_back(tri_poly_[hull_tris[l.first + k]]);
      stats_.convex_shell_triangles -= l.count;
      continue;
    }
    const int32_t id = chain_node(l);
    for (uint32_t k = 0; k < l.count; ++k) add_to_node(id, tri_poly_[hull_tris[l.first + k]]);
    placed_ += l.count;
  }

  // Chords in dependency order (Kahn; the smallest ready link first; a cycle is broken at its smallest
  // link, and exact classification then splits what it must).
  std::vector<std::vector<uint32_t>> fragments(nreflex);
  for (uint32_t i = 0; i < nreflex; ++i)
    if (tri_poly_[shell.reflex_tris[i]] != kNone) fragments[i].push_back(tri_poly_[shell.reflex_tris[i]]);
  std::vector<uint32_t> left(nchords), blocked_by(nchords, 0), dep_first(nchords + 1, 0), deps;
  for (uint32_t l = 0; l < nchords; ++l) left[l] = chords[l].count;
  std::sort(blocks.begin(), blocks.end());
  blocks.erase(std::unique(blocks.begin(), blocks.end()), blocks.end());
  for (const auto& b : blocks) ++blocked_by[b.second], ++dep_first[b.first + 1];
  for (uint32_t l = 0; l < nchords; ++l) dep_first[l + 1] += dep_first[l];
  deps.reserve(blocks.size());
  for (const auto& b : blocks) deps.push_back(b.second);  // sorted by blocking link: CSR order
  std::vector<uint8_t> done(nchords, 0);
  std::set<uint32_t> ready;
  for (uint32_t l = 0; l < nchords; ++l)
    if (blocked_by[l] == 0 && chords[l].laid) ready.insert(l);
  auto finish = [&](uint32_t l) {
    done[l] = 1;
    ready.erase(l);
    for (uint32_t e = dep_first[l]; e < dep_first[l + 1]; ++e)
      if (!done[deps[e]] && --blocked_by[deps[e]] == 0) ready.insert(deps[e]);
  };
  // Reflex triangle i has no fragment left in the chain: its link may be done without a node.
  auto placed_out = [&](uint32_t i) {
    const uint32_t l = chord_of[i];
    if (--left[l] == 0 && !done[l]) finish(l);
  };
  for (uint32_t l = 0; l < nchords; ++l)
    if (!chords[l].laid) finish(l);  // waits below the chain with the rest; blocks nothing
  uint32_t next_unprocessed = 0;
  std::vector<uint32_t> keep;
  for (;;) {
    uint32_t l;
    if (!ready.empty()) {
      l = *ready.begin();
    } else {
      while (next_unprocessed < nchords && done[next_unprocessed]) ++next_unprocessed;
      if (next_unprocessed == nchords) break;
      l = next_unprocessed;
    }
    const Link& link = chords[l];
    const int32_t id = chain_node(link);
    for (uint32_t k = 0; k < link.count; ++k) {
      auto& f = fragments[reflex_index(chord_tris[link.first + k])];
      if (f.empty()) continue;
      for (uint32_t p : f) add_to_node(id, p);
      f.clear();
      --left[l];
    }
    std::vector<uint32_t> outer;
    const Placement outward = link.o > 0 ? Placement::Front : Placement::Back;
    for (uint32_t e = cand_first[l]; e < cand_first[l + 1]; ++e) {
      const uint32_t i = cand[e].reflex;
      auto& f = fragments[i];
      if (f.empty()) continue;
      if (!cand[e].spanning) {  // its triangle is on or in front, so is every piece of it, and not on
        outer.insert(outer.end(), f.begin(), f.end());
        f.clear();
        placed_out(i);
        continue;
      }
      keep.clear();
      for (uint32_t p : f) {
        const Placement where = classify(p, link.plane, sides);
        if (where == Placement::Coplanar) {
          add_to_node(id, p);
        } else if (where == Placement::Spanning) {
          uint32_t fp, bp;
          split(p, link.plane, sides, &fp, &bp);
          outer.push_back(link.o > 0 ? fp : bp);
          keep.push_back(link.o > 0 ? bp : fp);
        } else if (where == outward) {
          outer.push_back(p);
        } else {
          keep.push_back(p);
        }
      }
      f.assign(keep.begin(), keep.end());
      if (f.empty()) placed_out(i);
    }
    placed_ += nodes_[id].count;
    if (!done[l]) finish(l);
    if (!outer.empty()) stack_.push_back({id, link.o > 0, std::move(outer), depth, {}});
  }

  // The rest, behind every link of the chain, and whatever of the shell waits with it.
  const std::size_t others_count = rest.size();
  for (const auto& f : fragments) rest.insert(rest.end(), f.begin(), f.end());
  stats_.convex_shell_triangles -= rest.size() - others_count;
  if (!rest.empty()) stack_.push_back({parent, parent_front, std::move(rest), depth, {}});
  return true;
}

// ---------------------------------------------------------------------------------------------------
// 3. Unique vertices along lines, T-junction repair

// Which geometric line an edge lies on: an input edge (its welded end points) or the intersection of
// the triangle's plane with a cutting plane.
uint64_t Builder::line_key(uint32_t tri, uint32_t label) const {
  const InputTriangle& t = tris_[tri];
  if (label & kInputEdge) {
    uint32_t k = label & 3u;
    uint32_t p = t.point[k], q = t.point[(k + 1) % 3];
    return (uint64_t(std::min(p, q)) << 32) | std::max(p, q);
  }
  // Plane lines: tag the high bit so they never collide with point pairs (ids < 2^31).
  return (uint64_t(0x80000000u | t.plane) << 32) | label;
}

void Builder::repair_tjunctions() {
  // Every edge of every node polygon (node_polys_ is in node order): its line, and per line every
  // vertex that ends an edge on it (CSR).
  FlatMap<uint64_t, U64Hash> line_ids(node_polys_.size() * 2);
  std::vector<uint32_t> edge_line, line_first(1, 0);
  edge_line.reserve(3 * node_polys_.size());
  for (uint32_t p : node_polys_) {
    const auto& P = store_.polygons[p];
    for (uint32_t i = 0; i < P.count; ++i) {
      const auto next = static_cast<uint32_t>(line_first.size() - 1);
      const uint32_t l = line_ids.insert(line_key(P.tri, store_.label[P.first + i]), next);
      if (l == next) line_first.push_back(0);
      line_first[l + 1] += 2;
      edge_line.push_back(l);
    }
  }
  const auto lines = static_cast<uint32_t>(line_first.size() - 1);
  for (uint32_t l = 0; l < lines; ++l) line_first[l + 1] += line_first[l];
  std::vector<uint32_t> line_vertex(line_first[lines]);
  {
    std::vector<uint32_t> fill(line_first.begin(), line_first.end() - 1);
    std::size_t e = 0;
    for (uint32_t p : node_polys_) {
      const auto& P = store_.polygons[p];
      for (uint32_t i = 0; i < P.count; ++i, ++e) {
        line_vertex[fill[edge_line[e]]++] = store_.vertex[P.first + i];
        line_vertex[fill[edge_line[e]]++] = store_.vertex[P.first + (i + 1) % P.count];
      }
    }
  }

  // Sort each line's vertices exactly along its dominant axis; equal points (different definitions of
  // one point) are merged with a union-find whose root is the smallest id, so the result is
  // independent of processing order. A line with two vertices (an edge nobody split) has nothing to
  // sort, and its two end points differ: a split makes a vertex only strictly inside an edge.
  detail::BigVector<uint32_t> parent(defs_.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  std::vector<uint32_t> line_size(lines);
  bool merged = false;
  for (uint32_t l = 0; l < lines; ++l) {
    uint32_t* vs = line_vertex.data() + line_first[l];
    uint32_t* end = line_vertex.data() + line_first[l + 1];
    std::sort(vs, end);
    end = std::unique(vs, end);
    line_size[l] = static_cast<uint32_t>(end - vs);
    if (line_size[l] <= 2) continue;
    // Dominant axis from the two approximate extremes; it is exactly non-zero for any real edge.
    glm::dvec3 a = position_of(vs[0]), d(0.0);
    for (const uint32_t* v = vs; v != end; ++v) {
      glm::dvec3 e = position_of(*v) - a;
      if (glm::length(e) > glm::length(d)) d = e;
    }
    glm::dvec3 ad = glm::abs(d);
    int axis = ad.x >= ad.y ? (ad.x >= ad.z ? 0 : 2) : (ad.y >= ad.z ? 1 : 2);
    std::stable_sort(vs, end, [&](uint32_t u, uint32_t v) {
      return kernel_->compare_coordinate(axis, defs_[u], defs_[v]) < 0;
    });
    for (const uint32_t* v = vs + 1; v != end; ++v) {
      if (kernel_->compare_coordinate(axis, defs_[v[-1]], defs_[*v]) == 0) {
        uint32_t a0 = find(v[-1]), a1 = find(*v);
        if (a0 != a1) parent[std::max(a0, a1)] = std::min(a0, a1), merged = true;
      }
    }
  }
  merged_into_.resize(parent.size());
  for (uint32_t v = 0; v < parent.size(); ++v) merged_into_[v] = find(v);
  if (merged) {
    for (uint32_t l = 0; l < lines; ++l) {
      uint32_t* vs = line_vertex.data() + line_first[l];
      for (uint32_t i = 0; i < line_size[l]; ++i) vs[i] = merged_into_[vs[i]];
      line_size[l] =
          static_cast<uint32_t>(std::unique(vs, vs + line_size[l]) - vs);  // merged ones are adjacent
    }
  }

  // Rewrite every polygon: canonical vertices, and on each edge the line's vertices strictly between
  // its end points, in order; then drop zero-length edges left by merged vertices.
  final_node_first_.assign(nodes_.size() + 1, 0);
  final_tri_.clear();
  final_first_.assign(1, 0);
  final_vertex_.clear();
  final_line_.clear();
  std::size_t e = 0;
  std::vector<uint32_t> out_v, out_l;
  for (std::size_t n = 0; n < nodes_.size(); ++n) {
    for (uint32_t k = 0; k < nodes_[n].count; ++k) {
      const auto& P = store_.polygons[node_polys_[nodes_[n].first + k]];
      out_v.clear();
      out_l.clear();
      for (uint32_t i = 0; i < P.count; ++i, ++e) {
        const uint32_t u = merged_into_[store_.vertex[P.first + i]];
        const uint32_t v = merged_into_[store_.vertex[P.first + (i + 1) % P.count]];
        const uint32_t l = edge_line[e];
        out_v.push_back(u);
        out_l.push_back(l);
        if (line_size[l] <= 2) continue;
        const uint32_t* vs = line_vertex.data() + line_first[l];
        const auto iu = std::find(vs, vs + line_size[l], u) - vs,
                   iv = std::find(vs, vs + line_size[l], v) - vs;
        if (iu < iv) {
          for (auto j = iu + 1; j < iv; ++j) out_v.push_back(vs[j]), out_l.push_back(l);
        } else {
          for (auto j = iu - 1; j > iv; --j) out_v.push_back(vs[j]), out_l.push_back(l);
        }
        stats_.tjunction_vertices += std::size_t(std::abs(iv - iu) - 1);
      }
      const std::size_t before = final_vertex_.size();
      for (std::size_t i = 0; i < out_v.size(); ++i) {
        if (out_v[i] == out_v[(i + 1) % out_v.size()]) continue;
        final_vertex_.push_back(out_v[i]);
        final_line_.push_back(out_l[i]);
      }
      if (final_vertex_.size() - before < 3) {
        final_vertex_.resize(before);
        final_line_.resize(before);
        continue;
      }
      final_tri_.push_back(P.tri);
      final_first_.push_back(static_cast<uint32_t>(final_vertex_.size()));
    }
    final_node_first_[n + 1] = static_cast<uint32_t>(final_tri_.size());
  }
}

// ---------------------------------------------------------------------------------------------------
// 4. Output

// Ear clipping of a convex polygon with collinear runs. A corner is strict when its two edges lie on
// different lines; the ear at a strict corner has positive area. Pick an ear that leaves at least three
// strict corners (or a triangle), which always exists while four or more vertices remain.
// v and line are consumed (the caller's scratch).
void triangulate(std::vector<uint32_t>& v, std::vector<uint64_t>& line, uint64_t next_line,
                 std::vector<std::array<uint32_t, 3>>& out) {
  while (v.size() > 3) {
    const std::size_t n = v.size();
    auto strict = [&](std::size_t i) { return line[(i + n - 1) % n] != line[i]; };
    std::size_t corners = 0;
    for (std::size_t i = 0; i < n; ++i) corners += strict(i);
    std::size_t pick = n;
    for (std::size_t i = 0; i < n && pick == n; ++i) {
      if (!strict(i)) continue;
      std::size_t prev = (i + n - 1) % n, next = (i + 1) % n;
      std::size_t after = corners - 1 + !strict(prev) + !strict(next);
      if (after >= 3) pick = i;
    }
    if (pick == n) return;  // cannot happen for a non-degenerate polygon
    std::size_t prev = (pick + n - 1) % n, next = (pick + 1) % n;
    out.push_back({v[prev], v[pick], v[next]});
    line[prev] = next_line++;  // the diagonal prev -> next is a new line
    v.erase(v.begin() + static_cast<std::ptrdiff_t>(pick));
    line.erase(line.begin() + static_cast<std::ptrdiff_t>(pick));
  }
  bool ok = line[0] != line[1] && line[1] != line[2] && line[2] != line[0];
  if (ok) out.push_back({v[0], v[1], v[2]});
}

void Builder::emit_model(BuildResult& result) {
  BspModel& model = result.model;
  detail::ModelAssembler assembler(scene_, model);
  // Upper bounds: every output vertex is some polygon's corner, and k corners make k - 2 triangles.
  assembler.reserve(final_vertex_.size(), final_vertex_.size() - 2 * final_tri_.size());

  // Attributes of each input object, defaults filled in.
  std::vector<std::vector<detail::VertexAttributes>> attrs(scene_.objects.size());
  for (std::size_t oi = 0; oi < scene_.objects.size(); ++oi)
    if (scene_.objects[oi].translucent) attrs[oi] = detail::object_attributes(scene_.objects[oi].mesh);

  // An output vertex is a geometric vertex plus where its attributes come from: a corner's own
  // attribute vertex, an input edge's two attribute vertices (shared with the neighbour across the
  // edge when it has the same ones), or the triangle's interior.
  struct OutKey {
    uint32_t geom, kind, object, a, b;  // kind 0: corner (a = attribute vertex), 1: edge (a, b), 2: interior (a = tri)
    Key128 packed() const {
      return {uint64_t(kind) << 62 | uint64_t(object) << 32 | geom, uint64_t(a) << 32 | b};
    }
  };
  if (scene_.objects.size() >= (std::size_t(1) << 30)) throw BuildError(scene_.source + ": too many objects");
  FlatMap<Key128, Key128Hash> out_ids(final_vertex_.size());
  std::vector<VertexDef> out_defs;
  std::vector<uint32_t> out_geom;
  detail::reserve_huge(out_defs, final_vertex_.size());
  detail::reserve_huge(out_geom, final_vertex_.size());
  auto output_vertex = [&](uint32_t tri, uint32_t g) -> uint32_t {
    const InputTriangle& t = tris_[tri];
    const VertexDef& d = defs_[g];
    const uint32_t obj = t.object;
    OutKey key{g, 2, obj, tri, 0};
    int corner = -1, edge = -1;
    for (int k = 0; k < 3; ++k) {
      if (d.kind == VertexKind::Input && d.a == t.point[k]) corner = k;
      uint32_t p = t.point[k], q = t.point[(k + 1) % 3];
      if (d.kind == VertexKind::EdgePlane && d.a == std::min(p, q) && d.b == std::max(p, q)) edge = k;
    }
    const auto& mesh = scene_.objects[obj].mesh;
    if (corner >= 0) {
      key = {g, 0, obj, t.attr[corner], 0};
    } else if (edge >= 0) {
      uint32_t ap = t.attr[edge], aq = t.attr[(edge + 1) % 3];
      // Order the attribute pair by welded point so both neighbours build the same key and weights.
      if (t.point[edge] > t.point[(edge + 1) % 3]) std::swap(ap, aq);
      key = {g, 1, obj, ap, aq};
    }
    const uint32_t known = out_ids.find(key.packed());
    if (known != kNone) return known;

    glm::dvec3 pos = position_of(g);
    detail::VertexAttributes va;
    const auto& A = attrs[obj];
    if (corner >= 0) {
      va = A[t.attr[corner]];
    } else if (edge >= 0) {
      const glm::dvec3 &p = mesh.positions[key.a], &q = mesh.positions[key.b];
      glm::dvec3 e = q - p;
      double s = glm::dot(pos - p, e) / glm::dot(e, e);
      s = std::min(1.0, std::max(0.0, s));
      const auto &ap = A[key.a], &aq = A[key.b];
      float f = static_cast<float>(s);
      // Not renormalised: the rasteriser interpolates the parent's normals linearly, so the split
      // vertex must carry exactly that linear value for lit shading to match.
      va.normal = glm::mix(ap.normal, aq.normal, f);
      va.color = glm::mix(ap.color, aq.color, f);
      va.uv = glm::mix(ap.uv, aq.uv, f);
    } else {
      va = detail::interpolate_attributes(pos, mesh.positions[t.attr[0]], mesh.positions[t.attr[1]],
                                          mesh.positions[t.attr[2]], A[t.attr[0]], A[t.attr[1]], A[t.attr[2]]);
    }
    uint32_t id = assembler.add_vertex(pos, va);
    out_ids.insert(key.packed(), id);
    out_defs.push_back(d);
    out_geom.push_back(g);
    return id;
  };

  std::vector<int32_t> order_of;
  const std::vector<int32_t> preorder = detail::preorder(nodes_, root_, order_of);
  detail::reserve_huge(model.nodes, preorder.size());
  model.nodes.resize(preorder.size());
  uint64_t next_line = uint64_t(1) << 40;  // diagonal labels, distinct from all line ids
  std::vector<std::array<uint32_t, 3>> tris;
  std::vector<uint32_t> poly_vertex;
  std::vector<uint64_t> poly_line;
  for (std::size_t i = 0; i < preorder.size(); ++i) {
    const BuildNode& bn = nodes_[preorder[i]];
    BspNode& node = model.nodes[i];
    const auto& pp = kernel_->plane_points(bn.plane);
    const glm::dvec3 defining[3] = {points_[pp[0]], points_[pp[1]], points_[pp[2]]};
    detail::set_node_plane(scene_, kernel_->plane_equation(bn.plane), defining, bn, order_of, node);
    node.first_triangle = static_cast<uint32_t>(model.indices.size() / 3);
    for (uint32_t k = final_node_first_[preorder[i]]; k < final_node_first_[preorder[i] + 1]; ++k) {
      const uint32_t tri = final_tri_[k];
      poly_vertex.assign(final_vertex_.begin() + final_first_[k],
                         final_vertex_.begin() + final_first_[k + 1]);
      poly_line.assign(final_line_.begin() + final_first_[k], final_line_.begin() + final_first_[k + 1]);
      tris.clear();
      next_line += poly_vertex.size();
      triangulate(poly_vertex, poly_line, next_line - poly_vertex.size(), tris);
      ++stats_.polygons;
      const InputTriangle& t = tris_[tri];
      for (const auto& tr : tris) {
        uint32_t a = output_vertex(tri, tr[0]), b = output_vertex(tri, tr[1]), c = output_vertex(tri, tr[2]);
        assembler.add_triangle(a, b, c, t.object, t.source);
      }
    }
    node.triangle_count = static_cast<uint32_t>(model.indices.size() / 3) - node.first_triangle;
    if (i % 1024 == 0) progress("output", double(i) / double(preorder.size()));
  }
  model.root = preorder.empty() ? kNoChild : 0;
  const std::vector<glm::dvec3> opaque_points = assembler.finish_with_opaque_objects(scene_);
  stats_.fragments = model.translucent_triangles;
  if (options_.exact_vertices) {
    // Opaque vertices are not in the tree; their exact positions are their stored ones.
    result.exact_vertices = kernel_->exact_points(out_defs, opaque_points, vertex_planes(out_geom));
  }
}

// Planes known to contain each geometric vertex, by construction: the planes of the triangles at an
// input point, the cutting plane and every plane through both end points of a cut edge, the three
// planes of a three-plane vertex, and the union over vertices merged into one.
std::vector<std::vector<uint32_t>> Builder::vertex_planes(const std::vector<uint32_t>& geom) const {
  std::vector<std::vector<uint32_t>> at_point(points_.size());
  for (const InputTriangle& t : tris_)
    for (uint32_t p : t.point) at_point[p].push_back(t.plane);
  for (auto& l : at_point) {
    std::sort(l.begin(), l.end());
    l.erase(std::unique(l.begin(), l.end()), l.end());
  }
  std::vector<std::vector<uint32_t>> own(defs_.size());
  auto planes_of = [&](uint32_t g) -> std::vector<uint32_t>& {
    auto& l = own[g];
    if (!l.empty()) return l;
    const VertexDef& d = defs_[g];
    switch (d.kind) {
      case VertexKind::Input: l = at_point[d.a]; break;
      case VertexKind::EdgePlane:
        std::set_intersection(at_point[d.a].begin(), at_point[d.a].end(), at_point[d.b].begin(),
                              at_point[d.b].end(), std::back_inserter(l));
        l.push_back(d.c);
        break;
      case VertexKind::ThreePlane: l = {d.a, d.b, d.c}; break;
    }
    std::sort(l.begin(), l.end());
    l.erase(std::unique(l.begin(), l.end()), l.end());
    return l;
  };
  // Canonical vertex -> union of the planes of every definition merged into it.
  std::unordered_map<uint32_t, std::vector<uint32_t>> merged;
  for (uint32_t v = 0; v < merged_into_.size(); ++v) {
    if (merged_into_[v] == v) continue;
    auto& m = merged[merged_into_[v]];
    const auto& l = planes_of(v);
    m.insert(m.end(), l.begin(), l.end());
  }
  std::vector<std::vector<uint32_t>> out;
  out.reserve(geom.size());
  for (uint32_t g : geom) {
    std::vector<uint32_t> l = planes_of(g);
    auto it = merged.find(g);
    if (it != merged.end()) {
      l.insert(l.end(), it->second.begin(), it->second.end());
      std::sort(l.begin(), l.end());
      l.erase(std::unique(l.begin(), l.end()), l.end());
    }
    out.push_back(std::move(l));
  }
  return out;
}

BuildResult Builder::run() {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto lap = Clock::now();
  auto phase_done = [&lap](double& seconds) {
    const auto now = Clock::now();
    seconds = std::chrono::duration<double>(now - lap).count();
    lap = now;
  };
  gather_input();
  max_fragments_ = options_.max_fragments ? options_.max_fragments : 16 * tris_.size() + 1000000;
  max_memory_ = detail::memory_limit(options_);
  phase_done(stats_.input_seconds);
  progress("planes", 0.0);
  merge_coplanar_planes();
  phase_done(stats_.planes_seconds);
  progress("tree", 0.0);
  build_tree();
  phase_done(stats_.tree_seconds);
  progress("tjunctions", 0.0);
  repair_tjunctions();
  phase_done(stats_.tjunction_seconds);
  BuildResult result;
  emit_model(result);
  phase_done(stats_.output_seconds);
  stats_.seconds = std::chrono::duration<double>(Clock::now() - start).count();

  BuildInfo& info = result.model.info;
  info.kernel = 0;
  info.candidates = options_.candidates;
  info.seed = options_.seed;
  info.input_triangles = stats_.input_triangles;
  info.dropped_degenerate = stats_.dropped_degenerate;
  info.depth = static_cast<uint32_t>(stats_.depth);
  info.build_seconds = 0.0;  // kept out of the file so that builds are byte-identical
  kernel_->add_stats(sequential_stats_);
  stats_.side_tests = kernel_->stats().side_tests;
  stats_.exact_fallbacks = kernel_->stats().exact_fallbacks;
  result.stats = stats_;
  progress("done", 1.0);
  return result;
}

}  // namespace

const char* kernel_name(ArithmeticKernel kernel) {
  switch (kernel) {
    case ArithmeticKernel::Exact: return "exact";
    case ArithmeticKernel::Filtered: return "filtered";
    case ArithmeticKernel::Double: return "double";
  }
  return "unknown";
}

ArithmeticKernel parse_kernel(const std::string& name) {
  for (ArithmeticKernel k : {ArithmeticKernel::Exact, ArithmeticKernel::Filtered, ArithmeticKernel::Double})
    if (name == kernel_name(k)) return k;
  throw std::invalid_argument("unknown kernel '" + name + "' (exact, filtered or double)");
}

BuildResult build_bsp(const Scene& scene, const BuildOptions& options) {
  if (options.kernel != ArithmeticKernel::Exact) return detail::build_bsp_rounded(scene, options);
  Builder builder(scene, options);
  return builder.run();
}

}  // namespace lucent
