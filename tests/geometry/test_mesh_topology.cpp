// mesh_topology: closed flags and part counts of data/meshes (the table in data/meshes/MANIFEST.md),
// and small hand-made cases: a tetrahedron, an open square, three triangles on one edge, a flipped face.
#include <gtest/gtest.h>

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

TEST(MeshTopology, TetrahedronIsClosedAndOnePart) {
  const MeshTopology t = mesh_topology(tetrahedron());
  EXPECT_TRUE(t.closed);
  EXPECT_EQ(t.components, 1u);
  EXPECT_EQ(t.vertices, 4u);
  EXPECT_EQ(t.boundary_edges, 0u);
  EXPECT_EQ(t.boundary_loops, 0u);
  EXPECT_EQ(t.non_manifold_edges, 0u);
  EXPECT_EQ(t.misoriented_edges, 0u);
  EXPECT_EQ(t.rejected_faces, 0u);
  EXPECT_EQ(t.non_manifold_vertices, 0u);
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
  const MeshTopology t = mesh_topology(split);
  EXPECT_TRUE(t.closed);
  EXPECT_EQ(t.components, 1u);
  EXPECT_EQ(t.vertices, 4u);
}

TEST(MeshTopology, OpenSquareHasOneBoundaryLoop) {
  const MeshTopology t =
      mesh_topology(make_mesh({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 3}}));
  EXPECT_FALSE(t.closed);
  EXPECT_EQ(t.components, 1u);
  EXPECT_EQ(t.boundary_edges, 4u);
  EXPECT_EQ(t.boundary_loops, 1u);
  EXPECT_EQ(t.non_manifold_edges, 0u);
  EXPECT_EQ(t.rejected_faces, 0u);
}

TEST(MeshTopology, ThreeTrianglesOnOneEdgeAreNonManifold) {
  // Edge 0-1 carries three faces: OpenMesh accepts two of them and refuses the third.
  const MeshTopology t = mesh_topology(
      make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}}, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}));
  EXPECT_FALSE(t.closed);
  EXPECT_EQ(t.components, 1u);
  EXPECT_EQ(t.non_manifold_edges, 1u);
  EXPECT_EQ(t.rejected_faces, 1u);
  EXPECT_EQ(t.boundary_edges, 6u);  // the two other edges of each triangle
}

TEST(MeshTopology, FlippedFaceIsMisorientedAndNotClosed) {
  Mesh m = tetrahedron();
  std::swap(m.triangles[3][1], m.triangles[3][2]);
  const MeshTopology t = mesh_topology(m);
  EXPECT_FALSE(t.closed);
  EXPECT_EQ(t.misoriented_edges, 3u);
  EXPECT_EQ(t.boundary_edges, 0u);
  EXPECT_EQ(t.rejected_faces, 1u);
  EXPECT_EQ(t.components, 1u);
}

TEST(MeshTopology, TwoTetrahedraAreTwoParts) {
  Mesh m = tetrahedron();
  for (int v = 0; v < 4; ++v) m.positions.push_back(m.positions[v] + glm::dvec3(5, 0, 0));
  for (int f = 0; f < 4; ++f)
    m.triangles.push_back({m.triangles[f][0] + 4, m.triangles[f][1] + 4, m.triangles[f][2] + 4});
  const MeshTopology t = mesh_topology(m);
  EXPECT_TRUE(t.closed);
  EXPECT_EQ(t.components, 2u);
}

TEST(MeshTopology, CollapsedFaceIsCountedAndSkipped) {
  Mesh m = tetrahedron();
  m.positions.push_back(m.positions[0]);  // vertex 4 welds onto vertex 0
  m.triangles.push_back({0, 4, 1});
  const MeshTopology t = mesh_topology(m);
  EXPECT_EQ(t.collapsed_faces, 1u);
  EXPECT_FALSE(t.closed);
  EXPECT_EQ(t.boundary_edges, 0u);
}

struct MeshRow {
  const char* file;
  bool closed;
  std::size_t parts;
};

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
