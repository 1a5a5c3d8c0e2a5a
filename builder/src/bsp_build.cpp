// Exact BSP construction over translucent triangles. Fuchs, Kedem and Naylor, "On visible surface
// generation by a priori tree structures", SIGGRAPH 1980; splitter scoring after Naylor's "good trees"
// heuristics. A splitting plane is the support plane of an input triangle, or a plane through three
// input points: through an edge or diagonal of a fragment and a point of another (the splitter's point
// planes), or between objects (separating planes). Either way every side test is on input doubles.
//
// Phases, in the order they run (bsp_builder.hpp declares the builder's parts, each with its state):
//  1. (this file, Builder) Gather the translucent triangles, weld their positions exactly, and merge
//     coplanar support planes (exactly) so that every geometric plane has one id.
//  2. (this file, Builder::grow_tree over a Worklist) Build level by level. At each node, choose a
//     plane (bsp_splitter.cpp, Splitter: a bounded, deterministic set of candidates, each scored on a
//     bounded sample of fragments for splits and balance), and classify every fragment exactly against
//     it (Fragments, this file): front, back, coplanar (stays in the node) or spanning (cut into a
//     front and a back part). Fragments are convex polygons whose vertices are defined from the input
//     (see exact_kernel.hpp) and whose edges remember the line they lie on. A connected component
//     (Components, convex_shells.cpp) whose ball is proven on one side moves there whole, unclassified;
//     where the node holds several, a plane between them that cuts none is preferred
//     (SeparatingPlanes, this file).
//     2a. (convex_shells.cpp, ConvexShells) When a node holds (pieces of) a closed component proven to
//     be in convex position and everything else is proven inside it, the component becomes one chain of
//     nodes with no pair classified, which turns nested shells from quadratic into linear work.
//  3. (bsp_output.cpp, Output) Make vertices unique along every line (exact comparisons) and repair
//     T-junctions: a vertex that lies strictly inside an edge of another fragment on the same line is
//     inserted into it, so that neighbouring fragments meet vertex to vertex and rasterisation leaves no
//     crack.
//  4. (bsp_output.cpp, Output) Triangulate each polygon without zero-area triangles (ear clipping at
//     strict corners; collinearity is known from the edge lines, no geometry needed), interpolate
//     attributes, lay the nodes out in depth-first order with each node's triangles contiguous, and
//     append the opaque objects.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include "bsp_builder.hpp"
#include "lucent/build.hpp"
#include "rounded_build.hpp"

namespace lucent {
namespace bsp {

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
  std::vector<glm::dvec3>& points = fragments_.points;
  detail::BigVector<InputTriangle>& tris = fragments_.tris;
  std::size_t corners = 0;
  for (const Object& o : scene_.objects)
    if (o.translucent) corners += 3 * o.mesh.triangles.size();
  FlatMap<glm::dvec3, PointHash> point_ids(corners / 4);
  tris.reserve(corners / 3);
  auto weld = [&](const glm::dvec3& p) {
    const auto next = static_cast<uint32_t>(points.size());
    const uint32_t id = point_ids.insert(p, next);
    if (id == next) points.push_back(p);
    return id;
  };
  detail::for_each_translucent_triangle(scene_, stats_, [&](uint32_t oi, uint32_t ti, uint32_t source) {
    const Object& o = scene_.objects[oi];
    const auto& t = o.mesh.triangles[ti];
    InputTriangle it;
    it.object = oi;
    it.source = source;
    it.mesh_tri = ti;
    for (int k = 0; k < 3; ++k) {
      it.attr[k] = t[k];
      it.point[k] = weld(o.mesh.positions[t[k]]);
    }
    // validate_scene drops zero-area triangles; a scene made in code may still hold some (corners that
    // weld together, or exactly collinear ones: no plane), and they are dropped here the same way.
    if (is_degenerate_triangle(points[it.point[0]], points[it.point[1]], points[it.point[2]])) {
      ++stats_.dropped_degenerate;
      return;
    }
    tris.push_back(it);
  });
  stats_.input_triangles = tris.size();
  stats_.dropped_degenerate += scene_.stats.dropped_degenerate;
}

namespace {

// Each triangle's cell: a hash of its rounded, normalised plane equation (one orientation for both
// facings of a plane), as (cell, triangle), sorted.
std::vector<std::pair<uint64_t, uint32_t>> plane_cells(const std::vector<glm::dvec3>& points,
                                                       const detail::BigVector<InputTriangle>& tris) {
  Bounds b;
  b.min = b.max = points.empty() ? glm::dvec3(0.0) : points[0];
  for (const auto& p : points) {
    b.min = glm::min(b.min, p);
    b.max = glm::max(b.max, p);
  }
  const double scale = std::max(b.diagonal(), 1e-300);
  const glm::dvec3 center = b.center();
  std::vector<std::pair<uint64_t, uint32_t>> cells(tris.size());
  for (std::size_t i = 0; i < tris.size(); ++i) {
    const InputTriangle& t = tris[i];
    const glm::dvec3 &a = points[t.point[0]], &p1 = points[t.point[1]], &p2 = points[t.point[2]];
    glm::dvec3 n = glm::cross(p1 - a, p2 - a);
    double len = glm::length(n);
    uint64_t h = 0x1234;
    if (len > 0.0 && std::isfinite(len)) {
      n /= len;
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
  return cells;
}

// Per triangle, the triangle whose plane it gets: cell by cell and in triangle order, a triangle
// joins the first earlier triangle of its cell on exactly its plane, or defines a plane of its own.
detail::BigVector<uint32_t> defining_triangles(const std::vector<glm::dvec3>& points,
                                               const detail::BigVector<InputTriangle>& tris,
                                               const std::vector<std::pair<uint64_t, uint32_t>>& cells) {
  detail::BigVector<uint32_t> defining(tris.size());
  std::vector<uint32_t> reps;
  for (std::size_t i = 0; i < cells.size();) {
    std::size_t j = i;
    while (j < cells.size() && cells[j].first == cells[i].first) ++j;
    reps.clear();
    for (std::size_t k = i; k < j; ++k) {
      const uint32_t t = cells[k].second;
      defining[t] = t;
      for (uint32_t r : reps) {
        const auto& rp = tris[r].point;
        bool same = true;
        for (uint32_t p : tris[t].point)
          same = same && orient(points[rp[0]], points[rp[1]], points[rp[2]], points[p]) == 0;
        if (same) {
          defining[t] = r;
          break;
        }
      }
      if (defining[t] == t) reps.push_back(t);
    }
    i = j;
  }
  return defining;
}

}  // namespace

// Coplanar triangles get one plane id, so that lines, vertex keys and node membership agree. Candidates
// come from a hash of the rounded, normalised plane equation; equality is decided exactly. A pair that
// rounds into different cells is merely not merged, which costs a plane, not correctness.
void Builder::merge_coplanar_planes() {
  fragments_.kernel = std::make_unique<Kernel>(fragments_.points);
  Kernel& kernel = *fragments_.kernel;
  detail::BigVector<InputTriangle>& tris = fragments_.tris;
  const detail::BigVector<uint32_t> defining =
      defining_triangles(fragments_.points, tris, plane_cells(fragments_.points, tris));
  // Plane ids in triangle order; the corners of merged triangles are known to lie on their plane.
  std::vector<std::pair<uint32_t, uint32_t>> on_plane;  // (plane, point)
  for (std::size_t i = 0; i < tris.size(); ++i) {
    InputTriangle& t = tris[i];
    if (defining[i] == i) {
      t.plane = kernel.add_plane(t.point[0], t.point[1], t.point[2]);
      continue;
    }
    t.plane = tris[defining[i]].plane;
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
    kernel.add_points_on_plane(on_plane[i].first, points);
    i = j;
  }
}

// ---------------------------------------------------------------------------------------------------
// 2. Fragments: interned vertices, exact classification and Sutherland-Hodgman splits

Fragments::Fragments(const Fragments& other)
    : points(other.points),
      tris(other.tris),
      kernel(other.kernel ? std::make_unique<Kernel>(*other.kernel, points) : nullptr),
      defs(other.defs),
      store(other.store),
      stats(other.stats),
      positions_(other.positions_),
      position_errors_(other.position_errors_),
      plane_filters_(other.plane_filters_),
      def_ids_(other.def_ids_),
      input_vertex_(other.input_vertex_),
      splits_(other.splits_) {}

uint32_t Fragments::intern(const VertexDef& def) {
  const auto next = static_cast<uint32_t>(defs.size());
  uint32_t id;
  if (def.kind == VertexKind::Input) {
    if (input_vertex_.empty()) input_vertex_.assign(points.size(), kNone);
    uint32_t& slot = input_vertex_[def.a];
    if (slot == kNone) slot = next;
    id = slot;
  } else {
    id = def_ids_.insert(def_key(def), next);
  }
  if (id == next) {
    defs.push_back(def);
    double error;
    positions_.push_back(kernel->position(def, &error));
    position_errors_.push_back(error);
  }
  return id;
}

void Fragments::add_plane_filters() {
  for (auto p = static_cast<uint32_t>(plane_filters_.size()); p < kernel->plane_count(); ++p) {
    const auto& t = kernel->plane_points(p);
    plane_filters_.push_back(detail::scoring_plane(&points[t[0]][0], &points[t[1]][0], &points[t[2]][0]));
  }
}

uint32_t Fragments::vertex_on_edge(uint32_t tri, uint32_t label, uint32_t plane) {
  const InputTriangle& t = tris[tri];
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

// The exact sides of a polygon's vertices against a plane it is not on: bit 0 if one is strictly in
// front, bit 1 if one is strictly behind. With `sides`, every vertex's side goes there (for split());
// without, the scan stops at the first two opposite sides.
unsigned Fragments::vertex_sides(uint32_t poly, uint32_t plane, exact::KernelStats& side_stats,
                                 std::vector<int>* sides) const {
  const PolygonStore::Polygon& P = store.polygons[poly];
  if (sides) sides->resize(P.count);
  unsigned seen = 0;
  // The floating-point filter first (a side it proves is the exact one), the kernel where it cannot.
  const detail::ScoringPlane* filter = plane_filter(plane);
  for (uint32_t i = 0; i < P.count; ++i) {
    const uint32_t v = store.vertex[P.first + i];
    const uint8_t code = filter ? detail::scoring_code(*filter, positions_[v].x, positions_[v].y,
                                                       positions_[v].z, position_errors_[v])
                                : detail::kScoredOpen;
    const int s = code == detail::kScoredFront    ? 1
                  : code == detail::kScoredBehind ? -1
                                                  : kernel->side(plane, defs[v], side_stats);
    seen |= unsigned(s > 0) | unsigned(s < 0) << 1;
    if (sides)
      (*sides)[i] = s;
    else if (seen == 3)
      break;
  }
  return seen;
}

// Whether some vertex of the polygon is strictly in front of the plane and another strictly behind.
bool Fragments::spans(uint32_t poly, uint32_t plane, exact::KernelStats& side_stats) const {
  return place(poly, plane, side_stats) == Placement::Spanning;
}

Placement Fragments::classify(uint32_t poly, uint32_t plane, std::vector<int>& sides) {
  if (plane_of(poly) == plane) return Placement::Coplanar;
  const unsigned seen = vertex_sides(poly, plane, stats, &sides);
  // Neither side: all on the plane, a coplanar triangle whose plane merge was missed.
  return placement_of(seen & 1, seen & 2);
}

Placement Fragments::place(uint32_t poly, uint32_t plane, exact::KernelStats& side_stats) const {
  if (plane_of(poly) == plane) return Placement::Coplanar;
  const unsigned seen = vertex_sides(poly, plane, side_stats, nullptr);  // stops once it spans
  return placement_of(seen & 1, seen & 2);
}

// Sutherland-Hodgman on a convex polygon with exact vertex sides. A new vertex is made only where an
// edge changes side strictly; vertices on the plane go to both parts. The cut edge gets the plane label.
void Fragments::split(uint32_t poly, uint32_t plane, const std::vector<int>& sides, uint32_t* front,
                      uint32_t* back) {
  const PolygonStore::Polygon P = store.polygons[poly];
  std::vector<uint32_t>&fv = split_scratch_[0], &fl = split_scratch_[1], &bv = split_scratch_[2],
  &bl = split_scratch_[3];
  fv.clear(), fl.clear(), bv.clear(), bl.clear();
  for (uint32_t i = 0; i < P.count; ++i) {
    uint32_t j = (i + 1) % P.count;
    uint32_t vi = store.vertex[P.first + i], li = store.label[P.first + i];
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
  *front = store.add(P.tri, fv.data(), fl.data(), static_cast<uint32_t>(fv.size()));
  *back = store.add(P.tri, bv.data(), bl.data(), static_cast<uint32_t>(bv.size()));
  ++splits_;
}

// The polygon store counted at its next doubling, the vertices (definitions, their table, the position
// cache), the kernel's planes (interval plane, points, on-plane list: about 160 bytes each), the points
// and the triangles.
std::size_t Fragments::bytes() const {
  const std::size_t polygons = 2 * (store.vertex.capacity() + store.label.capacity()) * sizeof(uint32_t) +
                               2 * store.polygons.capacity() * sizeof(PolygonStore::Polygon);
  const std::size_t vertices = defs.capacity() * sizeof(VertexDef) + def_ids_.bytes() +
                               positions_.capacity() * sizeof(glm::dvec3) +
                               position_errors_.capacity() * sizeof(double);
  const std::size_t planes =
      (kernel ? kernel->plane_count() * 160 : 0) + plane_filters_.capacity() * sizeof(detail::ScoringPlane);
  return polygons + vertices + planes + points.capacity() * 64 + tris.capacity() * 128;
}

void Fragments::release_tree_state() {
  def_ids_ = FlatMap<Key128, Key128Hash>();
  detail::free_vector(plane_filters_);
  detail::free_vector(position_errors_);
  detail::free_vector(input_vertex_);
  for (auto& s : split_scratch_) detail::free_vector(s);
}

// ---------------------------------------------------------------------------------------------------
// 3. Tree

int32_t Tree::add_node(int32_t parent, bool front_side, std::size_t node_depth, uint32_t plane) {
  auto id = static_cast<int32_t>(nodes.size());
  nodes.emplace_back();
  nodes[id].plane = plane;
  nodes[id].first = static_cast<uint32_t>(node_polys.size());
  if (parent == kNoChild) {
    root = id;
  } else if (front_side) {
    nodes[parent].front = id;
  } else {
    nodes[parent].back = id;
  }
  depth = std::max(depth, node_depth);
  return id;
}

void Worklist::push_root(std::vector<uint32_t> polys) {
  next_.push_back({kNoChild, false, std::move(polys), 1, {}, {}});
  mark_tried(next_.back());
}

Work& Worklist::push_child(const Work& parent, int32_t id, bool front_side, std::vector<uint32_t> polys,
                           std::size_t depth, uint64_t which) {
  Work w{id, front_side, std::move(polys), depth, {}, {}};
  w.path = mix(mix(parent.path) + which);
  w.tried = parent.tried;
  mark_tried(w);
  next_.push_back(std::move(w));
  return next_.back();
}

void Worklist::mark_tried(Work& w) {
  if (!plan_ || w.tried != kNone || w.polys.size() >= kTryBelow) return;
  w.tried = plan_->roots++;
  if (plan_->trial != kNone) plan_->made.push_back(0);
}

std::vector<Work> Worklist::take_level(bool defer_tried) {
  std::vector<Work> level = std::move(next_);
  next_.clear();
  if (defer_tried) {
    auto tried =
        std::stable_partition(level.begin(), level.end(), [](const Work& w) { return w.tried == kNone; });
    std::move(tried, level.end(), std::back_inserter(deferred_));
    level.erase(tried, level.end());
  }
  return level;
}

void Worklist::resume_deferred() {
  next_ = std::move(deferred_);
  deferred_.clear();
}

uint64_t Worklist::seed(const Work& w, uint64_t base) const {
  if (plan_) return mix(plan_->seed(base, w.tried) ^ mix(w.path));
  const uint64_t place = uint64_t(int64_t(w.parent) + 1) * 2 + (w.front_side ? 1 : 0);
  return mix(base ^ mix(place));
}

// Three input points, not on one line, whose coordinate `axis` is exactly c (any in the scene), for
// the values where a component has its smallest or largest coordinate; null when there are none.
const uint32_t* SeparatingPlanes::points_at(const Components& components, const Fragments& f, int axis,
                                            double c) {
  const std::vector<glm::dvec3>& points = f.points;
  auto key = [](int a, double x) {
    x = x == 0.0 ? 0.0 : x;  // -0 is +0
    uint64_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    return Key128{uint64_t(a), bits};
  };
  if (levels_.empty()) {
    for (const Component& k : components.all())
      for (int e = 0; e < 6; ++e) {
        const auto next = static_cast<uint32_t>(levels_.size());
        if (level_ids_.insert(key(e / 2, points[k.extreme[e]][e / 2]), next) == next) levels_.push_back({});
      }
    for (uint32_t p = 0; p < points.size(); ++p)
      for (int a = 0; a < 3; ++a) {
        const uint32_t id = level_ids_.find(key(a, points[p][a]));
        if (id == kNone) continue;
        Level& l = levels_[id];
        if (l.count == 3 || (l.count > 0 && points[p] == points[l.point[0]]) ||
            (l.count > 1 && points[p] == points[l.point[1]]))
          continue;
        if (l.count == 2) {
          int signs[3];
          detail::cross_signs(&points[l.point[0]][0], &points[l.point[1]][0], &points[p][0], signs);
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
// Of those, the most balanced.
uint32_t SeparatingPlanes::find(const Components& components, Fragments& f, BuildStats& stats) {
  uint32_t best_plane[3] = {kNone, kNone, kNone};
  std::size_t best_imbalance = std::size_t(-1);
  std::vector<uint32_t> order(components.touched());
  std::vector<double> suffix_low(order.size() + 1);
  for (int a = 0; a < 3; ++a) {
    auto low = [&](uint32_t c) { return f.points[components[c].extreme[2 * a]][a]; };
    auto high = [&](uint32_t c) { return f.points[components[c].extreme[2 * a + 1]][a]; };
    std::sort(order.begin(), order.end(),
              [&](uint32_t x, uint32_t y) { return high(x) < high(y) || (high(x) == high(y) && x < y); });
    suffix_low[order.size()] = HUGE_VAL;
    for (std::size_t i = order.size(); i-- > 0;) suffix_low[i] = std::min(suffix_low[i + 1], low(order[i]));
    std::size_t total = 0, below = 0;
    for (uint32_t c : order) total += components.here(c);
    for (std::size_t i = 0; i + 1 < order.size(); ++i) {
      below += components.here(order[i]);
      const double c = high(order[i]);
      if (high(order[i + 1]) == c || suffix_low[i + 1] < c) continue;  // not the last at c, or reached across
      const std::size_t imbalance = below > total - below ? 2 * below - total : total - 2 * below;
      if (imbalance >= best_imbalance) continue;
      const uint32_t* q = points_at(components, f, a, c);
      if (!q) continue;
      best_imbalance = imbalance;
      std::copy(q, q + 3, best_plane);
    }
  }
  if (best_plane[0] == kNone) return kNone;
  ++stats.separating_planes;
  return f.kernel->add_plane(best_plane[0], best_plane[1], best_plane[2]);
}

void Builder::check_limits() {
  const std::size_t live = fragments_.live();
  if (live > max_fragments_)
    throw BuildError(scene_.source + ": more than " + std::to_string(max_fragments_) +
                     " fragments (--max-fragments); the input needs more splitting than allowed");
  // The polygon store only grows; check it before it can outgrow the machine (an out-of-memory kill
  // would give the user nothing to go on). Doubling growth: check when a vector is about to grow, and
  // whenever it grew since the last check (one node's splits can pass a whole doubling).
  const PolygonStore& store = fragments_.store;
  const std::size_t capacity = store.vertex.capacity();
  const bool grew = capacity != checked_capacity_;
  checked_capacity_ = capacity;
  if ((grew || store.vertex.size() + 64 >= capacity) && memory_estimate() > max_memory_)
    throw BuildError(scene_.source + ": the build would need more than " + std::to_string(max_memory_ >> 20) +
                     " MB (--max-memory-mb) at " + std::to_string(live) +
                     " fragments; the input needs more splitting than fits");
}

int Builder::workers() const {
  const int cores = tbb::info::default_concurrency();
  return options_.threads ? std::min(int(options_.threads), cores) : cores;
}

// Bytes the build holds now, with the next doubling of the polygon store counted as already taken.
std::size_t Builder::memory_estimate() const {
  // The polygon ids of the levels still to build (each live fragment once, its node's front and back
  // lists once more), and for the free-plane search at most a witness per fragment of those levels
  // and a stamp per polygon for the builder's own thread and each worker.
  const std::size_t live = fragments_.live();
  const int threads = workers();
  const std::size_t stamps = threads > 1 ? std::size_t(threads) + 1 : 1;
  const std::size_t search =
      options_.free_search == 0
          ? 0
          : live * sizeof(Witness) + fragments_.store.polygons.capacity() * sizeof(uint32_t) * stamps;
  const std::size_t pending = 2 * live * sizeof(uint32_t) + search;
  return fragments_.bytes() + tree_.bytes() + pending + components_.bytes() + shells_.bytes();
}

void Builder::start_tree() {
  fragments_.add_plane_filters();
  for (uint32_t i = 0; i < fragments_.tris.size(); ++i) {
    const auto& t = fragments_.tris[i];
    const uint32_t v[3] = {fragments_.intern({VertexKind::Input, t.point[0], 0, 0}),
                           fragments_.intern({VertexKind::Input, t.point[1], 0, 0}),
                           fragments_.intern({VertexKind::Input, t.point[2], 0, 0})};
    const uint32_t l[3] = {kInputEdge | 0u, kInputEdge | 1u, kInputEdge | 2u};
    fragments_.store.add(i, v, l, 3);
  }
  if (fragments_.tris.empty()) return;
  components_.find(fragments_);
  std::vector<uint32_t> all(fragments_.tris.size());
  std::iota(all.begin(), all.end(), 0u);
  todo_.push_root(std::move(all));
}

// A node of the level being built.
struct Builder::Item {
  Work work;
  // A separating plane, else the splitter's choice. plane kNone: the plane through `points`,
  // registered before the level's polygons are placed.
  SplitterChoice choice;
  std::vector<Placement> placement;  // per polygon of work.polys, against the plane (place_polygons)
};

// Where a level's splitters are scored: in the builder's thread, or (made at the first level worth
// threads: starting TBB costs about a millisecond) on an arena with a scratch per worker. More threads
// than cores would only wait (and make TBB warn): the count is capped, which changes nothing in the
// result.
struct Builder::Threads {
  std::optional<tbb::task_arena> arena;
  std::optional<tbb::enumerable_thread_specific<Splitter::Scratch>> scratch;  // parallel levels only
  Splitter::Scratch own;
};

// Level by level: the nodes of one level are independent, so their splitters (the scoring is most of
// the side tests: BuildStats::scoring_side_tests) are chosen in parallel, read-only, and then their
// polygons are placed against the chosen planes in parallel, read-only too; everything that creates
// vertices, polygons, nodes or planes runs in one thread, in the level's order. The tree is therefore
// the same for any thread count.
void Builder::grow_tree(bool defer_tried) {
  std::vector<int> sides;
  next_report_ = tree_.placed;
  std::vector<Item> items;
  Threads threads;
  while (!todo_.empty()) {
    std::vector<Work> level = todo_.take_level(defer_tried);
    fragments_.add_plane_filters();
    items.clear();
    chains_and_separators(level, items);
    level.clear();
    level.shrink_to_fit();
    const auto scoring_start = std::chrono::steady_clock::now();
    score_splitters(items, threads);
    stats_.scoring_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - scoring_start).count();
    register_point_planes(items);
    place_polygons(items, threads);
    for (Item& item : items) build_node(item, sides);
  }
  fragments_.kernel->add_stats(threads.own.stats);
  stats_.scoring_side_tests += threads.own.scoring_tests;
  if (threads.scratch)
    for (const Splitter::Scratch& local : *threads.scratch) {
      fragments_.kernel->add_stats(local.stats);
      stats_.scoring_side_tests += local.scoring_tests;
    }
  stats_.nodes = tree_.nodes.size();
  stats_.depth = tree_.depth;
  stats_.splits = fragments_.splits();
  if (!todo_.has_deferred()) shells_.release();
}

// A level's first step: convex chains (they push what is left below them to the next level), and
// separating planes for the nodes that hold several components. The other nodes go to `items`.
void Builder::chains_and_separators(std::vector<Work>& level, std::vector<Item>& items) {
  BuildContext at{fragments_, tree_, todo_, stats_};
  for (Work& w : level) {
    components_.group(fragments_, w.polys);
    const std::size_t made = fragments_.defs.size();
    // At the split budget, no chain (it may split): the splitter's plane is built if it splits nothing.
    if (components_.eligible() > 0 && !over_budget(1) && shells_.try_chain(w, components_, at)) {
      todo_.record_made(w.tried, fragments_.defs.size() - made);
      check_limits();
      continue;
    }
    const uint32_t separating =
        components_.touched().size() > 1 ? separating_.find(components_, fragments_, stats_) : kNone;
    fragments_.add_plane_filters();
    items.push_back({std::move(w), {}, {}});
    items.back().choice.plane = separating;
  }
}

// The scored splitters, in parallel when the level has some scoring to share out.
void Builder::score_splitters(std::vector<Item>& items, Threads& threads) {
  std::vector<uint32_t> to_score;
  for (uint32_t i = 0; i < items.size(); ++i)
    if (items[i].choice.plane == kNone) to_score.push_back(i);
  const Splitter splitter(fragments_, options_);
  auto score = [&](uint32_t i, Splitter::Scratch& local) {
    const Work& w = items[i].work;
    splitter.choose(w, todo_.seed(w, options_.seed), local, items[i].choice);
  };
  std::size_t level_work = 0;
  for (uint32_t i : to_score)
    level_work += std::min<std::size_t>(items[i].work.polys.size(), options_.score_sample);
  if (workers() == 1 || to_score.size() < 2 || level_work < 1024) {
    for (uint32_t i : to_score) score(i, threads.own);
    return;
  }
  if (!threads.arena) {
    threads.arena.emplace(workers());
    threads.scratch.emplace();
  }
  // Largest first, one node a task: a level often holds a few large nodes among many small ones, and
  // the threads finish together only if those start first. (Each node's choice is its own: the order
  // changes nothing in the tree.)
  auto work = [&](uint32_t i) {
    return std::min<std::size_t>(items[i].work.polys.size(), options_.score_sample);
  };
  std::stable_sort(to_score.begin(), to_score.end(),
                   [&](uint32_t a, uint32_t b) { return work(a) > work(b); });
  threads.arena->execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, to_score.size(), 1),
        [&](const tbb::blocked_range<std::size_t>& r) {
          Splitter::Scratch& local = threads.scratch->local();
          for (std::size_t k = r.begin(); k != r.end(); ++k) score(to_score[k], local);
        },
        tbb::simple_partitioner());
  });
}

// The level's point planes, in the level's order (the ids are those one node after another would give).
void Builder::register_point_planes(std::vector<Item>& items) {
  bool added = false;
  for (Item& item : items) {
    SplitterChoice& choice = item.choice;
    if (choice.plane != kNone) continue;
    choice.plane = fragments_.kernel->add_plane(choice.points[0], choice.points[1], choice.points[2]);
    ++stats_.point_planes;
    added = true;
  }
  if (added) fragments_.add_plane_filters();
}

// Every polygon of the level against its node's plane (Fragments::place), in parallel when the level
// has enough of them: the placements go to the items, the side tests to the threads' stats. The work
// is the same for any thread count (the polygons of components that build_node moves whole are placed
// too, unused), and so are the counts.
void Builder::place_polygons(std::vector<Item>& items, Threads& threads) {
  std::vector<std::size_t> first(items.size() + 1, 0);  // the level's polygons, item after item
  for (std::size_t i = 0; i < items.size(); ++i) {
    items[i].placement.resize(items[i].work.polys.size());
    first[i + 1] = first[i] + items[i].placement.size();
  }
  auto place_range = [&](std::size_t begin, std::size_t end, exact::KernelStats& stats) {
    std::size_t i = std::size_t(std::upper_bound(first.begin(), first.end(), begin) - first.begin()) - 1;
    for (std::size_t k = begin; k < end; ++k) {
      while (k >= first[i + 1]) ++i;
      const std::size_t j = k - first[i];
      items[i].placement[j] = fragments_.place(items[i].work.polys[j], items[i].choice.plane, stats);
    }
  };
  constexpr std::size_t kGrain = 2048;  // polygons a task
  const std::size_t total = first.back();
  if (workers() == 1 || total < 2 * kGrain) {
    place_range(0, total, threads.own.stats);
    return;
  }
  if (!threads.arena) {
    threads.arena.emplace(workers());
    threads.scratch.emplace();
  }
  threads.arena->execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, total, kGrain),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        place_range(r.begin(), r.end(), threads.scratch->local().stats);
                      });
  });
}

// A node with its plane: its polygons placed (a component proven on one side moves there whole, the
// others as place_polygons found), split where they span it, and its children pushed.
void Builder::build_node(Item& item, std::vector<int>& sides) {
  Work& w = item.work;
  components_.group(fragments_, w.polys);
  SplitterChoice& choice = item.choice;
  const uint32_t plane = choice.plane;
  const bool moves = components_.sort_wholes(*fragments_.kernel, plane);
  // A polygon's placement: its component's, when that moves whole, else place_polygons'.
  auto placement = [&](std::size_t i) {
    if (moves) {
      const int8_t whole = components_.whole_side(fragments_, w.polys[i]);
      if (whole != 0) return whole > 0 ? Placement::Front : Placement::Back;
    }
    return item.placement[i];
  };
  if (options_.max_growth > 0) {
    // The splits this plane would make, counted first.
    std::size_t would_split = 0;
    for (std::size_t i = 0; i < w.polys.size(); ++i) would_split += placement(i) == Placement::Spanning;
    if (over_budget(would_split)) {
      make_unresolved(w);
      return;
    }
  }
  stats_.inherited_free_cuts_tried += choice.inherited_tried;
  stats_.inherited_free_cuts += choice.inherited ? 1 : 0;
  stats_.free_search_tests += choice.search_tests;
  stats_.searched_free_cuts += choice.searched ? 1 : 0;
  if (choice.witnesses.empty()) choice.witnesses = std::move(w.witnesses);  // not searched here
  const int32_t id = tree_.add_node(w.parent, w.front_side, w.depth, plane);
  std::vector<uint32_t> front, back;
  const std::size_t splits_before = fragments_.splits(), on_before = tree_.nodes[id].count,
                    made = fragments_.defs.size();
  std::size_t placed = 0;  // partition_node places w.polys in order
  auto split = [&](uint32_t p, uint32_t* f, uint32_t* b) {
    fragments_.classify(p, plane, sides);  // the sides, for the cut
    fragments_.split(p, plane, sides, f, b);
  };
  detail::partition_node(
      w.polys, [&](uint32_t) { return placement(placed++); }, [&](uint32_t p) { tree_.add_to_node(id, p); },
      split, front, back);
  detail::free_vector(item.placement);
  const std::size_t spans = fragments_.splits() - splits_before;
  stats_.add_node_splits(w.polys.size(), spans);
  todo_.record_made(w.tried, fragments_.defs.size() - made);
  check_scoring(choice, tree_.nodes[id], on_before, spans, front.size(), back.size());
  tree_.placed += tree_.nodes[id].count;
  check_limits();
  if (tree_.placed >= next_report_) {
    progress("tree", double(tree_.placed) / double(fragments_.live()));
    next_report_ = tree_.placed + std::max<std::size_t>(1, fragments_.live() / 100);
  }
  w.polys.clear();
  w.polys.shrink_to_fit();
  if (!front.empty()) {
    Work& child = todo_.push_child(w, id, true, std::move(front), w.depth + 1, 1);
    child.free_cuts = choice.free_cuts;
    child.witnesses = choice.witnesses;
  }
  if (!back.empty()) {
    Work& child = todo_.push_child(w, id, false, std::move(back), w.depth + 1, 0);
    child.free_cuts = std::move(choice.free_cuts);
    child.witnesses = std::move(choice.witnesses);
  }
}

void Builder::make_unresolved(Work& w) {
  const int32_t id = tree_.add_node(w.parent, w.front_side, w.depth, fragments_.plane_of(w.polys.front()));
  tree_.nodes[id].unresolved = true;
  for (uint32_t p : w.polys) tree_.add_to_node(id, p);
  tree_.placed += w.polys.size();
  ++stats_.unresolved_nodes;
  w.polys.clear();
  w.polys.shrink_to_fit();
}

// The splitter's tests against the node's classification: a plane the free-plane search proposed
// must split none of the node's polygons (it tested them all), and counts scored on a sample of every
// polygon must be exactly the classification's.
void Builder::check_scoring(const SplitterChoice& choice, const BuildNode& node, std::size_t on_before,
                            std::size_t spans, std::size_t front, std::size_t back) {
  if (choice.searched && !choice.whole) {
    ++stats_.scoring_checked;
    stats_.scoring_mismatches += spans != 0;
  }
  if (choice.whole) {
    PlaneCounts exact;
    exact.spans = spans;
    exact.on = node.count - on_before;
    exact.front = front - spans;
    exact.back = back - spans;
    ++stats_.scoring_checked;
    stats_.scoring_mismatches += !(exact == *choice.whole);
  }
}

void Builder::lap(double& seconds) {
  const auto now = std::chrono::steady_clock::now();
  seconds += std::chrono::duration<double>(now - lap_).count();
  lap_ = now;
}

void Builder::prepare() {
  start_ = lap_ = std::chrono::steady_clock::now();
  gather_input();
  set_limits();
  lap(stats_.input_seconds);
  progress("planes", 0.0);
  merge_coplanar_planes();
  lap(stats_.planes_seconds);
  progress("tree", 0.0);
  start_tree();
}

BuildResult Builder::run() {
  prepare();
  grow_tree();
  lap(stats_.tree_seconds);
  return finish();
}

void Builder::build_top() {
  prepare();
  grow_tree(/*defer_tried=*/true);
  lap(stats_.tree_seconds);
}

void Builder::build_subtrees() {
  lap_ = std::chrono::steady_clock::now();
  todo_.resume_deferred();
  grow_tree();
  lap(stats_.tree_seconds);
}

BuildResult Builder::finish() {
  // The output phases' arrays come on top of the fragments: what only the tree needed goes first.
  fragments_.release_tree_state();
  components_.release();
  shells_.release_all();
  progress("tjunctions", 0.0);
  Output output(scene_, fragments_, tree_, stats_);
  output.repair_tjunctions();
  // The final polygons are Output's now: the polygon store and the nodes' polygon lists go too.
  detail::free_vector(fragments_.store.polygons);
  detail::free_vector(fragments_.store.vertex);
  detail::free_vector(fragments_.store.label);
  detail::free_vector(tree_.node_polys);
  lap(stats_.tjunction_seconds);
  BuildResult result;
  output.emit_model(result, options_.exact_vertices, progress_);
  lap(stats_.output_seconds);
  stats_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();

  BuildInfo& info = result.model.info;
  info.kernel = 0;
  info.candidates = options_.candidates;
  info.seed = options_.seed;
  info.input_triangles = stats_.input_triangles;
  info.dropped_degenerate = stats_.dropped_degenerate;
  info.depth = static_cast<uint32_t>(stats_.depth);
  info.build_seconds = 0.0;  // kept out of the file so that builds are byte-identical
  Kernel& kernel = *fragments_.kernel;
  kernel.add_stats(fragments_.stats);
  stats_.side_tests = kernel.stats().side_tests;
  stats_.exact_fallbacks = kernel.stats().exact_fallbacks;
  for (const BspNode& node : result.model.nodes)
    if (node.unresolved) stats_.unresolved_triangles += node.triangle_count;
  result.stats = stats_;
  progress("done", 1.0);
  return result;
}

void Builder::set_limits() {
  max_fragments_ = options_.max_fragments ? options_.max_fragments : 16 * fragments_.tris.size() + 1000000;
  max_memory_ = detail::memory_limit(options_);
}

Builder::Builder(const Builder& top, TryPlan* plan, Progress progress) : Builder(top) {
  todo_.set_plan(plan);
  progress_ = std::move(progress);
}

// BuildOptions::tries (see TryPlan): the top once, the trials from copies of it, then the tried
// subtrees on the top itself, each seeded as in the trial where it made the fewest vertices (the first
// such trial).
BuildResult build_tried(const Scene& scene, const BuildOptions& options) {
  using Clock = std::chrono::steady_clock;
  TryPlan plan;
  Builder top(scene, options, &plan);
  top.build_top();
  const auto tries_start = Clock::now();
  // A trial's tree is part of the "tries" phase; the later phases (trial 0, when it is the build) are
  // reported as they are.
  auto trial_progress = [&options](uint32_t t) -> Builder::Progress {
    if (!options.progress) return {};
    return [&options, t](const char* phase, double fraction) {
      if (std::strcmp(phase, "tree") == 0)
        options.progress("tries", (t + fraction) / options.tries);
      else
        options.progress(phase, fraction);
    };
  };
  auto tried = [&plan](uint32_t t) {
    TryPlan p;
    p.trial = t;
    p.roots = plan.roots;
    p.made.assign(plan.roots, 0);
    return p;
  };
  auto with_stats = [&plan](BuildResult&& result, uint32_t trials, std::size_t saved, double seconds) {
    BuildStats& s = result.stats;
    s.tries = trials;
    s.tried_subtrees = plan.roots;
    s.tried_vertices_saved = saved;
    s.tries_seconds = seconds;
    return std::move(result);
  };
  std::vector<std::size_t> first;  // per root: the vertices made in trial 0
  {
    TryPlan zero = tried(0);
    Builder trial(top, &zero, trial_progress(0));
    trial.build_subtrees();
    // A subtree that made no vertex cannot do better (convex shells, objects apart): if none made one,
    // trial 0 is the build.
    if (std::all_of(zero.made.begin(), zero.made.end(), [](std::size_t m) { return m == 0; }))
      return with_stats(trial.finish(), 1, 0, 0.0);
    first = std::move(zero.made);
  }
  std::vector<std::size_t> best = first;
  plan.chosen.assign(first.size(), 0);
  for (uint32_t t = 1; t < options.tries; ++t) {
    TryPlan other = tried(t);
    Builder(top, &other, trial_progress(t)).build_subtrees();
    for (std::size_t r = 0; r < best.size(); ++r)
      if (other.made[r] < best[r]) {
        best[r] = other.made[r];
        plan.chosen[r] = t;
      }
  }
  std::size_t saved = 0;
  for (std::size_t r = 0; r < best.size(); ++r) saved += first[r] - best[r];
  const double tries_seconds = std::chrono::duration<double>(Clock::now() - tries_start).count();
  top.build_subtrees();
  return with_stats(top.finish(), options.tries, saved, tries_seconds);
}

}  // namespace bsp

const char* kernel_name(ArithmeticKernel kernel) {
  switch (kernel) {
    case ArithmeticKernel::Exact:
      return "exact";
    case ArithmeticKernel::Filtered:
      return "filtered";
    case ArithmeticKernel::Double:
      return "double";
  }
  return "unknown";
}

ArithmeticKernel parse_kernel(const std::string& name) {
  for (ArithmeticKernel k : {ArithmeticKernel::Exact, ArithmeticKernel::Filtered, ArithmeticKernel::Double})
    if (name == kernel_name(k)) return k;
  throw std::invalid_argument("unknown kernel '" + name + "' (exact, filtered or double)");
}

BuildResult build_bsp(const Scene& scene, const BuildOptions& options) {
  if (options.max_growth != 0) {
    if (!(options.max_growth >= 1) || !std::isfinite(options.max_growth))
      throw BuildError("max_growth must be at least 1 (or 0: no budget)");
    if (options.kernel != ArithmeticKernel::Exact || options.tries > 1)
      throw BuildError("a split budget (max_growth) needs the exact kernel and tries 1");
  }
  if (options.kernel != ArithmeticKernel::Exact) return detail::build_bsp_rounded(scene, options);
  if (options.tries > 1) return bsp::build_tried(scene, options);
  bsp::Builder builder(scene, options);
  return builder.run();
}

}  // namespace lucent
