// The exact builder, phase 2a: closed convex components laid out as chains (see bsp_build.cpp).
#include <algorithm>
#include <cassert>
#include <cmath>
#include <iterator>
#include <numeric>
#include <set>
#include <unordered_map>
#include <utility>
#include <vector>

#include "bsp_builder.hpp"

namespace lucent::bsp {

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
    auto shell = std::make_shared<ConvexShell>();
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
    if (!outer.empty()) stack_.push_back(child_work(w, id, link.o > 0, std::move(outer), depth, 2 + l));
  }

  // The rest, behind every link of the chain, and whatever of the shell waits with it.
  const std::size_t others_count = rest.size();
  for (const auto& f : fragments) rest.insert(rest.end(), f.begin(), f.end());
  stats_.convex_shell_triangles -= rest.size() - others_count;
  if (!rest.empty())
    stack_.push_back(child_work(w, parent, parent_front, std::move(rest), depth, 2 + uint64_t(nchords)));
  return true;
}

}  // namespace lucent::bsp
