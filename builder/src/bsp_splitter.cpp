// The exact builder, phase 2: choosing a node's splitting plane (see bsp_build.cpp for the overview).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <optional>
#include <vector>

#include "bsp_builder.hpp"

namespace lucent::bsp {

void Splitter::Sample::clear() {
  polys.clear(), planes.clear(), first.clear(), vertices.clear(), inputs.clear(), group_first.clear();
  x.clear(), y.clear(), z.clear(), error.clear(), lane_vertex.clear();
}

// polys[0], polys[step], ... with their vertices' positions, in groups of four lanes.
void Splitter::sample(const std::vector<uint32_t>& polys, std::size_t step, Sample& s) const {
  s.clear();
  for (std::size_t i = 0; i < polys.size(); i += step) {
    // The polygons ahead, at three distances: their places, then their vertex ids, then vertices.
    if (i + 16 * step < polys.size()) f_.prefetch(polys[i + 16 * step], 0);
    if (i + 8 * step < polys.size()) f_.prefetch(polys[i + 8 * step], 1);
    if (i + 4 * step < polys.size()) f_.prefetch(polys[i + 4 * step], 2);
    s.polys.push_back(polys[i]);
    s.planes.push_back(f_.plane_of(polys[i]));
    const auto first = static_cast<uint32_t>(s.vertices.size());
    s.first.push_back(first);
    s.group_first.push_back(static_cast<uint32_t>(s.lane_vertex.size() / 4));
    const PolygonStore::Polygon& P = f_.store.polygons[polys[i]];
    for (uint32_t k = 0; k < P.count; ++k) {
      const uint32_t v = f_.store.vertex[P.first + k];
      s.vertices.push_back(v);
      const VertexDef& d = f_.defs[v];
      s.inputs.push_back(d.kind == VertexKind::Input ? d.a : kNone);
    }
    for (uint32_t k = 0; k < P.count; k += 4)
      for (uint32_t l = 0; l < 4; ++l) {
        const bool real = k + l < P.count;
        const uint32_t v = f_.store.vertex[P.first + (real ? k + l : k)];
        const glm::dvec3& p = f_.position_of(v);
        s.x.push_back(p.x), s.y.push_back(p.y), s.z.push_back(p.z),
            s.error.push_back(f_.position_error_of(v));
        s.lane_vertex.push_back(real ? first + k + l : kNone);
      }
  }
  s.first.push_back(static_cast<uint32_t>(s.vertices.size()));
  s.group_first.push_back(static_cast<uint32_t>(s.lane_vertex.size() / 4));
  finish_sample(s);
}

// Polygons 0, step, 2 step, ... of `from`, as sample() would gather them.
void Splitter::subsample(const Sample& from, std::size_t step, Sample& s) const {
  s.clear();
  for (std::size_t k = 0; k < from.polys.size(); k += step) {
    s.polys.push_back(from.polys[k]);
    s.planes.push_back(from.planes[k]);
    const auto first = static_cast<uint32_t>(s.vertices.size());
    s.first.push_back(first);
    s.group_first.push_back(static_cast<uint32_t>(s.lane_vertex.size() / 4));
    for (uint32_t j = from.first[k]; j < from.first[k + 1]; ++j) {
      s.vertices.push_back(from.vertices[j]);
      s.inputs.push_back(from.inputs[j]);
    }
    for (uint32_t i = 4 * from.group_first[k]; i < 4 * from.group_first[k + 1]; ++i) {
      s.x.push_back(from.x[i]), s.y.push_back(from.y[i]), s.z.push_back(from.z[i]);
      s.error.push_back(from.error[i]);
      const uint32_t j = from.lane_vertex[i];
      s.lane_vertex.push_back(j == kNone ? kNone : j - from.first[k] + first);
    }
  }
  s.first.push_back(static_cast<uint32_t>(s.vertices.size()));
  s.group_first.push_back(static_cast<uint32_t>(s.lane_vertex.size() / 4));
  finish_sample(s);
}

// The codes' room and the most polygons of one plane.
void Splitter::finish_sample(Sample& s) {
  s.codes.assign(s.group_first.back(), 0);
  std::vector<uint32_t>& sorted = s.sorted_planes;
  sorted = s.planes;
  std::sort(sorted.begin(), sorted.end());
  s.most_coplanar = 0;
  for (std::size_t i = 0, j = 0; i < sorted.size(); i = j) {
    while (j < sorted.size() && sorted[j] == sorted[i]) ++j;
    s.most_coplanar = std::max(s.most_coplanar, j - i);
  }
}

namespace {
// A group's code (scoring_groups) as sides: bit 0 a lane in front, bit 1 one behind, bit 2 one open.
constexpr std::array<uint8_t, 256> kGroupSides = [] {
  std::array<uint8_t, 256> t{};
  for (unsigned c = 0; c < 256; ++c) {
    const unsigned front = c & 15u, behind = c >> 4;
    t[c] =
        uint8_t(unsigned(front != 0) | unsigned(behind != 0) << 1 | unsigned((front | behind) != 15u) << 2);
  }
  return t;
}();
}  // namespace

// The placements of the sample's polygons against the candidate, counted by PlaneCounts::add_sides:
// each vertex's side from the floating-point filter (scoring_groups), where it leaves the side open
// from exact(j), j the vertex's place in the sample. coplanar(k): sample polygon k lies on the candidate (a
// support plane), known without a test. The sides are exact, so the counts are those of exact side tests.
//
// The candidate is dropped (nullopt) as soon as its score cannot come out below `stop`: once it spans
// a polygon (no free-cut bonus), split_weight * spans so far + what |front - back| must keep whatever
// the polygons left do - kOnWeight * on_max (at most on_max sampled polygons lie on it) is a lower
// bound of its score. Each term is at most the final score's, and rounding is monotonic, so the bound
// holds in floating point too. Scorers pass stop = infinity where every candidate must be counted.
// The bound is looked at after each block of kBlock polygons (where it stops changes the work, not the
// result).
template <class Exact, class Coplanar>
std::optional<PlaneCounts> Splitter::count_sample(Sample& s, const detail::ScoringPlane& plane, Exact&& exact,
                                                  Coplanar&& coplanar, const Cutoff& cutoff,
                                                  Scratch& local) const {
  constexpr std::size_t kBlock = 16;
  const std::size_t polygons = s.polys.size();
  const bool can_stop = cutoff.stop < HUGE_VAL && options_.split_weight >= 0.0;
  uint8_t* codes = s.codes.data();
  PlaneCounts counts;
  for (std::size_t k0 = 0; k0 < polygons; k0 += kBlock) {
    const std::size_t k1 = std::min(polygons, k0 + kBlock);
    const uint32_t g0 = s.group_first[k0], g1 = s.group_first[k1];
    detail::scoring_groups(plane, s.x.data() + 4 * g0, s.y.data() + 4 * g0, s.z.data() + 4 * g0,
                           s.error.data() + 4 * g0, g1 - g0, codes + g0, variant_);
    local.scoring_tests += s.first[k1] - s.first[k0];
    for (std::size_t k = k0; k < k1; ++k) {
      if (coplanar(k)) {
        counts.add_sides(0);
        continue;
      }
      const uint32_t first = s.group_first[k], last = s.group_first[k + 1];
      unsigned sides = kGroupSides[codes[first]];
      for (uint32_t g = first + 1; g < last; ++g) sides |= kGroupSides[codes[g]];
      if (sides & detail::kScoredOpen) {
        sides &= detail::kScoredFront | detail::kScoredBehind;
        for (uint32_t g = first; g < last; ++g)
          for (uint32_t l = 0; l < 4; ++l) {
            const uint32_t j = s.lane_vertex[4 * g + l];
            if (j == kNone || (codes[g] >> l & 0x11u)) continue;
            const int side = exact(j);
            sides |= unsigned(side > 0) | unsigned(side < 0) << 1;
          }
      }
      counts.add_sides(sides);
    }
    if (can_stop && counts.spans > 0 && k1 < polygons) {
      const double left = double(polygons - k1);
      const double bound = options_.split_weight * double(counts.spans) +
                           std::max(0.0, std::fabs(double(counts.front) - double(counts.back)) - left) -
                           PlaneCounts::kOnWeight * double(cutoff.on_max);
      if (bound >= cutoff.stop) return std::nullopt;
    }
  }
  return counts;
}

// The free-plane search (BuildOptions::free_search): the node's support planes that none of its
// polygons spans, into local.free_planes (up to options.free_search, a seeded choice), and what the
// node knows of each of its planes into out.witnesses. A plane free at the parent is free here; one
// whose spanning polygon (its witness) is still here is not; the others are tested against the node's
// polygons, outward from the plane's own polygon, until one spans it, within
// options.free_search_budget tests per polygon of the node (planes left untested are left out of
// out.witnesses, so a child tests them).
void Splitter::search_free_planes(const std::vector<uint32_t>& polys, uint64_t seed, Scratch& local,
                                  const std::vector<Witness>& inherited, SplitterChoice& out) const {
  constexpr uint32_t kUntested = kNone - 1;
  const std::size_t n = polys.size();
  local.in_node.resize(f_.store.polygons.size(), 0);
  const uint32_t stamp = local.next_stamp();
  // The node's planes, each with the place in `polys` of its first polygon (the scan for a spanning
  // polygon starts there: one nearby is likelier to stay in the same child as the plane's polygons).
  std::vector<std::pair<uint32_t, uint32_t>>& planes = local.planes;
  planes.clear();
  for (std::size_t i = 0; i < n; ++i) {
    local.in_node[polys[i]] = stamp;
    planes.push_back({f_.plane_of(polys[i]), uint32_t(i)});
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
      if (f_.spans(p, w.plane, local.stats)) {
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
void Splitter::keep_witnesses(const std::vector<uint32_t>& polys, Scratch& local,
                              const std::vector<Witness>& inherited, std::vector<Witness>& kept) const {
  kept.clear();
  if (inherited.empty()) return;
  local.plane_mark.resize(f_.kernel->plane_count(), 0);
  const uint32_t stamp = local.next_stamp();
  for (uint32_t p : polys) local.plane_mark[f_.plane_of(p)] = stamp;
  for (const Witness& w : inherited)
    if (local.plane_mark[w.plane] == stamp) kept.push_back(w);
}

detail::ScoringPlane Splitter::scoring_plane(const std::array<uint32_t, 3>& through) const {
  return detail::scoring_plane(&f_.points[through[0]][0], &f_.points[through[1]][0],
                               &f_.points[through[2]][0]);
}

// Counts on a sample for a support plane (see count_sample for `stop`).
std::optional<PlaneCounts> Splitter::count_support_plane(Sample& on, uint32_t plane, double stop,
                                                         Scratch& local) const {
  Cutoff cutoff{stop, 0};
  if (stop < HUGE_VAL) cutoff.on_max = std::size_t(std::count(on.planes.begin(), on.planes.end(), plane));
  const detail::ScoringPlane* filter = f_.plane_filter(plane);  // the same numbers, made once per plane
  return count_sample(
      on, filter ? *filter : scoring_plane(f_.kernel->plane_points(plane)),
      [&](uint32_t j) {  // an input point is answered without reading its definition
        const uint32_t p = on.inputs[j];
        return p != kNone ? f_.kernel->side_of_point(plane, p, local.stats)
                          : f_.kernel->side(plane, f_.defs[on.vertices[j]], local.stats);
      },
      [&](std::size_t k) { return on.planes[k] == plane; }, cutoff, local);
}

// Counts on a sample for the unregistered plane through three input points. The polygons on it lie
// in one plane, so they share one support plane: at most on.most_coplanar of them.
std::optional<PlaneCounts> Splitter::count_point_plane(Sample& on, const std::array<uint32_t, 3>& through,
                                                       const detail::ScoringPlane& plane, double stop,
                                                       Scratch& local) const {
  std::optional<Kernel::Probe> probe;  // its interval plane, made when a vertex first needs it
  auto exact = [&](uint32_t j) {
    const uint32_t p = on.inputs[j];
    if (p == through[0] || p == through[1] || p == through[2]) return 0;
    if (!probe) probe = f_.kernel->probe(through[0], through[1], through[2]);
    return f_.kernel->side(*probe, f_.defs[on.vertices[j]], local.stats);
  };
  return count_sample(
      on, plane, exact, [](std::size_t) { return false; }, Cutoff{stop, on.most_coplanar}, local);
}

// Splitter::choose: the splitter of a node, from two families of candidates scored alike on an evenly strided
// sample of options.score_sample polygons, split_weight * spanning + |front - back| - kOnWeight * on, less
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
// The winner goes to `out` (see SplitterChoice). Splitter::Node runs the steps, in this order.
// One node's choice: the steps of Splitter::choose, on the node's samples and the running best.
class Splitter::Node {
 public:
  Node(const Splitter& splitter, const Work& work, uint64_t seed, Scratch& local, SplitterChoice& out)
      : sp_(splitter),
        f_(splitter.f_),
        options_(splitter.options_),
        work_(work),
        polys_(work.polys),
        n_(work.polys.size()),
        stride_(std::max<std::size_t>(1, n_ / std::max<uint32_t>(1, options_.score_sample))),
        seed_(seed),
        local_(local),
        out_(out) {}
  void choose();

 private:
  // A free cut that is sure progress: sampled polygons on both sides, or (support planes) on it.
  static bool free_progress(const PlaneCounts& c, bool support) {
    return c.spans == 0 && ((c.front > 0 && c.back > 0) || (support && c.on > 0));
  }
  bool take_inherited();
  void score_support_planes();
  void draw_point_planes();
  void score_point_planes();
  void found_free(const PlaneCounts& counts, double score, const PlaneChoice& c) {
    if (inherit_ && free_progress(counts, c.plane != kNone)) local_.free_found.push_back({score, c});
  }
  uint32_t input_point(std::size_t i, uint32_t other);
  void finish(const PlaneChoice& winner);

  const Splitter& sp_;
  const Fragments& f_;
  const BuildOptions& options_;
  const Work& work_;
  const std::vector<uint32_t>& polys_;
  const std::size_t n_, stride_;
  const uint64_t seed_;
  Scratch& local_;
  SplitterChoice& out_;
  uint64_t s_ = 0;              // the draws' random state, after the support planes' sample
  bool full_gathered_ = false;  // local_.full holds this node's sample
  bool inherit_ = false;        // free cuts are handed on
  std::size_t sampled_ = 0;     // the sampled support planes; the candidates after these are the search's
  uint32_t best_ = kNone;
  double best_score_ = 0.0;
  std::optional<PlaneCounts> best_counts_;  // the winner's, when scored
  bool point_plane_ = false;                // the winner is a point plane
};

void Splitter::choose(const Work& work, uint64_t seed, Scratch& local, SplitterChoice& out) const {
  Node(*this, work, seed, local, out).choose();
}

void Splitter::Node::choose() {
  out_ = SplitterChoice{};
  if (take_inherited()) return;
  local_.free_found.clear();
  inherit_ = options_.free_cut > 0.0 && options_.free_cut_inherit > 0;
  score_support_planes();
  if (n_ < 2 || options_.point_candidates == 0) {
    out_.plane = best_;
    finish({best_, out_.points});
    return;
  }
  draw_point_planes();
  score_point_planes();
  out_.plane = point_plane_ ? kNone : best_;
  out_.searched &= !point_plane_;
  finish({out_.plane, out_.points});
}

// The parent's other free cuts first: the first still free here is taken unscored.
bool Splitter::Node::take_inherited() {
  const std::vector<PlaneChoice>& inherited = work_.free_cuts;
  if (inherited.empty() || n_ <= 1) return false;
  sp_.sample(polys_, stride_, local_.full);
  full_gathered_ = true;
  for (std::size_t i = 0; i < inherited.size(); ++i) {
    const PlaneChoice& c = inherited[i];
    const bool support = c.plane != kNone;
    const PlaneCounts counts = support ? *sp_.count_support_plane(local_.full, c.plane, HUGE_VAL, local_)
                                       : *sp_.count_point_plane(local_.full, c.points, HUGE_VAL, local_);
    ++out_.inherited_tried;
    if (free_progress(counts, support)) {
      out_.free_cuts.assign(inherited.begin() + std::ptrdiff_t(i) + 1, inherited.end());
      out_.plane = c.plane;
      out_.points = c.points;
      out_.inherited = true;
      if (stride_ == 1) out_.whole = counts;
      sp_.keep_witnesses(polys_, local_, work_.witnesses, out_.witnesses);
      return true;
    }
  }
  return false;
}

// The support planes: a seeded sample of the node's, with the free planes the search finds, scored
// on the full sample when there is a choice to make.
void Splitter::Node::score_support_planes() {
  std::vector<uint32_t>& candidates = local_.candidates;
  s_ = detail::sample_support_planes(
      polys_, seed_, options_, [&](uint32_t p) { return f_.plane_of(p); }, candidates);
  sampled_ = candidates.size();
  if (options_.free_search > 0 && n_ > 1) {
    sp_.search_free_planes(polys_, mix(seed_ ^ 0x5eedu), local_, work_.witnesses, out_);
    for (uint32_t plane : local_.free_planes)  // distinct: only the sampled ones may repeat them
      if (std::find(candidates.begin(), candidates.end(), plane) == candidates.end())
        candidates.push_back(plane);
  }
  best_ = candidates[0];
  const bool score_faces = candidates.size() > 1 || (options_.point_candidates > 0 && n_ > 1);
  if (!score_faces) return;
  if (!full_gathered_) sp_.sample(polys_, stride_, local_.full);
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const uint32_t plane = candidates[c];
    const std::optional<PlaneCounts> scored =
        sp_.count_support_plane(local_.full, plane, c == 0 ? HUGE_VAL : best_score_, local_);
    if (!scored) continue;  // cannot win
    const PlaneCounts& counts = *scored;
    const double score = counts.score(options_);
    found_free(counts, score, {plane, {kNone, kNone, kNone}});
    if (c == 0 || score < best_score_)
      best_ = plane, best_score_ = score, best_counts_ = counts, out_.searched = c >= sampled_;
  }
}

// An input point among the vertices of polys_[i], drawn at random (a few tries: cut vertices are not).
// The full sample holds every polygon of a node it does not stride (its vertices' input points at hand).
uint32_t Splitter::Node::input_point(std::size_t i, uint32_t other) {
  if (stride_ == 1) {  // the polygon store is not read: the sample is in cache, the store is not
    const Sample& s = local_.full;
    const uint32_t first = s.first[i], count = s.first[i + 1] - first;
    for (int tries = 0; tries < 8; ++tries) {
      s_ = mix(s_);
      const uint32_t p = s.inputs[first + uint32_t((s_ >> 20) % count)];
      if (p != kNone && p != other) return p;
    }
    return kNone;
  }
  const PolygonStore::Polygon& P = f_.store.polygons[polys_[i]];
  for (int tries = 0; tries < 8; ++tries) {
    s_ = mix(s_);
    const VertexDef& d = f_.defs[f_.store.vertex[P.first + uint32_t((s_ >> 20) % P.count)]];
    const uint32_t p = d.kind == VertexKind::Input ? d.a : kNone;
    if (p != kNone && p != other) return p;
  }
  return kNone;
}

// The point planes drawn (two input points of a polygon, one of another), each distinct one scored on
// the coarse sample (every eighth polygon of the scoring sample) into the shortlist, which keeps the
// best kShortlist.
void Splitter::Node::draw_point_planes() {
  local_.shortlist.clear();
  Sample& coarse = local_.coarse;
  sp_.subsample(local_.full, 8, coarse);  // every eighth polygon of the full sample
  // A small node has few distinct such planes: a few draws per polygon find most of them.
  const std::size_t attempts = std::min<std::size_t>(options_.point_candidates, 8 * n_);
  local_.clear_tried(attempts);
  constexpr std::size_t kShortlist = 16;
  std::vector<double>& best = local_.shortlist_scores;  // a max-heap of the kShortlist best scores so far
  best.clear();
  bool dropped = false;
  for (std::size_t attempt = 0; attempt < attempts; ++attempt) {
    s_ = mix(s_);
    const std::size_t A = s_ % n_;
    const uint32_t a = input_point(A, kNone);
    if (a == kNone) continue;
    const uint32_t b = input_point(A, a);
    if (b == kNone) continue;
    s_ = mix(s_);
    const uint32_t c = input_point(s_ % n_, kNone);
    if (c == kNone || c == a || c == b) continue;
    // On A's support plane: that is a support plane (a candidate of the other family), with its id.
    // The filter proves most points off it.
    const uint32_t plane_a = stride_ == 1 ? local_.full.planes[A] : f_.plane_of(polys_[A]);
    const detail::ScoringPlane* filter_a = f_.plane_filter(plane_a);
    const glm::dvec3& pc = f_.points[c];
    if ((!filter_a || detail::scoring_code(*filter_a, pc.x, pc.y, pc.z, 0.0) == detail::kScoredOpen) &&
        f_.kernel->side_of_point(plane_a, c, local_.stats) == 0)
      continue;
    std::array<uint32_t, 3> key{a, b, c};
    std::sort(key.begin(), key.end());
    if (!local_.insert_tried(key)) continue;
    const std::array<uint32_t, 3> through{a, b, c};
    // Collinear points make no plane. The rounded normal is within 4u w_k of the exact one per axis
    // (float_scoring.cpp), below at_reach: a component above it proves the exact normal non-zero.
    const detail::ScoringPlane plane = sp_.scoring_plane(through);
    if (std::max({std::fabs(plane.n[0]), std::fabs(plane.n[1]), std::fabs(plane.n[2])}) <= plane.at_reach) {
      int cross[3];
      detail::cross_signs(&f_.points[a][0], &f_.points[b][0], &f_.points[c][0], cross);
      if (cross[0] == 0 && cross[1] == 0 && cross[2] == 0) continue;
    }
    // Once kShortlist planes are in, one that must score above all of them cannot get in.
    const double stop = best.size() < kShortlist ? HUGE_VAL : std::nextafter(best.front() / 8.0, HUGE_VAL);
    const std::optional<PlaneCounts> counts = sp_.count_point_plane(coarse, through, plane, stop, local_);
    if (!counts) {
      dropped = true;
      continue;
    }
    const double score = counts->score(options_) * 8.0;
    local_.shortlist.push_back({score, key, through});
    if (best.size() < kShortlist) {
      best.push_back(score);
      std::push_heap(best.begin(), best.end());
    } else if (score < best.front()) {
      std::pop_heap(best.begin(), best.end());
      best.back() = score;
      std::push_heap(best.begin(), best.end());
    }
  }
  // The best kShortlist, ordered (as they would be had none been dropped: a drop leaves more than
  // kShortlist drawn).
  if (local_.shortlist.size() > kShortlist || dropped) {
    const std::size_t keep = std::min(kShortlist, local_.shortlist.size());
    std::partial_sort(local_.shortlist.begin(), local_.shortlist.begin() + std::ptrdiff_t(keep),
                      local_.shortlist.end(), [](const auto& x, const auto& y) {
                        return x.score < y.score || (x.score == y.score && x.key < y.key);
                      });
    local_.shortlist.resize(keep);
  }
}

// The shortlist on the full sample: a point plane wins only with sampled polygons on both sides.
void Splitter::Node::score_point_planes() {
  for (const auto& entry : local_.shortlist) {
    const std::optional<PlaneCounts> scored =
        sp_.count_point_plane(local_.full, entry.points, best_score_, local_);
    if (!scored) continue;  // cannot win
    const PlaneCounts& counts = *scored;
    if (counts.front + counts.spans == 0 || counts.back + counts.spans == 0) continue;  // no progress
    const double score = counts.score(options_);
    found_free(counts, score, {kNone, entry.points});
    if (score < best_score_) {
      best_score_ = score;
      best_counts_ = counts;
      out_.points = entry.points;
      point_plane_ = true;
    }
  }
}

// The winner's counts for the tree's check; when it is a free cut, the other free cuts for the
// children, best first (ties in scoring order).
void Splitter::Node::finish(const PlaneChoice& winner) {
  if (stride_ == 1) out_.whole = best_counts_;
  if (!best_counts_ || best_counts_->spans != 0) return;
  std::stable_sort(local_.free_found.begin(), local_.free_found.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  for (const auto& [score, c] : local_.free_found) {
    if (out_.free_cuts.size() == options_.free_cut_inherit) break;
    if (!(c == winner)) out_.free_cuts.push_back(c);
  }
}

}  // namespace lucent::bsp
