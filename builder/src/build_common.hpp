// Internal: what the exact builder (bsp_build.cpp) and the inexact kernels' builder (rounded_build.cpp)
// share, so that the kernels differ only in their arithmetic: the deterministic sampling, the splitter
// score, the input range check, the node layout and the memory default.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <unistd.h>

#include "huge_pages.hpp"
#include "lucent/build.hpp"

namespace lucent::detail {

/// Empties `v` and gives its memory back (clear() and `v = {}` keep the capacity).
template <class Vector>
void free_vector(Vector& v) {
  Vector().swap(v);
}

/// splitmix64: a tiny, portable PRNG step, so that sampling is identical on every platform.
inline uint64_t mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

/// Where a polygon lies against a plane.
enum class Placement { Front, Back, Coplanar, Spanning };

/// The placement of a polygon with a vertex in front (pos) and one behind (neg), or neither.
constexpr Placement placement_of(bool pos, bool neg) {
  if (pos && neg) return Placement::Spanning;
  if (pos) return Placement::Front;
  if (neg) return Placement::Back;
  return Placement::Coplanar;
}

/// A node's partition of its polygons: each goes to `front` or `back` by `place(p)`, a coplanar one to
/// `on_plane(p)`, and a spanning one to `split(p, &front_part, &back_part)`, whose parts go to both.
/// The same for both builders: only what place, on_plane and split do differs.
template <class Place, class OnPlane, class Split>
void partition_node(const std::vector<uint32_t>& polys, Place&& place, OnPlane&& on_plane, Split&& split,
                    std::vector<uint32_t>& front, std::vector<uint32_t>& back) {
  for (uint32_t p : polys) {
    switch (place(p)) {
      case Placement::Front:
        front.push_back(p);
        break;
      case Placement::Back:
        back.push_back(p);
        break;
      case Placement::Coplanar:
        on_plane(p);
        break;
      case Placement::Spanning: {
        uint32_t f, b;
        split(p, &f, &b);
        front.push_back(f);
        back.push_back(b);
        break;
      }
    }
  }
}

/// The runtime decides sides exactly for coordinates that are 0 or of magnitude in [2^-300, 2^300]
/// (robust_orient3d.hpp); validate_scene keeps loaded scenes inside that, and the builders check scenes
/// made in code. Throws BuildError naming the scene, the object and the vertex.
inline void check_coordinate_range(const Scene& scene, const Object& o, uint32_t vertex) {
  const glm::dvec3& p = o.mesh.positions[vertex];
  for (int c = 0; c < 3; ++c) {
    const double a = std::fabs(p[c]);
    if (!std::isfinite(a) || (a != 0.0 && (a < std::ldexp(1.0, -300) || a > 1e30)))
      throw BuildError(scene.source + ": object '" + o.name + "' vertex " + std::to_string(vertex) +
                       " has coordinate " + std::to_string(p[c]) +
                       " outside the supported range (0 or 2^-300 .. 1e30 in magnitude)");
  }
}

/// Calls visit(object index, triangle index, source) for each triangle of the scene's translucent
/// objects in submission order (`source` numbers them from 0), once its corners passed
/// check_coordinate_range; counts the opaque objects' triangles in stats.opaque_triangles.
template <class Visit>
void for_each_translucent_triangle(const Scene& scene, BuildStats& stats, Visit&& visit) {
  uint32_t source = 0;
  for (std::size_t oi = 0; oi < scene.objects.size(); ++oi) {
    const Object& o = scene.objects[oi];
    if (!o.translucent) {
      stats.opaque_triangles += o.mesh.triangles.size();
      continue;
    }
    for (std::size_t ti = 0; ti < o.mesh.triangles.size(); ++ti) {
      for (uint32_t v : o.mesh.triangles[ti]) check_coordinate_range(scene, o, v);
      visit(static_cast<uint32_t>(oi), static_cast<uint32_t>(ti), source++);
    }
  }
}

/// options.max_memory_bytes, or three quarters of the machine's physical memory when it is 0.
inline std::size_t memory_limit(const BuildOptions& options) {
  if (options.max_memory_bytes) return options.max_memory_bytes;
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? std::size_t(pages) / 4 * 3 * std::size_t(page) : std::size_t(1) << 34;
}

/// The support planes a node scores: all distinct ones of `polys` when there are at most
/// options.candidates polygons, else those of a seeded sample of that many, in order of first draw.
/// plane_of(poly) is a polygon's support plane. Returns the seed as the sampling left it, for draws
/// that follow.
template <class PlaneOf>
uint64_t sample_support_planes(const std::vector<uint32_t>& polys, uint64_t seed, const BuildOptions& options,
                               PlaneOf&& plane_of, std::vector<uint32_t>& candidates) {
  candidates.clear();
  const std::size_t k = std::max<uint32_t>(1, options.candidates);
  auto add_candidate = [&](uint32_t plane) {
    if (std::find(candidates.begin(), candidates.end(), plane) == candidates.end())
      candidates.push_back(plane);
  };
  if (polys.size() <= k) {
    for (uint32_t p : polys) add_candidate(plane_of(p));
  } else {
    for (std::size_t i = 0; i < k; ++i) {
      seed = mix(seed);
      add_candidate(plane_of(polys[seed % polys.size()]));
    }
  }
  return seed;
}

/// The splitter of a node: among its sampled support planes (sample_support_planes), the one with the
/// lowest split_weight * spanning + |front - back| over an evenly strided sample of score_sample
/// polygons. classify(poly, plane) is a polygon's Placement.
template <class PlaneOf, class Classify>
uint32_t choose_splitter(const std::vector<uint32_t>& polys, uint64_t node_seed, const BuildOptions& options,
                         PlaneOf&& plane_of, Classify&& classify) {
  std::vector<uint32_t> candidates;
  sample_support_planes(polys, node_seed, options, plane_of, candidates);
  if (candidates.size() == 1) return candidates[0];

  const std::size_t stride =
      std::max<std::size_t>(1, polys.size() / std::max<uint32_t>(1, options.score_sample));
  double best_score = 0.0;
  uint32_t best = candidates[0];
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    std::size_t front = 0, back = 0, spans = 0;
    for (std::size_t i = 0; i < polys.size(); i += stride) {
      switch (classify(polys[i], candidates[c])) {
        case Placement::Front:
          ++front;
          break;
        case Placement::Back:
          ++back;
          break;
        case Placement::Spanning:
          ++spans;
          break;
        case Placement::Coplanar:
          break;
      }
    }
    const double score = options.split_weight * double(spans) + std::fabs(double(front) - double(back));
    if (c == 0 || score < best_score) {
      best_score = score;
      best = candidates[c];
    }
  }
  return best;
}

/// Depth-first preorder of the tree at `root` (parents before children, front subtree before back), as
/// the .lbsp lays nodes out. `order_of` receives each node's position (kNoChild when unreachable).
template <class Nodes>
std::vector<int32_t> preorder(const Nodes& nodes, int32_t root, std::vector<int32_t>& order_of) {
  order_of.assign(nodes.size(), kNoChild);
  std::vector<int32_t> out;
  out.reserve(nodes.size());
  if (root == kNoChild) return out;
  std::vector<int32_t> stack{root};
  while (!stack.empty()) {
    const int32_t n = stack.back();
    stack.pop_back();
    order_of[n] = static_cast<int32_t>(out.size());
    out.push_back(n);
    if (nodes[n].back != kNoChild) stack.push_back(nodes[n].back);
    if (nodes[n].front != kNoChild) stack.push_back(nodes[n].front);
  }
  return out;
}

/// Fills the tree part of an output node: the exactly rounded unit plane `eq`, the three input points
/// that define it (so the runtime decides sides exactly) and the children of `built` renumbered by
/// `order_of`. A unit normal component below 2^-300 (a plane within 1e-90 of an axis plane, but not on
/// it) is outside the runtime's exact range: refused with a BuildError rather than written to a file
/// the runtime rejects.
template <class Node>
void set_node_plane(const Scene& scene, const std::array<double, 4>& eq, const glm::dvec3 (&points)[3],
                    const Node& built, const std::vector<int32_t>& order_of, BspNode& node) {
  for (int k = 0; k < 3; ++k)
    if (eq[k] != 0.0 && std::fabs(eq[k]) < std::ldexp(1.0, -300))
      throw BuildError(
          scene.source +
          ": a triangle's plane is tilted by less than 2^-300 from an axis plane (normal component " +
          std::to_string(eq[k]) + "); the runtime cannot decide sides exactly for it");
  std::copy(eq.begin(), eq.end(), node.plane);
  for (int k = 0; k < 3; ++k)
    for (int c = 0; c < 3; ++c) node.plane_points[3 * k + c] = points[k][c];
  node.front = built.front == kNoChild ? kNoChild : order_of[built.front];
  node.back = built.back == kNoChild ? kNoChild : order_of[built.back];
  node.unresolved = built.unresolved;
}

/// Lays the tree at `root` out in `model.nodes` in depth-first preorder (see preorder()), reporting the
/// "output" phase. For each node, in that order: `plane(built, points)` returns its exactly rounded unit
/// plane and fills the three input points that define it (see set_node_plane), and `emit(id)` appends
/// the node's triangles to the model, which then records them as the node's.
template <class Nodes, class Plane, class Emit, class Progress>
void lay_out_nodes(const Scene& scene, const Nodes& nodes, int32_t root, BspModel& model, Plane&& plane,
                   Emit&& emit, Progress&& progress) {
  std::vector<int32_t> order_of;
  const std::vector<int32_t> order = preorder(nodes, root, order_of);
  reserve_huge(model.nodes, order.size());
  model.nodes.resize(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    const auto& built = nodes[order[i]];
    BspNode& node = model.nodes[i];
    glm::dvec3 points[3];
    const std::array<double, 4> eq = plane(built, points);
    set_node_plane(scene, eq, points, built, order_of, node);
    node.first_triangle = static_cast<uint32_t>(model.indices.size() / 3);
    emit(order[i]);
    node.triangle_count = static_cast<uint32_t>(model.indices.size() / 3) - node.first_triangle;
    if (i % 1024 == 0) progress("output", double(i) / double(order.size()));
  }
  model.root = order.empty() ? kNoChild : 0;
}

}  // namespace lucent::detail
