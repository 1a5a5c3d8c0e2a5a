// mesh_topology: closed flags and part counts of data/meshes (the table in data/meshes/MANIFEST.md),
// and small hand-made cases: a tetrahedron, an open square, three triangles on one edge, a flipped face.
#include <gtest/gtest.h>

#include <ostream>
#include <string>

#include "geometry_test_util.hpp"
#include "lucent/geometry.hpp"

namespace lucent::test {
namespace {

Mesh make_mesh(std::vector<glm::dvec3> positions, std::vector<std::array<uint32_t, 3>> triangles) {
  Mesh m;
  m.positions = std::move(positions);
  m.triangles = std::move(triangles);
  return m;
}

Mesh tetrahedron() {
  return make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
                   {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
}

// Every count of `actual` against `expected`, so that no field goes unchecked.
void expect_topology(const MeshTopology& actual, const MeshTopology& expected) {
  EXPECT_EQ(actual.vertices, expected.vertices);
  EXPECT_EQ(actual.components, expected.components);
  EXPECT_EQ(actual.boundary_edges, expected.boundary_edges);
  EXPECT_EQ(actual.boundary_loops, expected.boundary_loops);
  EXPECT_EQ(actual.non_manifold_edges, expected.non_manifold_edges);
  EXPECT_EQ(actual.misoriented_edges, expected.misoriented_edges);
  EXPECT_EQ(actual.non_manifold_vertices, expected.non_manifold_vertices);
  EXPECT_EQ(actual.rejected_faces, expected.rejected_faces);
  EXPECT_EQ(actual.collapsed_faces, expected.collapsed_faces);
  EXPECT_EQ(actual.closed, expected.closed);
}

MeshTopology counts(std::size_t vertices, std::size_t components, std::size_t boundary_edges,
                    std::size_t boundary_loops, bool closed) {
  MeshTopology t;
  t.vertices = vertices;
  t.components = components;
  t.boundary_edges = boundary_edges;
  t.boundary_loops = boundary_loops;
  t.closed = closed;
  return t;
}

TEST(MeshTopology, TetrahedronIsClosedAndOnePart) {
  expect_topology(mesh_topology(tetrahedron()), counts(4, 1, 0, 0, true));
}

TEST(MeshTopology, SplitVerticesAreWeldedByPosition) {
  // Every face with corners of its own (as at UV seams): still one closed part after welding.
  const Mesh tet = tetrahedron();
  Mesh split;
  for (const auto& tri : tet.triangles) {
    const uint32_t base = uint32_t(split.positions.size());
    for (uint32_t v : tri) split.positions.push_back(tet.positions[v]);
    split.triangles.push_back({base, base + 1, base + 2});
  }
  expect_topology(mesh_topology(split), counts(4, 1, 0, 0, true));
}

TEST(MeshTopology, OpenSquareHasOneBoundaryLoop) {
  expect_topology(
      mesh_topology(make_mesh({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 3}})),
      counts(4, 1, 4, 1, false));
}

TEST(MeshTopology, ThreeTrianglesOnOneEdgeAreNonManifold) {
  // Edge 0-1 carries three faces: OpenMesh accepts two of them and refuses the third, whose two other
  // edges stay boundary edges in the table but are no halfedges in OpenMesh's mesh (one loop, of 4).
  MeshTopology expected = counts(5, 1, 6, 1, false);
  expected.non_manifold_edges = 1;
  expected.rejected_faces = 1;
  expect_topology(mesh_topology(make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}},
                                          {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}})),
                  expected);
}

TEST(MeshTopology, FlippedFaceIsMisorientedAndNotClosed) {
  // OpenMesh refuses the flipped face: its three edges become one hole in the halfedge mesh.
  Mesh m = tetrahedron();
  std::swap(m.triangles[3][1], m.triangles[3][2]);
  MeshTopology expected = counts(4, 1, 0, 1, false);
  expected.misoriented_edges = 3;
  expected.rejected_faces = 1;
  expect_topology(mesh_topology(m), expected);
}

TEST(MeshTopology, TwoTetrahedraAreTwoParts) {
  Mesh m = tetrahedron();
  for (int v = 0; v < 4; ++v) m.positions.push_back(m.positions[v] + glm::dvec3(5, 0, 0));
  for (int f = 0; f < 4; ++f)
    m.triangles.push_back({m.triangles[f][0] + 4, m.triangles[f][1] + 4, m.triangles[f][2] + 4});
  expect_topology(mesh_topology(m), counts(8, 2, 0, 0, true));
}

TEST(MeshTopology, CollapsedFaceIsCountedAndSkipped) {
  Mesh m = tetrahedron();
  m.positions.push_back(m.positions[0]);  // vertex 4 welds onto vertex 0
  m.triangles.push_back({0, 4, 1});
  MeshTopology expected = counts(4, 1, 0, 0, false);
  expected.collapsed_faces = 1;
  expect_topology(mesh_topology(m), expected);
}

TEST(MeshTopology, ValidationRecordsItPerObject) {
  Scene scene = load_scene(mesh_path("pig.off"));
  ASSERT_EQ(scene.stats.topology.size(), 1u);
  EXPECT_FALSE(scene.stats.topology[0].closed);
  EXPECT_EQ(scene.stats.closed_objects(), 0u);
  scene = load_scene(mesh_path("elephant.off"));
  ASSERT_EQ(scene.stats.topology.size(), 1u);
  EXPECT_TRUE(scene.stats.topology[0].closed);
  EXPECT_EQ(scene.stats.closed_objects(), 1u);
  validate_scene(scene);  // again: recomputed, not appended
  EXPECT_EQ(scene.stats.topology.size(), 1u);
}

struct MeshRow {
  const char* file;
  bool closed;
  std::size_t parts;
};

// What CTest shows after a test's name: the file, not the object's bytes.
void PrintTo(const MeshRow& m, std::ostream* os) {
  *os << m.file;
}

// The MANIFEST counts parts by vertex index. That agrees with welded positions everywhere except the
// teapot: its 32 parts there are the 32 Bezier patches of the Utah teapot, each stored with vertices of
// its own; welded at bit-identical positions the patches join into 3 parts.
class DataMeshTopology : public ::testing::TestWithParam<MeshRow> {};

TEST_P(DataMeshTopology, MatchesTheManifest) {
  const MeshRow& row = GetParam();
  const MeshTopology t = mesh_topology(load_mesh(mesh_path(row.file)));
  EXPECT_EQ(t.closed, row.closed) << row.file << ": boundary " << t.boundary_edges << ", non-manifold "
                                  << t.non_manifold_edges << ", misoriented " << t.misoriented_edges
                                  << ", rejected " << t.rejected_faces << ", collapsed " << t.collapsed_faces;
  EXPECT_EQ(t.components, row.parts) << row.file;
}

INSTANTIATE_TEST_SUITE_P(Manifest, DataMeshTopology,
                         ::testing::Values(MeshRow{"tetra_intersected_by_triangle.off", false, 2},
                                           MeshRow{"pig.off", false, 1}, MeshRow{"teapot_npm.off", false, 3},
                                           MeshRow{"mask_cone.off", false, 2}, MeshRow{"bones.off", true, 26},
                                           MeshRow{"elephant.off", true, 1}, MeshRow{"spot.obj", true, 1}),
                         [](const auto& param_info) {
                           std::string name = param_info.param.file;
                           return name.substr(0, name.find('.'));
                         });

}  // namespace
}  // namespace lucent::test
