// The inexact kernels of `lucent build --kernel`: a classic BSP builder over convex polygons whose
// vertices are double coordinates, as common BSP libraries build (Fuchs, Kedem and Naylor 1980; the
// polygon clipping of csg.js and its ports). It exists so that users can measure what the exact
// kernel buys (docs/robustness.md); the default build never comes here.
//
// Both kernels split with Sutherland-Hodgman and construct every split point in double, from the edge's
// end points taken in a canonical order, so two polygons sharing an edge get the same point bit for bit.
// They differ in the side-of-plane predicate:
//   filtered  the exact sign of orient3d(a, b, c, p) (CGAL's exact-predicates, inexact-constructions
//             kernel) for the splitter's input corners a, b, c and the rounded point p. Exact for what
//             it is asked, but p is a rounded construction: a split point is off its edge and off the
//             cutting plane by an ulp or so, and later decisions inherit that.
//   double    n.p - w in double with n, w from the splitter triangle's cross product, and "on the
//             plane" when |n.p - w| <= epsilon (relative to the input's bounds diagonal by default).
// The filtered kernel's exact signs of rounded points can disagree with convexity: a plane close to a
// run of nearly collinear vertices (a split point between the ends of an edge) may give them
// alternating signs, and clipping then makes overlapping pieces (double coverage). That is measured,
// not repaired: it is what inexact constructions cost. Neither kernel repairs T-junctions (a vertex of
// one fragment inside an edge of its neighbour), which is where rasterisation cracks come from; the
// exact builder does. The file format is the same: each node keeps its splitter's input corners as
// plane_points and the exactly rounded unit plane, so the runtime side test stays exact; what can go
// wrong is only which fragments went where.
#include "rounded_build.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numeric>
#include <string>
#include <unordered_map>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include "build_common.hpp"
#include "exact_kernel.hpp"
#include "model_assembly.hpp"

namespace lucent::detail {
namespace {

using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;

uint64_t bits(double v) {
  if (v == 0.0) v = 0.0;  // -0 and +0 alike
  uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

struct PointHash {
  std::size_t operator()(const glm::dvec3& p) const {
    return mix(bits(p.x) ^ mix(bits(p.y) ^ mix(bits(p.z))));
  }
};

struct InputTriangle {
  uint32_t object = 0;
  uint32_t source = 0;     // submission order among translucent triangles
  uint32_t point[3] = {};  // welded point ids: the plane's defining corners
  uint32_t attr[3] = {};   // vertex ids in the object's mesh
  glm::dvec3 normal{0.0};  // double kernel: unit normal and offset, n.p = w on the plane
  double offset = 0.0;
};

struct Node {
  uint32_t plane = 0;  // input triangle whose support plane splits here
  int32_t front = kNoChild;
  int32_t back = kNoChild;
  std::vector<uint32_t> polygons;
  bool unresolved = false;  // the rounded kernels take no split budget
};

class RoundedBuilder {
 public:
  RoundedBuilder(const Scene& scene, const BuildOptions& options) : scene_(scene), options_(options) {}
  BuildResult run();

 private:
  void gather_input();
  int side(uint32_t plane, const glm::dvec3& p);
  Placement classify(uint32_t poly, uint32_t plane, std::vector<int>& sides);
  glm::dvec3 cut(uint32_t plane, glm::dvec3 p, glm::dvec3 q) const;
  void split(uint32_t poly, uint32_t plane, const std::vector<int>& sides, uint32_t* front, uint32_t* back);
  void build_tree();
  void emit_model(BuildResult& result);
  uint32_t add_polygon(uint32_t tri, const std::vector<glm::dvec3>& pts);
  void progress(const char* phase, double fraction) const {
    if (options_.progress) options_.progress(phase, fraction);
  }

  struct Polygon {
    uint32_t tri, first, count;
  };

  const Scene& scene_;
  const BuildOptions& options_;
  std::vector<glm::dvec3> points_;  // welded input points
  std::vector<InputTriangle> tris_;
  std::vector<Polygon> polygons_;
  std::vector<glm::dvec3> vertices_;  // polygon i owns [first, first + count)
  std::vector<Node> nodes_;
  int32_t root_ = kNoChild;
  double epsilon_ = 0.0;
  std::size_t max_fragments_ = 0;
  std::size_t max_memory_ = 0;
  BuildStats stats_;
};

void RoundedBuilder::gather_input() {
  std::unordered_map<glm::dvec3, uint32_t, PointHash> point_ids;
  auto weld = [&](const glm::dvec3& p) {
    auto [it, fresh] = point_ids.emplace(p, static_cast<uint32_t>(points_.size()));
    if (fresh) points_.push_back(p);
    return it->second;
  };
  for_each_translucent_triangle(scene_, stats_, [&](uint32_t oi, uint32_t ti, uint32_t source) {
    const Object& o = scene_.objects[oi];
    const auto& t = o.mesh.triangles[ti];
    InputTriangle it;
    it.object = oi;
    it.source = source;
    for (int k = 0; k < 3; ++k) {
      it.attr[k] = t[k];
      it.point[k] = weld(o.mesh.positions[t[k]]);
    }
    if (is_degenerate_triangle(points_[it.point[0]], points_[it.point[1]], points_[it.point[2]])) {
      ++stats_.dropped_degenerate;  // as validate_scene would have (a scene made in code)
      return;
    }
    const glm::dvec3 &a = points_[it.point[0]], &b = points_[it.point[1]], &c = points_[it.point[2]];
    glm::dvec3 n = glm::cross(b - a, c - a);
    const double len = glm::length(n);
    it.normal = len > 0.0 && std::isfinite(len) ? n / len : glm::dvec3(0.0);
    it.offset = glm::dot(it.normal, a);
    tris_.push_back(it);
  });
  stats_.input_triangles = tris_.size();
  stats_.dropped_degenerate += scene_.stats.dropped_degenerate;

  if (options_.kernel == ArithmeticKernel::Double) {
    Bounds b;
    b.min = b.max = points_.empty() ? glm::dvec3(0.0) : points_[0];
    for (const auto& p : points_) {
      b.min = glm::min(b.min, p);
      b.max = glm::max(b.max, p);
    }
    epsilon_ = options_.epsilon_absolute ? options_.epsilon : options_.epsilon * b.diagonal();
    if (!(epsilon_ >= 0.0) || !std::isfinite(epsilon_))
      throw BuildError(scene_.source + ": --epsilon must be a finite, non-negative number");
  }
}

int RoundedBuilder::side(uint32_t plane, const glm::dvec3& p) {
  ++stats_.side_tests;
  const InputTriangle& t = tris_[plane];
  if (options_.kernel == ArithmeticKernel::Filtered) {
    auto point = [](const glm::dvec3& v) { return Epick::Point_3(v.x, v.y, v.z); };
    return static_cast<int>(CGAL::orientation(point(points_[t.point[0]]), point(points_[t.point[1]]),
                                              point(points_[t.point[2]]), point(p)));
  }
  const double s = glm::dot(t.normal, p) - t.offset;
  return s > epsilon_ ? 1 : (s < -epsilon_ ? -1 : 0);
}

Placement RoundedBuilder::classify(uint32_t poly, uint32_t plane, std::vector<int>& sides) {
  const Polygon& P = polygons_[poly];
  if (P.tri == plane) return Placement::Coplanar;
  sides.resize(P.count);
  bool pos = false, neg = false;
  for (uint32_t i = 0; i < P.count; ++i) {
    const int s = side(plane, vertices_[P.first + i]);
    sides[i] = s;
    pos |= s > 0;
    neg |= s < 0;
  }
  return placement_of(pos, neg);
}

// The split point of edge (p, q), computed from the end points in lexicographic order so that both
// polygons sharing the edge get the same double.
glm::dvec3 RoundedBuilder::cut(uint32_t plane, glm::dvec3 p, glm::dvec3 q) const {
  auto less = [](const glm::dvec3& u, const glm::dvec3& v) {
    return u.x != v.x ? u.x < v.x : (u.y != v.y ? u.y < v.y : u.z < v.z);
  };
  if (less(q, p)) std::swap(p, q);
  const InputTriangle& t = tris_[plane];
  const double dp = glm::dot(t.normal, p) - t.offset, dq = glm::dot(t.normal, q) - t.offset;
  double s = dp / (dp - dq);
  if (!(s >= 0.0)) s = 0.0;  // the filtered kernel's exact signs may disagree with these doubles
  if (!(s <= 1.0)) s = 1.0;
  return p + s * (q - p);
}

uint32_t RoundedBuilder::add_polygon(uint32_t tri, const std::vector<glm::dvec3>& pts) {
  polygons_.push_back({tri, static_cast<uint32_t>(vertices_.size()), static_cast<uint32_t>(pts.size())});
  vertices_.insert(vertices_.end(), pts.begin(), pts.end());
  return static_cast<uint32_t>(polygons_.size() - 1);
}

void RoundedBuilder::split(uint32_t poly, uint32_t plane, const std::vector<int>& sides, uint32_t* front,
                           uint32_t* back) {
  const Polygon P = polygons_[poly];
  std::vector<glm::dvec3> f, b;
  for (uint32_t i = 0; i < P.count; ++i) {
    const uint32_t j = (i + 1) % P.count;
    const glm::dvec3 vi = vertices_[P.first + i], vj = vertices_[P.first + j];
    if (sides[i] >= 0) f.push_back(vi);
    if (sides[i] <= 0) b.push_back(vi);
    if (sides[i] * sides[j] < 0) {
      const glm::dvec3 w = cut(plane, vi, vj);
      f.push_back(w);
      b.push_back(w);
    }
  }
  *front = add_polygon(P.tri, f);
  *back = add_polygon(P.tri, b);
  ++stats_.splits;
}

void RoundedBuilder::build_tree() {
  for (uint32_t i = 0; i < tris_.size(); ++i)
    add_polygon(i, {points_[tris_[i].point[0]], points_[tris_[i].point[1]], points_[tris_[i].point[2]]});
  if (tris_.empty()) return;

  struct Work {
    int32_t parent;
    bool front_side;
    std::vector<uint32_t> polys;
    std::size_t depth;
  };
  std::vector<uint32_t> all(tris_.size());
  std::iota(all.begin(), all.end(), 0u);
  std::vector<Work> stack;
  stack.push_back({kNoChild, false, std::move(all), 1});
  std::vector<int> sides;
  std::size_t live = tris_.size(), placed = 0, next_report = 0;
  while (!stack.empty()) {
    Work w = std::move(stack.back());
    stack.pop_back();
    const auto id = static_cast<int32_t>(nodes_.size());
    nodes_.emplace_back();
    if (w.parent == kNoChild)
      root_ = id;
    else if (w.front_side)
      nodes_[w.parent].front = id;
    else
      nodes_[w.parent].back = id;
    stats_.depth = std::max(stats_.depth, w.depth);

    const uint32_t plane = choose_splitter(
        w.polys, mix(options_.seed ^ mix(uint64_t(id))), options_,
        [&](uint32_t p) { return polygons_[p].tri; },
        [&](uint32_t p, uint32_t pl) { return classify(p, pl, sides); });
    nodes_[id].plane = plane;
    std::vector<uint32_t> front, back;
    const std::size_t splits_before = stats_.splits;
    detail::partition_node(
        w.polys, [&](uint32_t p) { return classify(p, plane, sides); },
        [&](uint32_t p) { nodes_[id].polygons.push_back(p); },
        [&](uint32_t p, uint32_t* f, uint32_t* b) {
          split(p, plane, sides, f, b);
          ++live;
        },
        front, back);
    stats_.add_node_splits(w.polys.size(), stats_.splits - splits_before);
    placed += nodes_[id].polygons.size();
    if (live > max_fragments_)
      throw BuildError(scene_.source + ": more than " + std::to_string(max_fragments_) +
                       " fragments (--max-fragments) with the " + kernel_name(options_.kernel) +
                       " kernel; the input needs more splitting than allowed");
    const std::size_t bytes = vertices_.capacity() * sizeof(glm::dvec3) +
                              polygons_.capacity() * sizeof(Polygon) +
                              nodes_.capacity() * (sizeof(Node) + 16);
    if (bytes > max_memory_)
      throw BuildError(scene_.source + ": the build would need more than " +
                       std::to_string(max_memory_ >> 20) + " MB (--max-memory-mb) at " +
                       std::to_string(live) + " fragments");
    if (placed >= next_report) {
      progress("tree", double(placed) / double(live));
      next_report = placed + std::max<std::size_t>(1, live / 100);
    }
    w.polys = {};
    if (!back.empty()) stack.push_back({id, false, std::move(back), w.depth + 1});
    if (!front.empty()) stack.push_back({id, true, std::move(front), w.depth + 1});
  }
  stats_.nodes = nodes_.size();
}

void RoundedBuilder::emit_model(BuildResult& result) {
  BspModel& model = result.model;
  ModelAssembler assembler(scene_, model);
  std::vector<std::vector<VertexAttributes>> attrs(scene_.objects.size());
  for (std::size_t oi = 0; oi < scene_.objects.size(); ++oi)
    if (scene_.objects[oi].translucent) attrs[oi] = object_attributes(scene_.objects[oi].mesh);

  // Output vertices: a corner keeps its own attribute vertex (shared across the mesh); any other point
  // is one per (position, source triangle), with attributes interpolated in that triangle.
  struct Key {
    uint64_t x, y, z;
    uint32_t object, owner;  // owner: attribute vertex of a corner, or kInterior | triangle
    bool operator==(const Key& o) const {
      return x == o.x && y == o.y && z == o.z && object == o.object && owner == o.owner;
    }
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      return mix(k.x ^ mix(k.y ^ mix(k.z ^ mix(uint64_t(k.object) << 32 | k.owner))));
    }
  };
  constexpr uint32_t kInterior = 0x80000000u;
  std::unordered_map<Key, uint32_t, KeyHash> ids;
  std::vector<glm::dvec3> exact_world;  // the double position of each output vertex, for the checker
  auto output_vertex = [&](uint32_t tri, const glm::dvec3& pos) {
    const InputTriangle& t = tris_[tri];
    int corner = -1;
    for (int k = 0; k < 3; ++k)
      if (points_[t.point[k]] == pos) corner = k;
    Key key{bits(pos.x), bits(pos.y), bits(pos.z), t.object,
            corner >= 0 ? t.attr[corner] : (kInterior | tri)};
    auto it = ids.find(key);
    if (it != ids.end()) return it->second;
    const auto& A = attrs[t.object];
    VertexAttributes va;
    if (corner >= 0) {
      va = A[t.attr[corner]];
    } else {
      va = interpolate_attributes(pos, points_[t.point[0]], points_[t.point[1]], points_[t.point[2]],
                                  A[t.attr[0]], A[t.attr[1]], A[t.attr[2]]);
    }
    const uint32_t id = assembler.add_vertex(pos, va);
    ids.emplace(key, id);
    exact_world.push_back(pos);
    return id;
  };

  // The runtime's exact side test needs the splitter's corners and its exactly rounded unit plane.
  exact::Kernel kernel(points_);
  auto plane = [&](const Node& bn, glm::dvec3(&defining)[3]) {
    const InputTriangle& t = tris_[bn.plane];
    for (int k = 0; k < 3; ++k) defining[k] = points_[t.point[k]];
    return kernel.plane_equation(kernel.add_plane(t.point[0], t.point[1], t.point[2]));
  };
  auto emit = [&](int32_t id) {
    for (uint32_t p : nodes_[id].polygons) {
      const Polygon& P = polygons_[p];
      const InputTriangle& src = tris_[P.tri];
      ++stats_.polygons;
      // Fan; a triangle whose rounded corners are exactly collinear is dropped (it covers nothing).
      for (uint32_t k = 1; k + 1 < P.count; ++k) {
        const glm::dvec3 &a = vertices_[P.first], &b = vertices_[P.first + k],
                         &c = vertices_[P.first + k + 1];
        if (glm::cross(b - a, c - a) == glm::dvec3(0.0)) continue;
        const uint32_t ia = output_vertex(P.tri, a), ib = output_vertex(P.tri, b),
                       ic = output_vertex(P.tri, c);
        assembler.add_triangle(ia, ib, ic, src.object, src.source);
      }
    }
  };
  // Depth-first preorder, front subtree first, as the exact builder lays nodes out.
  lay_out_nodes(scene_, nodes_, root_, model, plane, emit,
                [this](const char* phase, double f) { progress(phase, f); });
  const std::vector<glm::dvec3> opaque_points = assembler.finish_with_opaque_objects(scene_);
  stats_.fragments = model.translucent_triangles;
  if (options_.exact_vertices) {
    exact_world.insert(exact_world.end(), opaque_points.begin(), opaque_points.end());
    result.exact_vertices = ExactPoints::from_doubles(exact_world);
  }
}

BuildResult RoundedBuilder::run() {
  const auto start = std::chrono::steady_clock::now();
  gather_input();
  max_fragments_ = options_.max_fragments ? options_.max_fragments : 16 * tris_.size() + 1000000;
  max_memory_ = memory_limit(options_);
  progress("tree", 0.0);
  build_tree();
  BuildResult result;
  emit_model(result);
  stats_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  BuildInfo& info = result.model.info;
  info.kernel = static_cast<uint32_t>(options_.kernel);
  info.candidates = options_.candidates;
  info.seed = options_.seed;
  info.epsilon = epsilon_;
  info.input_triangles = stats_.input_triangles;
  info.dropped_degenerate = stats_.dropped_degenerate;
  info.depth = static_cast<uint32_t>(stats_.depth);
  result.stats = stats_;
  progress("done", 1.0);
  return result;
}

}  // namespace

BuildResult build_bsp_rounded(const Scene& scene, const BuildOptions& options) {
  RoundedBuilder builder(scene, options);
  return builder.run();
}

}  // namespace lucent::detail
