// The exact builder, phase 2: choosing a node's splitting plane (see bsp_build.cpp for the overview).
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "bsp_builder.hpp"

namespace lucent::bsp {

// polys[0], polys[step], ... with their vertices and their input points (each once, in the order they are
// met; `slot` maps a point to its index while the sample is gathered and is all kNone again after).
void Builder::sample(const std::vector<uint32_t>& polys, std::size_t step, std::vector<uint32_t>& slot,
                     Sample& s) const {
  s.polys.clear(), s.first.clear(), s.deepest.clear(), s.vertices.clear(), s.groups.clear();
  s.last_group.clear();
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
  const auto zero = static_cast<uint32_t>(ids.size());  // the extra 0 at the end of signs
  for (Sample::Vertex& v : s.vertices)
    if (v.kind == VertexKind::ThreePlane) v.a = v.b = zero;
  for (std::size_t k = 0; k + 1 < s.first.size(); ++k) {
    for (uint32_t j = s.first[k]; j < s.first[k + 1]; j += Sample::kGroup) {
      std::array<uint32_t, 2 * Sample::kGroup> g;
      g.fill(zero);
      for (uint32_t i = 0; i < Sample::kGroup && j + i < s.first[k + 1]; ++i)
        g[2 * i] = s.vertices[j + i].a, g[2 * i + 1] = s.vertices[j + i].b;
      s.groups.push_back(g);
      s.last_group.push_back(j + Sample::kGroup >= s.first[k + 1]);
    }
  }
  for (uint32_t p : ids) slot[p] = kNone;
  kernel_->gather(s.points);
  s.signs.assign(ids.size() + 1, 0);
  s.sides.assign(ids.size() + 1, 0);
}

// classify() with Kernel::side for sample polygon k where its input points' signs (in s.signs) leave
// it open: what the points leave open goes to constructed(v). `plane` is the candidate's id, kNone for
// a probe. Returns bit 0 if a vertex is in front, bit 1 if one is behind.
template <class Constructed>
unsigned Builder::constructed_sides(const Sample& s, std::size_t k, uint32_t plane,
                                    const detail::PlaneFilter& filter, Constructed&& constructed) const {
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
  return unsigned(pos) | unsigned(neg) << 1;
}

// The placements of the sample's polygons against the candidate whose signs are in s.signs, counted
// by PlaneCounts::add_sides. coplanar(k): sample polygon k lies on the candidate (a support plane), known
// without a test. The same decisions as classify(), polygon by polygon.
template <class Constructed, class Coplanar>
PlaneCounts Builder::count_sample(Sample& s, uint32_t plane, const detail::PlaneFilter& filter,
                                  Constructed&& constructed, Coplanar&& coplanar) const {
  // The points' signs as side bits, once per point, so that a vertex costs a load and an or.
  const int8_t* signs = s.signs.data();
  uint8_t* point_sides = s.sides.data();
  for (std::size_t i = 0; i < s.signs.size(); ++i)
    point_sides[i] = static_cast<uint8_t>(uint8_t(signs[i] > 0) | uint8_t(signs[i] < 0) << 1);
  PlaneCounts counts;
  std::size_t k = 0;
  unsigned seen = 0;
  for (std::size_t g = 0; g < s.groups.size(); ++g) {
    const uint32_t* at = s.groups[g].data();
#pragma GCC unroll 8
    for (std::size_t i = 0; i < 2 * Sample::kGroup; ++i) seen |= point_sides[at[i]];
    if (s.last_group[g]) {
      // The input points alone decide unless a cut vertex's edge ends lie strictly on both sides (the
      // points' signs then include both) or a vertex is ThreePlane.
      const VertexKind deepest = s.deepest[k];
      unsigned sides = seen;
      if (coplanar(k))
        sides = 0;
      else if (deepest == VertexKind::ThreePlane || (deepest == VertexKind::EdgePlane && seen == 3))
        sides = constructed_sides(s, k, plane, filter, constructed);
      counts.add_sides(sides);
      seen = 0;
      ++k;
    }
  }
  return counts;
}

// The exact sides of a polygon's vertices against a plane it is not on: bit 0 if one is strictly in
// front, bit 1 if one is strictly behind. With `sides`, every vertex's side goes there (for split());
// without, the scan stops at the first two opposite sides.
unsigned Builder::vertex_sides(uint32_t poly, uint32_t plane, exact::KernelStats& stats,
                               std::vector<int>* sides) const {
  const PolygonStore::Polygon& P = store_.polygons[poly];
  if (sides) sides->resize(P.count);
  unsigned seen = 0;
  for (uint32_t i = 0; i < P.count; ++i) {
    const int s = kernel_->side(plane, defs_[store_.vertex[P.first + i]], stats);
    seen |= unsigned(s > 0) | unsigned(s < 0) << 1;
    if (sides)
      (*sides)[i] = s;
    else if (seen == 3)
      break;
  }
  return seen;
}

// Whether some vertex of the polygon is strictly in front of the plane and another strictly behind.
bool Builder::spans(uint32_t poly, uint32_t plane, exact::KernelStats& stats) const {
  return tris_[store_.polygons[poly].tri].plane != plane && vertex_sides(poly, plane, stats, nullptr) == 3;
}

// The free-plane search (BuildOptions::free_search): the node's support planes that none of its
// polygons spans, into local.free_planes (up to options.free_search, a seeded choice), and what the
// node knows of each of its planes into out.witnesses. A plane free at the parent is free here; one
// whose spanning polygon (its witness) is still here is not; the others are tested against the node's
// polygons, outward from the plane's own polygon, until one spans it, within
// options.free_search_budget tests per polygon of the node (planes left untested are left out of
// out.witnesses, so a child tests them).
void Builder::search_free_planes(const std::vector<uint32_t>& polys, uint64_t seed, Scratch& local,
                                 const std::vector<Witness>& inherited, SplitterChoice& out) const {
  constexpr uint32_t kUntested = kNone - 1;
  const std::size_t n = polys.size();
  local.in_node.resize(store_.polygons.size(), 0);
  const uint32_t stamp = local.next_stamp();
  // The node's planes, each with the place in `polys` of its first polygon (the scan for a spanning
  // polygon starts there: one nearby is likelier to stay in the same child as the plane's polygons).
  std::vector<std::pair<uint32_t, uint32_t>>& planes = local.planes;
  planes.clear();
  for (std::size_t i = 0; i < n; ++i) {
    local.in_node[polys[i]] = stamp;
    planes.push_back({tris_[store_.polygons[polys[i]].tri].plane, uint32_t(i)});
  }
  std::sort(planes.begin(), planes.end());
  planes.erase(std::unique(planes.begin(), planes.end(),
                           [](const auto& x, const auto& y) { return x.first == y.first; }),
               planes.end());
  std::vector<Witness>& known = out.witnesses;
  known.clear();
  auto parent = inherited.begin();
  for (const auto& entry : planes) {
    const uint32_t plane = entry.first;
    while (parent != inherited.end() && parent->plane < plane) ++parent;
    uint32_t poly = kUntested;
    if (parent != inherited.end() && parent->plane == plane &&
        (parent->poly == kNone || local.in_node[parent->poly] == stamp))
      poly = parent->poly;
    known.push_back({plane, poly});
  }
  const std::size_t budget = std::size_t(options_.free_search_budget) * n;
  std::size_t tests = 0;
  const std::size_t start = mix(seed) % known.size();
  for (std::size_t j = 0; j < known.size() && tests < budget; ++j) {
    const std::size_t k = (start + j) % known.size();
    Witness& w = known[k];
    if (w.poly != kUntested) continue;
    // Outward from the plane's first polygon: from, from + 1, from - 1, from + 2, ...
    const std::size_t from = planes[k].second;
    std::size_t i = 0;
    for (; i < n && tests < budget; ++i, ++tests) {
      const std::size_t step = (i + 1) / 2;
      const std::size_t at = i % 2 ? (from + step) % n : (from + n - step) % n;  // step <= n / 2
      const uint32_t p = polys[at];
      if (spans(p, w.plane, local.stats)) {
        w.poly = p;
        ++tests;
        break;
      }
    }
    if (w.poly == kUntested && i == n) w.poly = kNone;
  }
  out.search_tests = tests;
  local.free_planes.clear();
  for (const Witness& w : known)
    if (w.poly == kNone) local.free_planes.push_back(w.plane);
  known.erase(
      std::remove_if(known.begin(), known.end(), [](const Witness& w) { return w.poly == kUntested; }),
      known.end());
  // A seeded choice of options.free_search of the free planes (a partial Fisher-Yates shuffle).
  std::vector<uint32_t>& free = local.free_planes;
  const std::size_t k = std::min<std::size_t>(options_.free_search, free.size());
  for (std::size_t i = 0; i < k; ++i) {
    seed = mix(seed);
    std::swap(free[i], free[i + seed % (free.size() - i)]);
  }
  free.resize(k);
}

// The entries of `inherited` for planes of the node's polygons (a node that searched nothing hands on
// what its parent knew, without the planes it lost, so that the lists do not outgrow the nodes).
void Builder::keep_witnesses(const std::vector<uint32_t>& polys, Scratch& local,
                             const std::vector<Witness>& inherited, std::vector<Witness>& kept) const {
  kept.clear();
  if (inherited.empty()) return;
  local.plane_mark.resize(kernel_->plane_count(), 0);
  const uint32_t stamp = local.next_stamp();
  for (uint32_t p : polys) local.plane_mark[tris_[store_.polygons[p].tri].plane] = stamp;
  for (const Witness& w : inherited)
    if (local.plane_mark[w.plane] == stamp) kept.push_back(w);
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
// which peels off only a few polygons (docs/performance.md, "Free cuts" and "Inherited free cuts").
// The winner goes to `out` (see SplitterChoice).
void Builder::choose_splitter(const Work& work, uint64_t seed, Scratch& local, SplitterChoice& out) const {
  const std::vector<uint32_t>& polys = work.polys;
  const std::vector<PlaneChoice>& inherited = work.free_cuts;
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
    return count_sample(on, kNone, filter, constructed, [](std::size_t) { return false; });
  };

  // Counts on a sample for a support plane.
  auto count_support_plane = [&](Sample& on, uint32_t plane) {
    const detail::PlaneFilter filter =
        kernel_->sides_of_points(plane, on.points, on.signs.data(), local.stats);
    auto constructed = [&](const VertexDef& v) {
      return kernel_->side_of_constructed(plane, v, local.stats);
    };
    return count_sample(on, plane, filter, constructed,
                        [&](std::size_t k) { return plane_of(on.polys[k]) == plane; });
  };
  // A free cut that is sure progress: sampled polygons on both sides, or (support planes) on it.
  auto free_progress = [](const PlaneCounts& c, bool support) {
    return c.spans == 0 && ((c.front > 0 && c.back > 0) || (support && c.on > 0));
  };
  out = SplitterChoice{};
  std::vector<PlaneChoice>& free_cuts = out.free_cuts;
  std::array<uint32_t, 3>& points = out.points;
  Sample& full = local.full;
  bool full_gathered = false;  // `full` holds this node's sample
  // The parent's other free cuts first: the first still free here is taken unscored.
  if (!inherited.empty() && n > 1) {
    sample(polys, stride, local.slot, full);
    full_gathered = true;
    for (std::size_t i = 0; i < inherited.size(); ++i) {
      const PlaneChoice& c = inherited[i];
      const bool support = c.plane != kNone;
      const PlaneCounts counts =
          support ? count_support_plane(full, c.plane) : count_point_plane(full, c.points);
      ++out.inherited_tried;
      if (free_progress(counts, support)) {
        free_cuts.assign(inherited.begin() + std::ptrdiff_t(i) + 1, inherited.end());
        out.plane = c.plane;
        points = c.points;
        out.inherited = true;
        if (stride == 1) out.whole = counts;
        keep_witnesses(polys, local, work.witnesses, out.witnesses);
        return;
      }
    }
  }
  local.free_found.clear();
  const bool inherit = options_.free_cut > 0.0 && options_.free_cut_inherit > 0;
  auto found_free = [&](const PlaneCounts& counts, double score, const PlaneChoice& c) {
    if (inherit && free_progress(counts, c.plane != kNone)) local.free_found.push_back({score, c});
  };

  std::vector<uint32_t>& candidates = local.candidates;
  uint64_t s = detail::sample_support_planes(polys, seed, options_, plane_of, candidates);
  const std::size_t sampled = candidates.size();  // the candidates after these are the search's
  if (options_.free_search > 0 && n > 1) {
    search_free_planes(polys, mix(seed ^ 0x5eedu), local, work.witnesses, out);
    for (uint32_t plane : local.free_planes)  // distinct: only the sampled ones may repeat them
      if (std::find(candidates.begin(), candidates.end(), plane) == candidates.end())
        candidates.push_back(plane);
  }
  uint32_t best = candidates[0];
  double best_score = 0.0;
  std::optional<PlaneCounts> best_counts;  // the winner's, when scored
  const bool score_faces = candidates.size() > 1 || (options_.point_candidates > 0 && n > 1);
  if (score_faces) {
    if (!full_gathered) sample(polys, stride, local.slot, full);
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      const uint32_t plane = candidates[c];
      const PlaneCounts counts = count_support_plane(full, plane);
      const double score = counts.score(options_);
      found_free(counts, score, {plane, {kNone, kNone, kNone}});
      if (c == 0 || score < best_score)
        best = plane, best_score = score, best_counts = counts, out.searched = c >= sampled;
    }
  }
  // The winner's counts for build_tree's check; when it is a free cut, the other free cuts for the
  // children, best first (ties in scoring order).
  auto finish = [&](const PlaneChoice& winner) {
    if (stride == 1) out.whole = best_counts;
    if (!best_counts || best_counts->spans != 0) return;
    std::stable_sort(local.free_found.begin(), local.free_found.end(),
                     [](const auto& x, const auto& y) { return x.first < y.first; });
    for (const auto& [score, c] : local.free_found) {
      if (free_cuts.size() == options_.free_cut_inherit) break;
      if (!(c == winner)) free_cuts.push_back(c);
    }
  };
  if (n < 2 || options_.point_candidates == 0) {
    out.plane = best;
    finish({best, points});
    return;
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
    const PlaneCounts counts = count_point_plane(full, entry.points);
    if (counts.front + counts.spans == 0 || counts.back + counts.spans == 0) continue;  // no progress
    const double score = counts.score(options_);
    found_free(counts, score, {kNone, entry.points});
    if (score < best_score) {
      best_score = score;
      best_counts = counts;
      points = entry.points;
      point_plane = true;
    }
  }
  out.plane = point_plane ? kNone : best;
  out.searched &= !point_plane;
  finish({out.plane, points});
}

}  // namespace lucent::bsp
