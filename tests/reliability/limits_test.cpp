// Inputs whose headers or parameters claim huge sizes fail with a clear InputError before anything is
// allocated for them (docs/robustness.md, limits). Each case would otherwise ask for gigabytes.
#include <cstring>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "lucent/geometry.hpp"

namespace fs = std::filesystem;
using lucent::InputError;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "lucent-limits-XXXXXX").string();
    path = mkdtemp(pattern.data());
  }
  ~TempDir() { fs::remove_all(path); }
  std::string write(const std::string& name, const std::string& bytes) const {
    std::ofstream(path / name, std::ios::binary) << bytes;
    return (path / name).string();
  }
};

std::string int32s(std::initializer_list<int32_t> values) {
  std::string s;
  for (int32_t v : values) s.append(reinterpret_cast<const char*>(&v), 4);
  return s;
}

// The message names the file and the problem.
template <class F>
void expect_input_error(F f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(Limits, BinaryOffHugeCounts) {
  TempDir dir;
  const std::string path =
      dir.write("big.off", "OFF BINARY\n" + int32s({1 << 30, 1 << 30, 0}) + std::string(64, '\0'));
  expect_input_error([&] { lucent::load_mesh(path); }, "claims 1073741824 vertices");
}

TEST(Limits, BinaryOffNegativeAndMissingCounts) {
  TempDir dir;
  expect_input_error(
      [&] {
        lucent::load_mesh(dir.write("neg.off", "OFF BINARY\n" + int32s({-1, 1, 0})));
      },
      "negative vertex count");
  expect_input_error([&] { lucent::load_mesh(dir.write("short.off", "OFF BINARY\n\1\0")); },
                     "file ends before");
  // One face claiming 2^30 corners (OpenMesh's reader would loop past the end of the file).
  std::string body = int32s({3, 1, 0}) + std::string(36, '\0') + int32s({1 << 30, 0, 1, 2, 0});
  expect_input_error([&] { lucent::load_mesh(dir.write("face.off", "OFF BINARY\n" + body)); },
                     "corners past the end");
  expect_input_error([&] { lucent::load_mesh(dir.write("c.off", "COFF BINARY\n" + body)); }, "not supported");
}

TEST(Limits, BinaryOffThatFitsStillLoads) {
  TempDir dir;
  std::string body = int32s({3, 1, 0});
  const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  body.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
  body += int32s({3, 0, 1, 2, 0});
  const lucent::Mesh m = lucent::load_mesh(dir.write("ok.off", "OFF BINARY\n" + body));
  EXPECT_EQ(m.positions.size(), 3u);
  EXPECT_EQ(m.triangles.size(), 1u);
}

// The own readers already bound counts by the file size; keep them honest.
TEST(Limits, TextHeadersClaimingHugeCounts) {
  TempDir dir;
  expect_input_error([&] { lucent::load_mesh(dir.write("big.off", "OFF\n1000000000000 1 0\n0 0 0\n")); },
                     "big.off");
  expect_input_error(
      [&] {
        lucent::load_mesh(dir.write("big.ply",
                                    "ply\nformat ascii 1.0\nelement vertex 1099511627776\n"
                                    "property float x\nproperty float y\nproperty float z\nend_header\n"));
      },
      "big.ply");
}

TEST(Limits, GeneratorSizes) {
  // 1000 shells of 4096^2 triangles would be 1.7e10 triangles.
  expect_input_error([] { lucent::generate_scene("nested-shells", R"({"shells": 1000, "segments": 4096})"); },
                     "limit");
  EXPECT_NO_THROW(lucent::generate_scene("nested-shells", R"({"shells": 2, "segments": 64})"));
}
