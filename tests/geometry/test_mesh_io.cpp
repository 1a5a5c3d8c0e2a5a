// load_mesh: every format, exact double coordinates, attributes, and a clear error for each bad input.
#include <cstring>
#include <sstream>

#include "geometry_test_util.hpp"

namespace lucent {
namespace {

using test::expect_input_error;
using test::mesh_path;
using test::TempDir;

// Triangle counts from data/meshes/MANIFEST.md.
struct SharedMesh {
  const char* file;
  std::size_t triangles;
};
const SharedMesh kSharedMeshes[] = {
    {"tetra_intersected_by_triangle.off", 5},
    {"pig.off", 891},
    {"teapot_npm.off", 992},
    {"mask_cone.off", 2332},
    {"bones.off", 4204},
    {"elephant.off", 5558},
    {"spot.obj", 5856},
    {"AlphaBlendModeTest/AlphaBlendModeTest_world.obj", 61},
};

TEST(MeshIo, SharedMeshesLoadWithManifestCounts) {
  for (const SharedMesh& s : kSharedMeshes) {
    const Mesh m = load_mesh(mesh_path(s.file));
    EXPECT_EQ(m.triangles.size(), s.triangles) << s.file;
    const Scene scene = load_scene(mesh_path(s.file));
    EXPECT_EQ(scene.stats.input_triangles, s.triangles) << s.file;
    test::check_scene_invariants(scene);
  }
}

TEST(MeshIo, SpotHasUvs) {
  const Mesh m = load_mesh(mesh_path("spot.obj"));
  EXPECT_EQ(m.uvs.size(), m.positions.size());
  EXPECT_FALSE(m.uvs.empty());
}

TEST(MeshIo, FlightHelmetLoadsWithGroups) {
  const Mesh m = load_mesh(mesh_path("FlightHelmet/FlightHelmet_world.obj"));
  EXPECT_EQ(m.triangles.size(), 94722u);
  ASSERT_EQ(m.triangle_group.size(), m.triangles.size());
  std::size_t lenses = 0;
  for (uint32_t g : m.triangle_group) {
    const std::string& name = m.group_names[g];
    const std::string suffix = "LensesMat.BLEND";
    lenses +=
        name.size() >= suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
  }
  EXPECT_EQ(lenses, 736u);
}

// 17 significant digits name one double exactly; values near 1e7 have 1e-9 resolution, far finer than float.
const double kFar[3] = {10000000.1, -10000000.300000001, 10000000.000000002};

std::string far_coordinates_text() {
  char line[128];
  std::snprintf(line, sizeof line, "%.17g %.17g %.17g", kFar[0], kFar[1], kFar[2]);
  return line;
}

void expect_far_vertex(const Mesh& m, const char* what) {
  ASSERT_FALSE(m.positions.empty()) << what;
  for (int k = 0; k < 3; ++k) {
    const double got = m.positions[0][k];
    EXPECT_EQ(std::memcmp(&got, &kFar[k], sizeof got), 0)
        << what << ": coordinate " << k << " read as " << got;
  }
}

TEST(MeshIo, AsciiFormatsKeepDoublesBitExact) {
  TempDir dir;
  const std::string v = far_coordinates_text();
  expect_far_vertex(load_mesh(dir.write("far.off", "OFF\n3 1 0\n" + v + "\n1 0 0\n0 1 0\n3 0 1 2\n")), "OFF");
  expect_far_vertex(load_mesh(dir.write("far.obj", "v " + v + "\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")), "OBJ");
  const std::string ply_header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  expect_far_vertex(load_mesh(dir.write("far.ply", ply_header + v + "\n1 0 0\n0 1 0\n3 0 1 2\n")),
                    "ASCII PLY");
}

template <typename T>
void put(std::string& out, T value, bool big_endian) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  if (big_endian) std::reverse(raw, raw + sizeof(T));
  out.append(raw, sizeof(T));
}

std::string binary_ply(bool big_endian) {
  std::string s =
      std::string("ply\nformat ") + (big_endian ? "binary_big_endian" : "binary_little_endian") +
      " 1.0\ncomment test\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n"
      "element face 1\nproperty list uchar uint vertex_indices\nend_header\n";
  const double v[3][3] = {{kFar[0], kFar[1], kFar[2]}, {1, 0, 0}, {0, 1, 0}};
  for (const auto& p : v) {
    for (double c : p) put(s, c, big_endian);
    for (uint8_t c : {uint8_t(255), uint8_t(0), uint8_t(51), uint8_t(128)}) put(s, c, big_endian);
  }
  put(s, uint8_t(3), big_endian);
  for (uint32_t i : {0u, 1u, 2u}) put(s, i, big_endian);
  return s;
}

TEST(MeshIo, BinaryPlyKeepsDoublesAndRgba) {
  TempDir dir;
  for (bool big : {false, true}) {
    const Mesh m = load_mesh(dir.write(big ? "be.ply" : "le.ply", binary_ply(big)));
    expect_far_vertex(m, big ? "big-endian PLY" : "little-endian PLY");
    ASSERT_EQ(m.colors.size(), 3u);
    EXPECT_FLOAT_EQ(m.colors[0].r, 1.0f);
    EXPECT_FLOAT_EQ(m.colors[0].b, 0.2f);
    EXPECT_FLOAT_EQ(m.colors[0].a, 128.0f / 255.0f);
  }
}

TEST(MeshIo, TruncatedBinaryPlyAtEveryLength) {
  TempDir dir;
  const std::string full = binary_ply(false);
  const std::size_t header = full.find("end_header\n") + 11;
  for (std::size_t n = header; n < full.size(); ++n)
    expect_input_error([&] { load_mesh(dir.write("cut.ply", full.substr(0, n))); }, {"cut.ply"});
}

// Every prefix of a valid file either loads or is an InputError naming the file: never a crash or
// another exception.
TEST(MeshIo, EveryTruncatedTextFileLoadsOrFailsCleanly) {
  TempDir dir;
  const std::pair<const char*, std::string> files[] = {
      {"cut.off",
       "COFF\n4 2 0\n0 0 0 1 0 0 1\n1 0 0 0 1 0 1\n1 1 0 0 0 1 1\n0 1 0 1 1 1 1\n3 0 1 2\n3 0 2 3 1 0 0\n"},
      {"cut.obj", "o a\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1\nf -1 -2 -3\n"},
      {"cut.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
       "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"},
  };
  for (const auto& [name, full] : files)
    for (std::size_t n = 0; n < full.size(); ++n) {
      const std::string path = dir.write(name, full.substr(0, n));
      try {
        load_mesh(path);
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
      }
    }
}

TEST(MeshIo, ObjCornerFormsNegativeIndicesAndPolygons) {
  TempDir dir;
  const std::string obj =
      "# a quad with UVs and normals, then a triangle by negative indices\n"
      "o first\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
      "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"
      "f 1/1/1 2/2/1 3/3/1 4/4/1\n"
      "g second\nv 0 0 1\nv 1 0 1\nv 0 1 1\n"
      "f -3/1/1 -2/2/1 -1/3/1\n";
  const Mesh m = load_mesh(dir.write("forms.obj", obj));
  ASSERT_EQ(m.triangles.size(), 3u);  // quad fan-triangulated into 2, plus 1
  EXPECT_EQ(m.uvs.size(), m.positions.size());
  EXPECT_EQ(m.normals.size(), m.positions.size());
  ASSERT_EQ(m.group_names.size(), 2u);
  EXPECT_EQ(m.group_names[0], "first");
  EXPECT_EQ(m.group_names[1], "second");
  EXPECT_EQ(m.triangle_group, (std::vector<uint32_t>{0, 0, 1}));
  EXPECT_EQ(m.positions[m.triangles[2][0]], glm::dvec3(0, 0, 1));
  EXPECT_EQ(m.uvs[m.triangles[0][2]], glm::vec2(1, 1));

  // v//vn form; a corner without UV drops the UV array rather than inventing values.
  const Mesh n = load_mesh(dir.write("vn.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n"));
  EXPECT_EQ(n.normals.size(), 3u);
  EXPECT_TRUE(n.uvs.empty());
  EXPECT_TRUE(n.triangle_group.empty());
}

TEST(MeshIo, OffVertexAndFaceColours) {
  TempDir dir;
  const Mesh v = load_mesh(dir.write("c.off",
                                     "COFF\n3 1 0\n0 0 0 255 0 0 128\n1 0 0 0 255 0 128\n"
                                     "0 1 0 0 0 255 128\n3 0 1 2\n"));
  ASSERT_EQ(v.colors.size(), 3u);
  EXPECT_FLOAT_EQ(v.colors[1].g, 1.0f);
  EXPECT_FLOAT_EQ(v.colors[1].a, 128.0f / 255.0f);

  // Per-face colours become per-vertex by unwelding: the shared edge gets two copies.
  const Mesh f = load_mesh(dir.write("f.off",
                                     "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n"
                                     "3 0 1 2 1 0 0 0.5\n3 0 2 3 0 0 1 0.5\n"));
  ASSERT_EQ(f.triangles.size(), 2u);
  EXPECT_EQ(f.positions.size(), 6u);
  ASSERT_EQ(f.colors.size(), 6u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(f.colors[f.triangles[0][k]], glm::vec4(1, 0, 0, 0.5f));
    EXPECT_EQ(f.colors[f.triangles[1][k]], glm::vec4(0, 0, 1, 0.5f));
  }
}

TEST(MeshIo, PlyFaceColoursAreUnwelded) {
  TempDir dir;
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 2\nproperty list uchar int vertex_indices\nproperty uchar red\nproperty uchar green\n"
      "property uchar blue\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 255 0 0\n3 0 2 3 0 255 0\n";
  const Mesh m = load_mesh(dir.write("fc.ply", ply));
  EXPECT_EQ(m.positions.size(), 6u);
  EXPECT_EQ(m.colors[m.triangles[1][0]], glm::vec4(0, 1, 0, 1));
}

TEST(MeshIo, StlThroughOpenMesh) {
  TempDir dir;
  const std::string stl =
      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n"
      "facet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid "
      "t\n";
  const Mesh m = load_mesh(dir.write("t.stl", stl));
  EXPECT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.positions.size(), 4u);  // OpenMesh welds STL corners
}

TEST(MeshIo, MalformedInputsNameFileAndProblem) {
  TempDir dir;
  struct Case {
    const char* file;
    const char* content;
    const char* problem;
  };
  const Case cases[] = {
      {"truncated.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n", "truncated"},
      {"truncated_face.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n", "face 0"},
      {"range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", "out of range"},
      {"nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n", "non-finite"},
      {"word.off", "OFF\n3 1 0\n0 0 0\nx 0 0\n0 1 0\n3 0 1 2\n", "not a number"},
      {"huge.off", "OFF\n100000000000 1 0\n0 0 0\n", "more than the file can hold"},
      {"header.off", "PLY\n", "OFF header"},
      {"empty.off", "", "empty"},
      {"range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "out of range"},
      {"zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "out of range"},
      {"nan.obj", "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n", "non-finite"},
      {"short.obj", "v 0 0\n", "coordinates"},
      {"range.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
       "out of range"},
      {"noend.ply", "ply\nformat ascii 1.0\nelement vertex 3\n", "end_header"},
      {"mesh.xyz", "whatever", "unknown mesh format"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.file);
    expect_input_error([&] { load_mesh(dir.write(c.file, c.content)); }, {c.file, c.problem});
  }
  expect_input_error([&] { load_mesh(dir.path("missing.off")); }, {"missing.off", "cannot open"});
}

TEST(MeshIo, ErrorsGiveTheLine) {
  TempDir dir;
  expect_input_error([&] { load_mesh(dir.write("l.obj", "v 0 0 0\nv 1 0 0\n\nv 0 1 0\nf 1 2 9\n")); },
                     {"l.obj: line 5: face 0"});
}

}  // namespace
}  // namespace lucent
