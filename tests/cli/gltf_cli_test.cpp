// glTF through the `lucent` executable: export of a .lbsp to .glb read back, --strict, bad input.
#include <cstdlib>
#include <fstream>
#include <map>

#include <gtest/gtest.h>

#include "cli_fixture.hpp"
#include "lucent/geometry.hpp"
#include "lucent/runtime.hpp"
#include "support/data.hpp"

namespace lucent {
namespace {

namespace fs = std::filesystem;

class GltfCli : public test::LucentExeTest {
 protected:
  struct Run {
    int code = -1;
    std::string err;
  };
  Run lucent(const std::string& args) {
    const std::string cmd =
        "cd " + test::quote(dir_.string()) + " && " + test::quote(exe_) + " " + args + " >out.txt 2>err.txt";
    const int status = std::system(cmd.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, test::read_bytes(dir_ / "err.txt")};
  }
};

TEST_F(GltfCli, ExportReadsBackWithTheSameTrianglesAndMaterials) {
  const std::string glb = test::mesh_path("AlphaBlendModeTest/AlphaBlendModeTest.glb");
  ASSERT_EQ(lucent("build " + test::quote(glb) + " -o a.lbsp").code, 0);
  const Run r = lucent("export a.lbsp -o split.glb");
  ASSERT_EQ(r.code, 0) << r.err;
  const BspModel model = read_lbsp((dir_ / "a.lbsp").string());
  const Scene back = load_scene((dir_ / "split.glb").string());
  EXPECT_TRUE(back.warnings.empty()) << back.warnings.front();  // tinygltf's loader had nothing to say
  EXPECT_EQ(back.triangle_count(), model.triangle_count());
  EXPECT_EQ(back.translucent_triangle_count(), model.translucent_triangles);
  // Objects by name: node = object, mesh "fragments" or "opaque", material = object.
  std::map<std::string, const Object*> by_name;
  for (const Object& o : back.objects) by_name[o.name] = &o;
  std::size_t checked = 0;
  for (uint32_t oi = 0; oi < model.objects.size(); ++oi) {
    const BspObject& bo = model.objects[oi];
    const std::string name = bo.name + "/" + (bo.translucent ? "fragments" : "opaque") + "/" + bo.name;
    std::vector<std::array<glm::dvec3, 3>> expected;
    for (std::size_t t = 0; t < model.triangle_count(); ++t) {
      if (model.triangle_object[t] != oi) continue;
      std::array<glm::dvec3, 3> tri;
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = model.indices[3 * t + std::size_t(k)];
        for (int c = 0; c < 3; ++c)
          tri[std::size_t(k)][c] = double(model.positions[3 * v + std::size_t(c)]) + model.origin[c];
      }
      expected.push_back(tri);
    }
    if (expected.empty()) continue;
    ASSERT_TRUE(by_name.count(name)) << name;
    const Object& o = *by_name[name];
    EXPECT_EQ(o.translucent, bo.translucent) << name;
    for (int k = 0; k < 4; ++k)
      EXPECT_FLOAT_EQ(o.material.base_rgba[k], bo.translucent || k < 3 ? bo.base_rgba[k] : 1.0f) << name;
    EXPECT_EQ(o.material.texture.empty(), bo.texture.empty()) << name;
    ASSERT_EQ(o.mesh.triangles.size(), expected.size()) << name;
    for (std::size_t t = 0; t < expected.size(); ++t)
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(o.mesh.positions[o.mesh.triangles[t][std::size_t(k)]], expected[t][std::size_t(k)]);
    ++checked;
  }
  EXPECT_EQ(checked, back.objects.size());
  EXPECT_GT(checked, 3u);
}

TEST_F(GltfCli, MissingImagesWarnUnlessStrict) {
  const std::string helmet = test::quote(test::mesh_path("FlightHelmet/FlightHelmet.gltf"));
  Run r = lucent("check " + helmet + " --strict");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("FlightHelmet_baseColor.png"), std::string::npos) << r.err;
  r = lucent("build " + helmet + " --strict -o h.lbsp");
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(fs::exists(dir_ / "h.lbsp"));
  r = lucent("render " + helmet + " -o h.png --size 32x32 --method unsorted");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'FlightHelmet_baseColor.png': cannot be read"), std::string::npos) << r.err;
}

TEST_F(GltfCli, BadGltfExitsTwoWithoutOutput) {
  std::ifstream in(test::mesh_path("AlphaBlendModeTest/AlphaBlendModeTest.glb"), std::ios::binary);
  std::string glb((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir_ / "cut.glb", std::ios::binary) << glb.substr(0, glb.size() / 3);
  const Run r = lucent("build cut.glb -o cut.lbsp");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("cut.glb"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "cut.lbsp"));
}

}  // namespace
}  // namespace lucent
