// mesh_topology: how a triangle mesh is connected, for validation (see MeshTopology in
// lucent/geometry.hpp).
//
// Vertices are welded by bit-identical position first: meshes carry split vertices at UV seams and
// per-face colours, which would otherwise make every seam a boundary. Two tools then look at the welded
// triangles:
//   - an undirected edge table counts the faces on each edge and the direction each face runs along it
//     (boundary, non-manifold and misoriented edges; OpenMesh cannot represent an edge with three faces);
//   - OpenMesh's halfedge mesh (TriMesh) is built face by face. add_face() refuses a face that would make
//     an edge or a vertex non-manifold or run an edge in the direction a neighbour already uses; those
//     refusals are counted, and on the accepted faces OpenMesh gives the boundary loops (holes) and the
//     vertices whose faces do not form one fan.
// Connected components are counted over the welded vertices (triangles that share a corner belong to
// one component), with every face, also the ones OpenMesh refused.
// OpenMesh stays in this file and mesh_io.cpp.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // inside OpenMesh's headers, as in mesh_io.cpp
#endif

#include <cstring>
#include <numeric>
#include <unordered_map>
#include <vector>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include "lucent/geometry.hpp"

namespace lucent {
namespace {

using OpenMeshTriMesh = OpenMesh::TriMesh_ArrayKernelT<>;

struct PositionBits {
  uint64_t x, y, z;
  bool operator==(const PositionBits& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct PositionHash {
  std::size_t operator()(const PositionBits& p) const {
    uint64_t h = p.x * 0x9e3779b97f4a7c15ull;
    h ^= (p.y + 0x7f4a7c159e3779b9ull + (h << 6) + (h >> 2));
    h ^= (p.z + 0x94d049bb133111ebull + (h << 6) + (h >> 2));
    return std::size_t(h);
  }
};

PositionBits bits_of(const glm::dvec3& p) {
  PositionBits b{};
  std::memcpy(&b.x, &p.x, 8);
  std::memcpy(&b.y, &p.y, 8);
  std::memcpy(&b.z, &p.z, 8);
  return b;
}

// Welded vertex index per input vertex.
std::vector<uint32_t> weld_by_position(const std::vector<glm::dvec3>& positions, std::size_t& welded) {
  std::unordered_map<PositionBits, uint32_t, PositionHash> index;
  index.reserve(positions.size());
  std::vector<uint32_t> map(positions.size());
  for (std::size_t v = 0; v < positions.size(); ++v)
    map[v] = index.emplace(bits_of(positions[v]), uint32_t(index.size())).first->second;
  welded = index.size();
  return map;
}

uint32_t find_root(std::vector<uint32_t>& parent, uint32_t v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

// OpenMesh reports each refused face on omerr(); the refusals are counted here instead.
class QuietOpenMesh {
 public:
  QuietOpenMesh() : was_enabled_(omerr().is_enabled()) { omerr().disable(); }
  ~QuietOpenMesh() {
    if (was_enabled_) omerr().enable();
  }
  QuietOpenMesh(const QuietOpenMesh&) = delete;
  QuietOpenMesh& operator=(const QuietOpenMesh&) = delete;

 private:
  bool was_enabled_;
};

}  // namespace

MeshTopology mesh_topology(const Mesh& mesh) {
  MeshTopology t;
  const std::vector<uint32_t> weld = weld_by_position(mesh.positions, t.vertices);

  std::vector<std::array<uint32_t, 3>> faces;
  faces.reserve(mesh.triangles.size());
  for (const auto& tri : mesh.triangles) {
    const std::array<uint32_t, 3> f{weld[tri[0]], weld[tri[1]], weld[tri[2]]};
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2])
      ++t.collapsed_faces;  // two corners at one position: no edges of its own
    else
      faces.push_back(f);
  }

  // Edge table: key (min, max) -> faces on it, and the sum of +1 (min -> max) / -1 per face.
  struct EdgeUse {
    uint32_t faces = 0;
    int32_t direction = 0;
  };
  std::unordered_map<uint64_t, EdgeUse> edges;
  edges.reserve(faces.size() * 2);
  std::vector<uint32_t> parent(t.vertices);
  std::iota(parent.begin(), parent.end(), 0u);
  std::vector<bool> used(t.vertices, false);
  for (const auto& f : faces) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = f[k], b = f[(k + 1) % 3];
      EdgeUse& e = edges[a < b ? (uint64_t(a) << 32 | b) : (uint64_t(b) << 32 | a)];
      ++e.faces;
      e.direction += a < b ? 1 : -1;
      used[a] = true;
      const uint32_t ra = find_root(parent, a), rb = find_root(parent, b);
      if (ra != rb) parent[ra] = rb;
    }
  }
  for (const auto& [key, e] : edges) {
    (void)key;
    if (e.faces == 1) ++t.boundary_edges;
    if (e.faces > 2) ++t.non_manifold_edges;
    if (e.faces == 2 && e.direction != 0) ++t.misoriented_edges;
  }
  for (uint32_t v = 0; v < t.vertices; ++v)
    if (used[v] && find_root(parent, v) == v) ++t.components;

  // The halfedge mesh.
  OpenMeshTriMesh om;
  std::vector<OpenMeshTriMesh::VertexHandle> handles(t.vertices);
  for (auto& h : handles) h = om.add_vertex(OpenMeshTriMesh::Point(0, 0, 0));  // topology only
  {
    QuietOpenMesh quiet;
    for (const auto& f : faces)
      if (!om.add_face(handles[f[0]], handles[f[1]], handles[f[2]]).is_valid()) ++t.rejected_faces;
  }
  for (const auto vh : om.vertices())
    if (!om.is_isolated(vh) && !om.is_manifold(vh)) ++t.non_manifold_vertices;
  std::vector<bool> visited(om.n_halfedges(), false);
  for (const auto heh : om.halfedges()) {
    if (!om.is_boundary(heh) || visited[heh.idx()]) continue;
    ++t.boundary_loops;
    for (auto h = heh; !visited[h.idx()]; h = om.next_halfedge_handle(h)) visited[h.idx()] = true;
  }

  t.closed = !faces.empty() && t.collapsed_faces == 0 && t.boundary_edges == 0 && t.non_manifold_edges == 0 &&
             t.misoriented_edges == 0 && t.rejected_faces == 0 && t.non_manifold_vertices == 0;
  return t;
}

}  // namespace lucent
