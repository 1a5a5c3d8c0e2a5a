// The exact builder, phase 2a: the input's connected components, and the closed convex ones laid out as
// chains (see bsp_build.cpp).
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
//
// Code: Components (finding them, and per node the whole-component moves of bsp_build.cpp), then the
// certificate (ShellMesh, a half-edge mesh of the component), then the layout (ConvexShells::Chain).

// ---------------------------------------------------------------------------------------------------
// Components

void Components::find(const Fragments& f) {
  const auto n = static_cast<uint32_t>(f.tris.size());
  detail::BigVector<uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  auto root = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  {
    detail::BigVector<uint32_t> at_point(f.points.size(), kNone);
    for (uint32_t t = 0; t < n; ++t)
      for (uint32_t p : f.tris[t].point) {
        if (at_point[p] == kNone) {
          at_point[p] = t;
          continue;
        }
        const uint32_t a = root(at_point[p]), b = root(t);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the root is the smallest triangle
      }
  }
  component_of_.assign(n, kNone);
  for (uint32_t t = 0; t < n; ++t) {
    const uint32_t r = root(t);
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
    bound(f, c);
    // A closed surface has at least four triangles; a radius that is not finite cannot prove anything.
    c.eligible = c.count >= 4 && std::isfinite(c.radius);
    eligible_ += c.eligible;
  }
  count_.assign(components_.size(), 0);
  side_.assign(components_.size(), 0);
}

// The component's ball (the centre of its bounding box, the proven distance to its farthest point)
// and its extreme points.
void Components::bound(const Fragments& f, Component& c) const {
  const std::vector<glm::dvec3>& points = f.points;
  const uint32_t* tri = tris(c);
  glm::dvec3 lo = points[f.tris[tri[0]].point[0]], hi = lo;
  for (uint32_t i = 0; i < c.count; ++i)
    for (uint32_t p : f.tris[tri[i]].point) lo = glm::min(lo, points[p]), hi = glm::max(hi, points[p]);
  c.center = 0.5 * lo + 0.5 * hi;
  for (uint32_t i = 0; i < c.count; ++i)
    for (uint32_t p : f.tris[tri[i]].point)
      for (int a = 0; a < 3; ++a) {
        uint32_t& low = c.extreme[2 * a];
        uint32_t& high = c.extreme[2 * a + 1];
        if (i == 0 && p == f.tris[tri[0]].point[0]) low = high = p;
        if (points[p][a] < points[low][a] || (points[p][a] == points[low][a] && p < low)) low = p;
        if (points[p][a] > points[high][a] || (points[p][a] == points[high][a] && p < high)) high = p;
      }
  double far = 0.0;
  for (uint32_t i = 0; i < c.count; ++i)
    for (uint32_t p : f.tris[tri[i]].point) {
      const glm::dvec3 d = points[p] - c.center;
      far = std::max(far, d.x * d.x + d.y * d.y + d.z * d.z);
    }
  c.radius = exact::distance_bound(far);
}

void Components::retire(uint32_t c) {
  Component& k = components_[c];
  if (!k.eligible) return;
  k.eligible = false;
  --eligible_;
}

void Components::group(const Fragments& f, const std::vector<uint32_t>& polys) {
  for (uint32_t c : touched_) count_[c] = 0;
  touched_.clear();
  if (components_.size() == 1 && !polys.empty()) {  // one component holds every polygon: none looked up
    count_[0] = uint32_t(polys.size());
    touched_.push_back(0);
    return;
  }
  for (uint32_t p : polys) {
    const uint32_t c = component_of_[f.store.polygons[p].tri];
    if (count_[c]++ == 0) touched_.push_back(c);
  }
}

bool Components::sort_wholes(const Kernel& kernel, uint32_t plane) {
  bool moves = false;
  for (uint32_t c : touched_) {
    side_[c] = 0;
    if (touched_.size() < 2 || count_[c] < 4) continue;
    const Component& k = components_[c];
    if (kernel.ball_on_side(plane, k.center, k.radius, 1))
      side_[c] = 1;
    else if (kernel.ball_on_side(plane, k.center, k.radius, -1))
      side_[c] = -1;
    moves |= side_[c] != 0;
  }
  return moves;
}

// ---------------------------------------------------------------------------------------------------
// The certificate

namespace {

// A component as a half-edge mesh over local vertex ids: half-edge h = 3 f + k runs from corner k of
// face f to corner k + 1. The steps of the certificate, in the order they run (see the comment at the
// top): (1) closed_manifold, (3) flip_reflex_edges, (2) strictly_inside, (4) ray_meets_one_face.
class ShellMesh {
 public:
  // `local`: point -> local id (kNone for points not met yet); the component's points get theirs, in
  // order of first use, and go to `points`.
  ShellMesh(const Fragments& f, const uint32_t* tri, uint32_t faces, detail::BigVector<uint32_t>& local,
            std::vector<uint32_t>& points)
      : points_(f.points), shell_points_(points), faces_(faces), half_edges_(3 * faces) {
    points.clear();
    for (uint32_t t = 0; t < faces; ++t)
      for (uint32_t p : f.tris[tri[t]].point)
        if (local[p] == kNone) local[p] = static_cast<uint32_t>(points.size()), points.push_back(p);
    vertices_ = static_cast<uint32_t>(points.size());
    fv_.resize(half_edges_), original_.resize(faces), twin_.resize(half_edges_);
    for (uint32_t t = 0; t < faces; ++t) {
      original_[t] = tri[t];
      for (int k = 0; k < 3; ++k) fv_[3 * t + k] = local[f.tris[tri[t]].point[k]];
    }
  }

  bool closed_manifold();
  bool flip_reflex_edges();
  bool strictly_inside(const glm::dvec3& c) const;
  bool ray_meets_one_face(const glm::dvec3& c) const;
  uint32_t vertices() const { return vertices_; }
  const glm::dvec3& P(uint32_t v) const { return points_[shell_points_[v]]; }
  // The edges of M' (CSR over local ids) and its faces that are input triangles (unflipped), ascending.
  void edges(std::vector<uint32_t>& first, std::vector<uint32_t>& adj) const;
  void unflipped(std::vector<uint32_t>& tris) const;

 private:
  static uint32_t next(uint32_t h) { return h % 3 == 2 ? h - 2 : h + 1; }
  static uint32_t prev(uint32_t h) { return h % 3 == 0 ? h + 2 : h - 1; }
  bool reflex(uint32_t h) const {
    const uint32_t f = h - h % 3;
    return orient(P(fv_[f]), P(fv_[f + 1]), P(fv_[f + 2]), P(fv_[prev(twin_[h])])) > 0;
  }
  bool flip(uint32_t h);

  const std::vector<glm::dvec3>& points_;
  const std::vector<uint32_t>& shell_points_;
  uint32_t faces_, half_edges_, vertices_ = 0;
  std::vector<uint32_t> fv_, original_, twin_;  // per half-edge its origin; per face its input triangle
};

// (1) Closed, oriented, manifold, Euler characteristic 2. Half-edges by origin (CSR); the twin of
// u -> v is the one v -> u, which must exist once, as u -> v itself.
bool ShellMesh::closed_manifold() {
  std::vector<uint32_t> out_first(vertices_ + 1, 0), out_edges(half_edges_);
  for (uint32_t h = 0; h < half_edges_; ++h) ++out_first[fv_[h] + 1];
  for (uint32_t v = 0; v < vertices_; ++v) out_first[v + 1] += out_first[v];
  {
    std::vector<uint32_t> fill(out_first.begin(), out_first.end() - 1);
    for (uint32_t h = 0; h < half_edges_; ++h) out_edges[fill[fv_[h]]++] = h;
  }
  for (uint32_t h = 0; h < half_edges_; ++h) {
    const uint32_t u = fv_[h], v = fv_[next(h)];
    uint32_t found = 0, same = 0;
    for (uint32_t i = out_first[v]; i < out_first[v + 1]; ++i)
      if (fv_[next(out_edges[i])] == u) twin_[h] = out_edges[i], ++found;
    for (uint32_t i = out_first[u]; i < out_first[u + 1]; ++i) same += fv_[next(out_edges[i])] == v;
    if (found != 1 || same != 1) return false;  // a border, a flipped face or an edge used twice
  }
  if (int64_t(vertices_) - int64_t(half_edges_ / 2) + int64_t(faces_) != 2) return false;
  for (uint32_t v = 0; v < vertices_; ++v) {
    const uint32_t start = out_edges[out_first[v]], degree = out_first[v + 1] - out_first[v];
    uint32_t h = start, fan = 0;
    do {
      h = twin_[prev(h)];
      if (++fan > degree) return false;
    } while (h != start);
    if (fan != degree) return false;  // two fans meet at the vertex
  }
  return true;
}

// Flips the edge of half-edge h (u -> v, between faces (u, v, x) and (v, u, y)) to x-y; false when
// x-y is one point or an edge already.
bool ShellMesh::flip(uint32_t h) {
  const uint32_t g = twin_[h], f1 = h - h % 3, f2 = g - g % 3;
  const uint32_t u = fv_[h], v = fv_[next(h)], x = fv_[prev(h)], y = fv_[prev(g)];
  if (x == y) return false;
  // The new edge x-y must not exist already: walk the fan of x.
  const uint32_t start = prev(h);  // x -> u
  uint32_t e = start, guard = 0;
  do {
    if (fv_[next(e)] == y) return false;
    e = twin_[prev(e)];
    if (++guard > half_edges_) return false;
  } while (e != start);
  const uint32_t a1 = twin_[next(h)], a2 = twin_[prev(h)], b1 = twin_[next(g)], b2 = twin_[prev(g)];
  fv_[f1] = x, fv_[f1 + 1] = u, fv_[f1 + 2] = y;  // (x, u, y)
  fv_[f2] = y, fv_[f2 + 1] = v, fv_[f2 + 2] = x;  // (y, v, x)
  auto link = [&](uint32_t a, uint32_t b) { twin_[a] = b, twin_[b] = a; };
  link(f1, a2), link(f1 + 1, b1), link(f1 + 2, f2 + 2), link(f2, b2), link(f2 + 1, a1);
  original_[f1 / 3] = original_[f2 / 3] = kNone;
  return true;
}

// (3) Flip reflex edges until none is left. Each flip adds the positive volume of the tetrahedron of
// its quad to the enclosed volume, so no configuration repeats; the budget only bounds the work.
// Worklist: an edge is tested again only when a face beside it changes. The new diagonal of a flip
// needs no test: its determinant is the flipped edge's with the sign reversed (an odd permutation of
// the same four points), so it is strictly convex.
bool ShellMesh::flip_reflex_edges() {
  std::vector<uint32_t> work;
  std::vector<uint8_t> queued(half_edges_, 0);
  for (uint32_t h = half_edges_; h-- > 0;)
    if (h < twin_[h]) work.push_back(h), queued[h] = 1;
  std::size_t flips = 0;
  while (!work.empty()) {
    const uint32_t h = work.back();
    work.pop_back();
    queued[h] = 0;
    if (!reflex(h)) continue;
    if (++flips > half_edges_ || !flip(h)) return false;
    const uint32_t f1 = h - h % 3, f2 = twin_[f1 + 2] - 2;
    for (uint32_t e : {f1, f1 + 1, f2, f2 + 1}) {
      const uint32_t r = std::min(e, twin_[e]);  // one half-edge per edge in the worklist
      if (!queued[r] && !queued[std::max(e, twin_[e])]) work.push_back(r), queued[r] = 1;
    }
  }
  return true;
}

// (2) c strictly behind every face.
bool ShellMesh::strictly_inside(const glm::dvec3& c) const {
  for (uint32_t f = 0; f < half_edges_; f += 3)
    if (orient(P(fv_[f]), P(fv_[f + 1]), P(fv_[f + 2]), c) >= 0) return false;
  return true;
}

// (4) The ray from c through the centre of face 0 (rounded: it need only be generic) meets one face.
bool ShellMesh::ray_meets_one_face(const glm::dvec3& c) const {
  const glm::dvec3 q = in_exact_range((P(fv_[0]) + P(fv_[1]) + P(fv_[2])) / 3.0);
  if (q == c) return false;
  uint32_t hits = 0;
  for (uint32_t f = 0; f < half_edges_; f += 3) {
    const glm::dvec3 &a = P(fv_[f]), &b = P(fv_[f + 1]), &d = P(fv_[f + 2]);
    const int s1 = orient(c, a, b, q);
    if (s1 < 0) continue;
    const int s2 = orient(c, b, d, q);
    if (s2 < 0) continue;
    const int s3 = orient(c, d, a, q);
    if (s3 < 0) continue;
    if (s1 == 0 || s2 == 0 || s3 == 0) return false;  // the ray grazes an edge: not generic
    ++hits;
  }
  return hits == 1;
}

void ShellMesh::edges(std::vector<uint32_t>& first, std::vector<uint32_t>& adj) const {
  first.assign(vertices_ + 1, 0);
  for (uint32_t h = 0; h < half_edges_; ++h) ++first[fv_[h] + 1];
  for (uint32_t v = 0; v < vertices_; ++v) first[v + 1] += first[v];
  adj.resize(half_edges_);
  std::vector<uint32_t> fill(first.begin(), first.end() - 1);
  for (uint32_t h = 0; h < half_edges_; ++h) adj[fill[fv_[h]]++] = fv_[next(h)];
}

void ShellMesh::unflipped(std::vector<uint32_t>& tris) const {
  tris.clear();
  for (uint32_t f = 0; f < faces_; ++f)
    if (original_[f] != kNone) tris.push_back(original_[f]);
  std::sort(tris.begin(), tris.end());
}

}  // namespace

// The certificate for `component` into `shell` (point_local_ holds the shell's local ids after, for
// the caller to reset).
bool ConvexShells::certify(const Components& components, const Fragments& f, uint32_t component,
                           ConvexShell& shell) {
  const Component& comp = components[component];
  const uint32_t* tri = components.tris(comp);
  if (point_local_.empty()) point_local_.assign(f.points.size(), kNone);
  ShellMesh mesh(f, tri, comp.count, point_local_, shell.points);
  if (!mesh.closed_manifold() || !mesh.flip_reflex_edges()) return false;
  // (2) The average of the vertices.
  glm::dvec3 sum(0.0);
  for (uint32_t v = 0; v < mesh.vertices(); ++v) sum += mesh.P(v);
  shell.inside = in_exact_range(sum / double(mesh.vertices()));
  if (!mesh.strictly_inside(shell.inside) || !mesh.ray_meets_one_face(shell.inside)) return false;
  // Certified. Keep the edges of M' for the walks and sort the triangles into faces and chords.
  mesh.edges(shell.adj_first, shell.adj);
  mesh.unflipped(shell.hull_tris);
  shell.reflex_tris.clear();
  std::set_difference(tri, tri + comp.count, shell.hull_tris.begin(), shell.hull_tris.end(),
                      std::back_inserter(shell.reflex_tris));
  return true;
}

void ConvexShells::retire(Components& components, uint32_t component) {
  if (!components[component].eligible) return;
  components.retire(component);
  if (!cache_.empty()) cache_[component].reset();
}

// The certificate, computed once per component and kept until the shell is laid out or cut.
const ConvexShell* ConvexShells::shell_of(Components& components, const Fragments& f, uint32_t component) {
  Component& c = components[component];
  if (!c.eligible) return nullptr;
  if (cache_.empty()) cache_.resize(components.size());
  if (c.certified < 0) {
    auto shell = std::make_shared<ConvexShell>();
    const bool ok = certify(components, f, component, *shell);
    for (uint32_t p : shell->points) point_local_[p] = kNone;
    c.certified = ok;
    if (ok) cache_[component] = std::move(shell);
  }
  if (!c.certified) {
    retire(components, component);
    return nullptr;
  }
  return cache_[component].get();
}

// ---------------------------------------------------------------------------------------------------
// The layout

// Any component with polygons here qualifies: the pieces of a certified shell (a subset of its
// triangles, some of them cut) keep every property the chain relies on, since each piece lies inside
// its triangle (faces on supporting planes, chords with exact front sets). The largest one: the others
// must fit inside it. kNone when there is none, or when it has too few polygons here: the planning is
// linear in the shell's size, not worth it for a few leftover pieces (the front subtrees of chords,
// usually one triangle), which the general path places as cheaply.
uint32_t ConvexShells::pick(const Components& components) const {
  uint32_t best = kNone;
  for (uint32_t c : components.touched()) {
    const Component& k = components[c];
    if (k.eligible && (best == kNone || k.radius > components[best].radius ||
                       (k.radius == components[best].radius && c < best)))
      best = c;
  }
  if (best == kNone || components.here(best) < std::max<uint32_t>(8, components[best].count / 64))
    return kNone;
  return best;
}

// The ball that holds everything else here: the balls of the components wholly here, and the vertices
// (padded by their rounding) of the pieces of the others, which may be far smaller.
ConvexShells::Ball ConvexShells::others_ball(uint32_t best, const std::vector<uint32_t>& polys,
                                             const Components& components, Fragments& f) {
  Ball ball;
  glm::dvec3 lo(0.0), hi(0.0);
  auto cover = [&](const glm::dvec3& klo, const glm::dvec3& khi) {
    lo = ball.others ? glm::min(lo, klo) : klo;
    hi = ball.others ? glm::max(hi, khi) : khi;
    ball.others = true;
  };
  bool pieces = false;
  for (uint32_t c : components.touched()) {
    if (c == best) continue;
    const Component& k = components[c];
    if (components.here(c) < k.count) {
      pieces = true;
      continue;
    }
    cover(k.center - glm::dvec3(k.radius), k.center + glm::dvec3(k.radius));
  }
  auto piece = [&](uint32_t p) {
    const uint32_t c = components.of(f.store.polygons[p].tri);
    return c != best && components.here(c) < components[c].count;
  };
  if (pieces)
    for (uint32_t p : polys)
      if (piece(p)) {
        const auto& P = f.store.polygons[p];
        for (uint32_t i = 0; i < P.count; ++i) {
          const glm::dvec3& x = f.position_of(f.store.vertex[P.first + i]);
          cover(x, x);
        }
      }
  ball.center = 0.5 * lo + 0.5 * hi;
  auto reach = [&](const glm::dvec3& x, double r) {
    const glm::dvec3 d = x - ball.center;
    ball.radius =
        std::max(ball.radius, std::nextafter(exact::distance_bound(d.x * d.x + d.y * d.y + d.z * d.z) + r,
                                             HUGE_VAL));  // rounded up
  };
  for (uint32_t c : components.touched())
    if (c != best && components.here(c) == components[c].count)
      reach(components[c].center, components[c].radius);
  if (pieces) {
    if (position_error_ < 0)
      position_error_ = 2.0 * f.kernel->position_error();  // per coordinate, so x2 > sqrt 3
    for (uint32_t p : polys)
      if (piece(p)) {
        const auto& P = f.store.polygons[p];
        for (uint32_t i = 0; i < P.count; ++i)
          reach(f.position_of(f.store.vertex[P.first + i]), position_error_);
      }
  }
  return ball;
}

// One node's chain: plan() makes the links and the proofs, lay_out() the nodes. It holds the shell's
// local ids in point_local_ and its triangles' polygons here in tri_poly_ while it lives.
class ConvexShells::Chain {
 public:
  Chain(ConvexShells& shells, Components& components, BuildContext& at, Work& w, uint32_t best,
        const ConvexShell& shell, const Ball& ball);
  ~Chain();
  Chain(const Chain&) = delete;
  Chain& operator=(const Chain&) = delete;
  /// The links and their proofs, the chords' front sets; false: leave the node to the general path.
  bool plan();
  void lay_out();

 private:
  // A chain link: a plane, the triangles on it, and the sign o that turns the plane's own orientation
  // (the first triangle merged into it) into the shell's: o * side > 0 is outside.
  struct Link {
    uint32_t plane;
    int o;
    uint32_t first, count;  // its triangles in the hull's or the chords' link_tris
    bool laid = true;       // false: the rest is not proven behind it, the link waits below the chain
  };
  // A reflex triangle with a vertex in front of a chord link, and whether that link would cut it.
  struct Candidate {
    uint32_t reflex;
    bool spanning;
  };
  std::vector<uint32_t> present(const std::vector<uint32_t>& all) const;
  void make_links(const std::vector<uint32_t>& tris, std::vector<Link>& links,
                  std::vector<uint32_t>& link_tris);
  int orientation(const Link& l, uint32_t t) const;
  bool rest_behind(const Link& l);
  std::size_t prove(std::vector<Link>& links, const std::vector<uint32_t>& link_tris);
  uint32_t reflex_index(uint32_t t) const {
    return static_cast<uint32_t>(std::lower_bound(shell_.reflex_tris.begin(), shell_.reflex_tris.end(), t) -
                                 shell_.reflex_tris.begin());
  }
  void index_reflex();
  bool chord_front(uint32_t l, std::size_t& budget);
  int32_t chain_node(const Link& l);
  void lay_hull();
  void order_chords();
  void lay_chord(uint32_t l, int32_t id);
  void finish_chord(uint32_t l);
  void placed_out(uint32_t i);

  ConvexShells& shells_;
  Components& components_;
  Fragments& f_;
  Tree& tree_;
  BuildContext& ctx_;
  Work& w_;
  const uint32_t best_;
  const ConvexShell& shell_;
  const Ball ball_;
  std::vector<uint32_t> here_;  // the shell's triangles with a piece at this node (one piece each)
  std::vector<uint32_t> rest_;  // the node's other polygons (then, those that wait below the chain)
  std::size_t exact_budget_;    // polygons of the rest classified
  std::vector<int> sides_;
  std::vector<Link> hull_, chords_;
  std::vector<uint32_t> hull_tris_, chord_tris_;
  // The chords' walks: per reflex triangle its link (kNone: not here), corners (local vertices), the
  // reflex triangles at each vertex (CSR at_first_/at_), per link its candidates (CSR cand_first_/cand_)
  // and the pairs (blocking link, blocked link).
  uint32_t nchords_ = 0, nreflex_ = 0;
  std::vector<uint32_t> chord_of_, corner_, at_first_, at_;
  std::vector<uint32_t> cand_first_;
  std::vector<Candidate> cand_;
  std::vector<std::pair<uint32_t, uint32_t>> blocks_;
  std::vector<uint32_t> stamp_, seen_, front_, queue_;
  std::vector<int8_t> sign_;
  // The layout: where the next link hangs; per reflex triangle its fragments still in the chain; per
  // chord link its fragments left, the links it still waits for, whether it is done, the ones it
  // blocks (CSR dep_first_/deps_); the links ready, smallest first.
  int32_t parent_;
  bool parent_front_;
  std::size_t depth_;
  std::vector<std::vector<uint32_t>> fragments_;
  std::vector<uint32_t> left_, blocked_by_, dep_first_, deps_;
  std::vector<uint8_t> done_;
  std::set<uint32_t> ready_;
};

bool ConvexShells::try_chain(Work& w, Components& components, BuildContext& at) {
  const uint32_t best = pick(components);
  if (best == kNone) return false;
  const Ball ball = others_ball(best, w.polys, components, at.fragments);
  if (ball.others && !std::isfinite(ball.radius)) return false;
  const ConvexShell* shell = shell_of(components, at.fragments, best);
  if (!shell) return false;
  Chain chain(*this, components, at, w, best, *shell, ball);
  if (!chain.plan()) return false;
  chain.lay_out();
  return true;
}

ConvexShells::Chain::Chain(ConvexShells& shells, Components& components, BuildContext& at, Work& w,
                           uint32_t best, const ConvexShell& shell, const Ball& ball)
    : shells_(shells),
      components_(components),
      f_(at.fragments),
      tree_(at.tree),
      ctx_(at),
      w_(w),
      best_(best),
      shell_(shell),
      ball_(ball),
      parent_(w.parent),
      parent_front_(w.front_side),
      depth_(w.depth) {
  for (uint32_t v = 0; v < shell.points.size(); ++v) shells_.point_local_[shell.points[v]] = v;
  if (shells_.tri_poly_.empty()) shells_.tri_poly_.assign(f_.tris.size(), kNone);
  for (uint32_t p : w.polys) {
    const uint32_t t = f_.store.polygons[p].tri;
    if (components_.of(t) != best) continue;
    assert(shells_.tri_poly_[t] == kNone && "the two parts of a cut go to different subtrees");
    here_.push_back(t), shells_.tri_poly_[t] = p;
  }
  rest_.reserve(w.polys.size() - here_.size());
  for (uint32_t p : w.polys)
    if (components_.of(f_.store.polygons[p].tri) != best) rest_.push_back(p);
  exact_budget_ = 16 * std::size_t(here_.size()) + 4096;
}

ConvexShells::Chain::~Chain() {
  for (uint32_t t : here_) shells_.tri_poly_[t] = kNone;
  for (uint32_t p : shell_.points) shells_.point_local_[p] = kNone;
}

std::vector<uint32_t> ConvexShells::Chain::present(const std::vector<uint32_t>& all) const {
  std::vector<uint32_t> out;
  for (uint32_t t : all)
    if (shells_.tri_poly_[t] != kNone) out.push_back(t);
  return out;
}

// The links of `tris`: one per plane, in the order of their smallest triangles, each with its
// triangles (ascending) in link_tris.
void ConvexShells::Chain::make_links(const std::vector<uint32_t>& tris, std::vector<Link>& links,
                                     std::vector<uint32_t>& link_tris) {
  std::vector<std::pair<uint32_t, uint32_t>> by_plane;  // (plane, triangle)
  by_plane.reserve(tris.size());
  for (uint32_t t : tris) by_plane.emplace_back(f_.tris[t].plane, t);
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
    Link& l = links[index[f_.tris[t].plane]];
    link_tris[l.first + l.count++] = t;
  }
}

// o from the inside point: it is off every plane of the chain for the hull faces (strictly behind)
// and must be for the chords too.
int ConvexShells::Chain::orientation(const Link& l, uint32_t t) const {
  const std::vector<glm::dvec3>& points = f_.points;
  const auto& pp = f_.kernel->plane_points(l.plane);
  const auto& tp = f_.tris[t].point;
  const int st = orient(points[tp[0]], points[tp[1]], points[tp[2]], shell_.inside);
  if (pp[0] == tp[0] && pp[1] == tp[1] && pp[2] == tp[2]) return st == 0 ? 0 : 1;
  return st * orient(points[pp[0]], points[pp[1]], points[pp[2]], shell_.inside);
}

// The rest is proven behind a link by its ball or, when it is a few polygons (a wall through the
// shell, say), by classifying it exactly.
bool ConvexShells::Chain::rest_behind(const Link& l) {
  if (rest_.empty() || f_.kernel->ball_on_side(l.plane, ball_.center, ball_.radius, -l.o)) return true;
  if (rest_.size() > 64 || exact_budget_ < rest_.size()) return false;
  exact_budget_ -= rest_.size();
  const Placement inward = l.o > 0 ? Placement::Back : Placement::Front;
  for (uint32_t p : rest_)
    if (f_.classify(p, l.plane, sides_) != inward) return false;
  return true;
}

// Each link's orientation and whether the rest is proven behind it; the number laid.
std::size_t ConvexShells::Chain::prove(std::vector<Link>& links, const std::vector<uint32_t>& link_tris) {
  std::size_t laid = 0;
  for (Link& l : links) {
    l.o = orientation(l, link_tris[l.first]);
    l.laid = l.o != 0 && rest_behind(l);
    laid += l.laid;
  }
  return laid;
}

bool ConvexShells::Chain::plan() {
  make_links(present(shell_.hull_tris), hull_, hull_tris_);
  make_links(present(shell_.reflex_tris), chords_, chord_tris_);
  const std::size_t hull_laid = prove(hull_, hull_tris_);
  // The chords rely on every face of K being placed above them: with a face waiting, they wait too.
  const bool chords_too = hull_laid == hull_.size();
  const std::size_t chords_laid = chords_too ? prove(chords_, chord_tris_) : 0;
  if (!chords_too)
    for (Link& l : chords_) l.laid = false;
  // A short partial chain is not worth its planning (linear in the shell): leave it to the general
  // path, which will split the rest off first.
  if (4 * (hull_laid + chords_laid) < hull_.size() + chords_.size()) return false;

  // The chords: for each, the vertices of K in front of its plane (the walk), the triangles that touch
  // them (the only ones that can be anywhere but on or behind), and among those the ones that would be
  // cut: they should get their own link first. Every chord triangle is still whole here.
  index_reflex();
  const auto nvertices = static_cast<uint32_t>(shell_.points.size());
  cand_first_.assign(nchords_ + 1, 0);
  stamp_.assign(nvertices, kNone), seen_.assign(nreflex_, kNone), sign_.assign(nvertices, 0);
  std::size_t budget = 32 * std::size_t(components_[best_].count) + 4096;  // walk steps and candidates
  for (uint32_t l = 0; l < nchords_; ++l) {
    if (chords_[l].laid && !chord_front(l, budget)) return false;
    cand_first_[l + 1] = static_cast<uint32_t>(cand_.size());
  }
  return true;
}

// Per reflex triangle its chord link and corners, and the reflex triangles at each vertex of K.
void ConvexShells::Chain::index_reflex() {
  nchords_ = static_cast<uint32_t>(chords_.size());
  nreflex_ = static_cast<uint32_t>(shell_.reflex_tris.size());
  chord_of_.assign(nreflex_, kNone);
  for (uint32_t l = 0; l < nchords_; ++l)
    for (uint32_t i = 0; i < chords_[l].count; ++i)
      chord_of_[reflex_index(chord_tris_[chords_[l].first + i])] = l;
  const auto nvertices = static_cast<uint32_t>(shell_.points.size());
  corner_.assign(3 * nreflex_, 0), at_first_.assign(nvertices + 1, 0), at_.assign(3 * nreflex_, 0);
  for (uint32_t i = 0; i < nreflex_; ++i)
    for (int k = 0; k < 3; ++k)
      ++at_first_[(corner_[3 * i + k] = shells_.point_local_[f_.tris[shell_.reflex_tris[i]].point[k]]) + 1];
  for (uint32_t v = 0; v < nvertices; ++v) at_first_[v + 1] += at_first_[v];
  std::vector<uint32_t> fill(at_first_.begin(), at_first_.end() - 1);
  for (uint32_t i = 0; i < 3 * nreflex_; ++i) at_[fill[corner_[i]]++] = i / 3;
}

// Chord link l's candidates: the touching triangles and whether each would be cut (else it is wholly
// in front). The signs are taken against the link's first triangle, whose plane is the link's and
// whose orientation is outward; each vertex's sign is computed once per link. False when the walk
// runs out of budget.
bool ConvexShells::Chain::chord_front(uint32_t l, std::size_t& budget) {
  const Link& link = chords_[l];
  const std::vector<glm::dvec3>& points = f_.points;
  const uint32_t own = reflex_index(chord_tris_[link.first]);
  const glm::dvec3 &a = points[shell_.points[corner_[3 * own]]],
                   &b = points[shell_.points[corner_[3 * own + 1]]],
                   &d = points[shell_.points[corner_[3 * own + 2]]];
  auto side = [&](uint32_t v) {
    if (stamp_[v] != l)
      stamp_[v] = l, sign_[v] = static_cast<int8_t>(orient(a, b, d, points[shell_.points[v]]));
    return sign_[v];
  };
  for (int k = 0; k < 3; ++k) stamp_[corner_[3 * own + k]] = l, sign_[corner_[3 * own + k]] = 0;
  front_.clear();
  queue_.assign(1, corner_[3 * own]);
  for (std::size_t qi = 0; qi < queue_.size(); ++qi) {
    const uint32_t v = queue_[qi];
    for (uint32_t e = shell_.adj_first[v]; e < shell_.adj_first[v + 1]; ++e) {
      const uint32_t u = shell_.adj[e];
      if (stamp_[u] == l) continue;
      if (budget-- == 0) return false;
      if (side(u) > 0) front_.push_back(u), queue_.push_back(u);
    }
  }
  for (uint32_t v : front_)
    for (uint32_t e = at_first_[v]; e < at_first_[v + 1]; ++e) {
      const uint32_t i = at_[e];
      if (seen_[i] == l || chord_of_[i] == l || shells_.tri_poly_[shell_.reflex_tris[i]] == kNone) continue;
      seen_[i] = l;
      if (budget-- == 0) return false;
      const bool spanning =
          side(corner_[3 * i]) < 0 || side(corner_[3 * i + 1]) < 0 || side(corner_[3 * i + 2]) < 0;
      cand_.push_back({i, spanning});
      if (spanning) blocks_.emplace_back(chord_of_[i], l);
    }
  return true;
}

// The next link of the chain, below the previous one on its inner side.
int32_t ConvexShells::Chain::chain_node(const Link& l) {
  const int32_t id = tree_.add_node(parent_, parent_front_, depth_, l.plane);
  parent_ = id;
  parent_front_ = l.o < 0;  // the inner side
  ++depth_;
  return id;
}

// All proven: the hull's links, then the chords', then the rest below the last link.
void ConvexShells::Chain::lay_out() {
  ++ctx_.stats.convex_shells;
  ctx_.stats.convex_shell_triangles += here_.size();
  lay_hull();
  order_chords();
  // The rest, behind every link of the chain, and whatever of the shell waits with it.
  const std::size_t others_count = rest_.size();
  for (const auto& f : fragments_) rest_.insert(rest_.end(), f.begin(), f.end());
  ctx_.stats.convex_shell_triangles -= rest_.size() - others_count;
  if (!rest_.empty())
    ctx_.todo.push_child(w_, parent_, parent_front_, std::move(rest_), depth_, 2 + uint64_t(nchords_));
}

void ConvexShells::Chain::lay_hull() {
  for (const Link& l : hull_) {
    if (!l.laid) {
      for (uint32_t k = 0; k < l.count; ++k) rest_.push_back(shells_.tri_poly_[hull_tris_[l.first + k]]);
      ctx_.stats.convex_shell_triangles -= l.count;
      continue;
    }
    const int32_t id = chain_node(l);
    for (uint32_t k = 0; k < l.count; ++k) tree_.add_to_node(id, shells_.tri_poly_[hull_tris_[l.first + k]]);
    tree_.placed += l.count;
  }
}

// Chords in dependency order (Kahn; the smallest ready link first; a cycle is broken at its smallest
// link, and exact classification then splits what it must).
void ConvexShells::Chain::order_chords() {
  fragments_.assign(nreflex_, {});
  for (uint32_t i = 0; i < nreflex_; ++i)
    if (shells_.tri_poly_[shell_.reflex_tris[i]] != kNone)
      fragments_[i].push_back(shells_.tri_poly_[shell_.reflex_tris[i]]);
  left_.assign(nchords_, 0), blocked_by_.assign(nchords_, 0), dep_first_.assign(nchords_ + 1, 0);
  for (uint32_t l = 0; l < nchords_; ++l) left_[l] = chords_[l].count;
  std::sort(blocks_.begin(), blocks_.end());
  blocks_.erase(std::unique(blocks_.begin(), blocks_.end()), blocks_.end());
  for (const auto& b : blocks_) ++blocked_by_[b.second], ++dep_first_[b.first + 1];
  for (uint32_t l = 0; l < nchords_; ++l) dep_first_[l + 1] += dep_first_[l];
  deps_.reserve(blocks_.size());
  for (const auto& b : blocks_) deps_.push_back(b.second);  // sorted by blocking link: CSR order
  done_.assign(nchords_, 0);
  for (uint32_t l = 0; l < nchords_; ++l)
    if (blocked_by_[l] == 0 && chords_[l].laid) ready_.insert(l);
  for (uint32_t l = 0; l < nchords_; ++l)
    if (!chords_[l].laid) finish_chord(l);  // waits below the chain with the rest; blocks nothing
  uint32_t next_unprocessed = 0;
  for (;;) {
    uint32_t l;
    if (!ready_.empty()) {
      l = *ready_.begin();
    } else {
      while (next_unprocessed < nchords_ && done_[next_unprocessed]) ++next_unprocessed;
      if (next_unprocessed == nchords_) break;
      l = next_unprocessed;
    }
    lay_chord(l, chain_node(chords_[l]));
  }
}

void ConvexShells::Chain::finish_chord(uint32_t l) {
  done_[l] = 1;
  ready_.erase(l);
  for (uint32_t e = dep_first_[l]; e < dep_first_[l + 1]; ++e)
    if (!done_[deps_[e]] && --blocked_by_[deps_[e]] == 0) ready_.insert(deps_[e]);
}

// Reflex triangle i has no fragment left in the chain: its link may be done without a node.
void ConvexShells::Chain::placed_out(uint32_t i) {
  const uint32_t l = chord_of_[i];
  if (--left_[l] == 0 && !done_[l]) finish_chord(l);
}

// Chord link l at node id: its own fragments on it, its candidates' fragments in front of it to a
// subtree of their own (split where they span it), the others kept for the links below.
void ConvexShells::Chain::lay_chord(uint32_t l, int32_t id) {
  const Link& link = chords_[l];
  for (uint32_t k = 0; k < link.count; ++k) {
    auto& f = fragments_[reflex_index(chord_tris_[link.first + k])];
    if (f.empty()) continue;
    for (uint32_t p : f) tree_.add_to_node(id, p);
    f.clear();
    --left_[l];
  }
  std::vector<uint32_t> outer, keep;
  const Placement outward = link.o > 0 ? Placement::Front : Placement::Back;
  for (uint32_t e = cand_first_[l]; e < cand_first_[l + 1]; ++e) {
    const uint32_t i = cand_[e].reflex;
    auto& f = fragments_[i];
    if (f.empty()) continue;
    if (!cand_[e].spanning) {  // its triangle is on or in front, so is every piece of it, and not on
      outer.insert(outer.end(), f.begin(), f.end());
      f.clear();
      placed_out(i);
      continue;
    }
    keep.clear();
    for (uint32_t p : f) {
      const Placement where = f_.classify(p, link.plane, sides_);
      if (where == Placement::Coplanar) {
        tree_.add_to_node(id, p);
      } else if (where == Placement::Spanning) {
        uint32_t fp, bp;
        f_.split(p, link.plane, sides_, &fp, &bp);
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
  tree_.placed += tree_.nodes[id].count;
  if (!done_[l]) finish_chord(l);
  if (!outer.empty()) ctx_.todo.push_child(w_, id, link.o > 0, std::move(outer), depth_, 2 + l);
}

}  // namespace lucent::bsp
