// The exact builder, phases 3 and 4: unique vertices along lines, T-junction repair, triangulation and
// the output model (see bsp_build.cpp for the overview).
#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <numeric>
#include <unordered_map>
#include <utility>
#include <vector>

#include "bsp_builder.hpp"
#include "model_assembly.hpp"

namespace lucent::bsp {

// ---------------------------------------------------------------------------------------------------
// 3. Unique vertices along lines, T-junction repair

// Which geometric line an edge lies on: an input edge (its welded end points) or the intersection of
// the triangle's plane with a cutting plane.
uint64_t Output::line_key(uint32_t tri, uint32_t label) const {
  const InputTriangle& t = f_.tris[tri];
  if (label & kInputEdge) {
    uint32_t k = label & 3u;
    uint32_t p = t.point[k], q = t.point[(k + 1) % 3];
    return (uint64_t(std::min(p, q)) << 32) | std::max(p, q);
  }
  // Plane lines: tag the high bit so they never collide with point pairs (ids < 2^31).
  return (uint64_t(0x80000000u | t.plane) << 32) | label;
}

void Output::repair_tjunctions() {
  collect_lines();
  const bool merged = merge_equal_vertices();
  if (merged) {
    const auto lines = static_cast<uint32_t>(line_size_.size());
    for (uint32_t l = 0; l < lines; ++l) {
      uint32_t* vs = line_vertex_.data() + line_first_[l];
      for (uint32_t i = 0; i < line_size_[l]; ++i) vs[i] = merged_into_[vs[i]];
      line_size_[l] =
          static_cast<uint32_t>(std::unique(vs, vs + line_size_[l]) - vs);  // merged ones are adjacent
    }
  }
  rewrite_polygons();
  // The final polygons hold what the model needs: the lines go before the model's arrays come.
  detail::free_vector(edge_line_);
  detail::free_vector(line_first_);
  detail::free_vector(line_vertex_);
  detail::free_vector(line_size_);
}

// Every edge of every node polygon (node_polys is in node order): its line, and per line every vertex
// that ends an edge on it (CSR).
void Output::collect_lines() {
  const PolygonStore& store = f_.store;
  FlatMap<uint64_t, U64Hash> line_ids(tree_.node_polys.size() * 2);
  edge_line_.clear();
  line_first_.assign(1, 0);
  edge_line_.reserve(3 * tree_.node_polys.size());
  for (uint32_t p : tree_.node_polys) {
    const auto& P = store.polygons[p];
    for (uint32_t i = 0; i < P.count; ++i) {
      const auto next = static_cast<uint32_t>(line_first_.size() - 1);
      const uint32_t l = line_ids.insert(line_key(P.tri, store.label[P.first + i]), next);
      if (l == next) line_first_.push_back(0);
      line_first_[l + 1] += 2;
      edge_line_.push_back(l);
    }
  }
  const auto lines = static_cast<uint32_t>(line_first_.size() - 1);
  for (uint32_t l = 0; l < lines; ++l) line_first_[l + 1] += line_first_[l];
  line_vertex_.assign(line_first_[lines], 0);
  std::vector<uint32_t> fill(line_first_.begin(), line_first_.end() - 1);
  std::size_t e = 0;
  for (uint32_t p : tree_.node_polys) {
    const auto& P = store.polygons[p];
    for (uint32_t i = 0; i < P.count; ++i, ++e) {
      line_vertex_[fill[edge_line_[e]]++] = store.vertex[P.first + i];
      line_vertex_[fill[edge_line_[e]]++] = store.vertex[P.first + (i + 1) % P.count];
    }
  }
}

// Sort each line's vertices exactly along its dominant axis; equal points (different definitions of
// one point) are merged with a union-find whose root is the smallest id, so the result is independent
// of processing order. A line with two vertices (an edge nobody split) has nothing to sort, and its
// two end points differ: a split makes a vertex only strictly inside an edge. Returns whether any
// vertices were merged (merged_into_ holds the result either way).
bool Output::merge_equal_vertices() {
  Kernel& kernel = *f_.kernel;
  detail::BigVector<uint32_t> parent(f_.defs.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  const auto lines = static_cast<uint32_t>(line_first_.size() - 1);
  line_size_.assign(lines, 0);
  bool merged = false;
  for (uint32_t l = 0; l < lines; ++l) {
    uint32_t* vs = line_vertex_.data() + line_first_[l];
    uint32_t* end = line_vertex_.data() + line_first_[l + 1];
    std::sort(vs, end);
    end = std::unique(vs, end);
    line_size_[l] = static_cast<uint32_t>(end - vs);
    if (line_size_[l] <= 2) continue;
    // Dominant axis from the two approximate extremes; it is exactly non-zero for any real edge.
    glm::dvec3 a = f_.position_of(vs[0]), d(0.0);
    for (const uint32_t* v = vs; v != end; ++v) {
      glm::dvec3 e = f_.position_of(*v) - a;
      if (glm::length(e) > glm::length(d)) d = e;
    }
    glm::dvec3 ad = glm::abs(d);
    int axis = ad.x >= ad.y ? (ad.x >= ad.z ? 0 : 2) : (ad.y >= ad.z ? 1 : 2);
    std::stable_sort(vs, end, [&](uint32_t u, uint32_t v) {
      return kernel.compare_coordinate(axis, f_.defs[u], f_.defs[v]) < 0;
    });
    for (const uint32_t* v = vs + 1; v != end; ++v) {
      if (kernel.compare_coordinate(axis, f_.defs[v[-1]], f_.defs[*v]) == 0) {
        uint32_t a0 = find(v[-1]), a1 = find(*v);
        if (a0 != a1) parent[std::max(a0, a1)] = std::min(a0, a1), merged = true;
      }
    }
  }
  merged_into_.resize(parent.size());
  for (uint32_t v = 0; v < parent.size(); ++v) merged_into_[v] = find(v);
  return merged;
}

// Rewrite every polygon: canonical vertices, and on each edge the line's vertices strictly between
// its end points, in order; then drop zero-length edges left by merged vertices.
void Output::rewrite_polygons() {
  const PolygonStore& store = f_.store;
  const auto& nodes = tree_.nodes;
  final_node_first_.assign(nodes.size() + 1, 0);
  final_tri_.clear();
  final_first_.assign(1, 0);
  final_vertex_.clear();
  final_line_.clear();
  std::size_t e = 0;
  std::vector<uint32_t> out_v, out_l;
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    for (uint32_t k = 0; k < nodes[n].count; ++k) {
      const auto& P = store.polygons[tree_.node_polys[nodes[n].first + k]];
      out_v.clear();
      out_l.clear();
      for (uint32_t i = 0; i < P.count; ++i, ++e) {
        const uint32_t u = merged_into_[store.vertex[P.first + i]];
        const uint32_t v = merged_into_[store.vertex[P.first + (i + 1) % P.count]];
        const uint32_t l = edge_line_[e];
        out_v.push_back(u);
        out_l.push_back(l);
        if (line_size_[l] <= 2) continue;
        const uint32_t* vs = line_vertex_.data() + line_first_[l];
        const auto iu = std::find(vs, vs + line_size_[l], u) - vs,
                   iv = std::find(vs, vs + line_size_[l], v) - vs;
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

namespace {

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

}  // namespace

// An output vertex is a geometric vertex plus where its attributes come from: a corner's own attribute
// vertex, an input edge's two attribute vertices (shared with the neighbour across the edge when it has
// the same ones), or the triangle's interior.
struct Output::Vertices {
  struct Key {
    uint32_t geom, kind, object, a,
        b;  // kind 0: corner (a = attribute vertex), 1: edge (a, b), 2: interior (a = tri)
    Key128 packed() const {
      return {uint64_t(kind) << 62 | uint64_t(object) << 32 | geom, uint64_t(a) << 32 | b};
    }
  };
  detail::ModelAssembler& assembler;
  std::vector<std::vector<detail::VertexAttributes>> attrs;  // per input object, defaults filled in
  FlatMap<Key128, Key128Hash> ids;
  std::vector<VertexDef> defs;  // per output vertex: its definition and geometric vertex
  std::vector<uint32_t> geom;
};

uint32_t Output::output_vertex(Vertices& out, uint32_t tri, uint32_t g) {
  const InputTriangle& t = f_.tris[tri];
  const VertexDef& d = f_.defs[g];
  const uint32_t obj = t.object;
  Vertices::Key key{g, 2, obj, tri, 0};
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
  const uint32_t known = out.ids.find(key.packed());
  if (known != kNone) return known;

  glm::dvec3 pos = f_.position_of(g);
  detail::VertexAttributes va;
  const auto& A = out.attrs[obj];
  if (corner >= 0) {
    va = A[t.attr[corner]];
  } else if (edge >= 0) {
    const glm::dvec3 &p = mesh.positions[key.a], &q = mesh.positions[key.b];
    glm::dvec3 e = q - p;
    double s = glm::dot(pos - p, e) / glm::dot(e, e);
    s = std::min(1.0, std::max(0.0, s));
    const auto &ap = A[key.a], &aq = A[key.b];
    float fs = static_cast<float>(s);
    // Not renormalised: the rasteriser interpolates the parent's normals linearly, so the split
    // vertex must carry exactly that linear value for lit shading to match.
    va.normal = glm::mix(ap.normal, aq.normal, fs);
    va.color = glm::mix(ap.color, aq.color, fs);
    va.uv = glm::mix(ap.uv, aq.uv, fs);
  } else {
    va = detail::interpolate_attributes(pos, mesh.positions[t.attr[0]], mesh.positions[t.attr[1]],
                                        mesh.positions[t.attr[2]], A[t.attr[0]], A[t.attr[1]], A[t.attr[2]]);
  }
  uint32_t id = out.assembler.add_vertex(pos, va);
  out.ids.insert(key.packed(), id);
  out.defs.push_back(d);
  out.geom.push_back(g);
  return id;
}

void Output::emit_model(BuildResult& result, bool exact_vertices, const Progress& progress) {
  BspModel& model = result.model;
  detail::ModelAssembler assembler(scene_, model);
  // Upper bounds: every output vertex is some polygon's corner, and k corners make k - 2 triangles.
  assembler.reserve(final_vertex_.size(), final_vertex_.size() - 2 * final_tri_.size());
  // The vertex index starts at a quarter of the corners and grows: corners share vertices (a closed
  // mesh has about one vertex per two triangles), and a table for every corner would be the largest
  // array of the build's peak.
  Vertices out{assembler,
               std::vector<std::vector<detail::VertexAttributes>>(scene_.objects.size()),
               FlatMap<Key128, Key128Hash>(final_vertex_.size() / 4),
               {},
               {}};
  for (std::size_t oi = 0; oi < scene_.objects.size(); ++oi)
    if (scene_.objects[oi].translucent) out.attrs[oi] = detail::object_attributes(scene_.objects[oi].mesh);
  if (scene_.objects.size() >= (std::size_t(1) << 30)) throw BuildError(scene_.source + ": too many objects");
  detail::reserve_huge(out.defs, final_vertex_.size());
  detail::reserve_huge(out.geom, final_vertex_.size());

  uint64_t next_line = uint64_t(1) << 40;  // diagonal labels, distinct from all line ids
  std::vector<std::array<uint32_t, 3>> tris;
  std::vector<uint32_t> poly_vertex;
  std::vector<uint64_t> poly_line;
  auto plane = [&](const BuildNode& bn, glm::dvec3(&defining)[3]) {
    const auto& pp = f_.kernel->plane_points(bn.plane);
    for (int k = 0; k < 3; ++k) defining[k] = f_.points[pp[k]];
    return f_.kernel->plane_equation(bn.plane);
  };
  auto emit = [&](int32_t id) {
    for (uint32_t k = final_node_first_[id]; k < final_node_first_[id + 1]; ++k) {
      const uint32_t tri = final_tri_[k];
      poly_vertex.assign(final_vertex_.begin() + final_first_[k],
                         final_vertex_.begin() + final_first_[k + 1]);
      poly_line.assign(final_line_.begin() + final_first_[k], final_line_.begin() + final_first_[k + 1]);
      tris.clear();
      next_line += poly_vertex.size();
      triangulate(poly_vertex, poly_line, next_line - poly_vertex.size(), tris);
      ++stats_.polygons;
      const InputTriangle& t = f_.tris[tri];
      for (const auto& tr : tris) {
        uint32_t a = output_vertex(out, tri, tr[0]), b = output_vertex(out, tri, tr[1]),
                 c = output_vertex(out, tri, tr[2]);
        assembler.add_triangle(a, b, c, t.object, t.source);
      }
    }
  };
  detail::lay_out_nodes(scene_, tree_.nodes, tree_.root, model, plane, emit,
                        [&progress](const char* phase, double fr) {
                          if (progress) progress(phase, fr);
                        });
  const std::vector<glm::dvec3> opaque_points = assembler.finish_with_opaque_objects(scene_);
  stats_.fragments = model.translucent_triangles;
  if (exact_vertices) {
    // Opaque vertices are not in the tree; their exact positions are their stored ones.
    result.exact_vertices = f_.kernel->exact_points(out.defs, opaque_points, vertex_planes(out.geom));
  }
}

// Planes known to contain each geometric vertex, by construction: the planes of the triangles at an
// input point, the cutting plane and every plane through both end points of a cut edge, the three
// planes of a three-plane vertex, and the union over vertices merged into one.
std::vector<std::vector<uint32_t>> Output::vertex_planes(const std::vector<uint32_t>& geom) const {
  std::vector<std::vector<uint32_t>> at_point(f_.points.size());
  for (const InputTriangle& t : f_.tris)
    for (uint32_t p : t.point) at_point[p].push_back(t.plane);
  for (auto& l : at_point) {
    std::sort(l.begin(), l.end());
    l.erase(std::unique(l.begin(), l.end()), l.end());
  }
  std::vector<std::vector<uint32_t>> own(f_.defs.size());
  auto planes_of = [&](uint32_t g) -> std::vector<uint32_t>& {
    auto& l = own[g];
    if (!l.empty()) return l;
    const VertexDef& d = f_.defs[g];
    switch (d.kind) {
      case VertexKind::Input:
        l = at_point[d.a];
        break;
      case VertexKind::EdgePlane:
        std::set_intersection(at_point[d.a].begin(), at_point[d.a].end(), at_point[d.b].begin(),
                              at_point[d.b].end(), std::back_inserter(l));
        l.push_back(d.c);
        break;
      case VertexKind::ThreePlane:
        l = {d.a, d.b, d.c};
        break;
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

}  // namespace lucent::bsp
