// Runs every file of tests/corpus/<target>/ (seeds and regressions/) through the same run_* function
// the fuzz target uses (fuzz/fuzz_targets.hpp), in the normal build: a crash the fuzzer found stays
// fixed even where nobody runs the fuzzer.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>

#include "../../fuzz/fuzz_targets.hpp"

namespace fs = std::filesystem;

namespace {

using RunFunction = void (*)(const uint8_t*, std::size_t);

std::vector<fs::path> corpus_files(const std::string& target) {
  std::vector<fs::path> files;
  const fs::path dir = fs::path(LUCENT_SOURCE_DIR) / "tests" / "corpus" / target;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    if (entry.is_regular_file() && entry.path().filename().string()[0] != '.') files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

void run_corpus(const std::string& target, RunFunction run, std::size_t min_files) {
  const std::vector<fs::path> files = corpus_files(target);
  EXPECT_GE(files.size(), min_files) << "seed corpus of " << target << " is missing";
  for (const fs::path& file : files) {
    std::ifstream in(file, std::ios::binary);
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    try {
      run(bytes.data(), bytes.size());
    } catch (const std::exception& e) {
      ADD_FAILURE() << file << ": " << e.what();
    }
  }
}

}  // namespace

TEST(CorpusRegression, Lbsp) {
  run_corpus("lbsp", lucent::fuzz::run_lbsp, 0);
}
TEST(CorpusRegression, SceneJson) {
  run_corpus("scene_json", lucent::fuzz::run_scene_json, 4);
}
TEST(CorpusRegression, Mesh) {
  run_corpus("mesh", lucent::fuzz::run_mesh, 4);
}
TEST(CorpusRegression, Gltf) {
  run_corpus("gltf", lucent::fuzz::run_gltf, 3);
}
TEST(CorpusRegression, Build) {
  run_corpus("build", lucent::fuzz::run_build, 4);
}

// The lbsp seeds are written by the current builder (fuzz/make_lbsp_seeds.cpp); here the same scenes
// go through the fuzz path in memory, so the traversal checks run on accepted files too.
TEST(CorpusRegression, BuiltModelsThroughLbspPath) {
  for (const char* generator : {"pinwheel", "crossing", "stack", "nested-shells"}) {
    const lucent::BuildResult r = lucent::build_bsp(lucent::generate_scene(generator));
    const std::vector<uint8_t> bytes = lucent::encode_lbsp(r.model);
    EXPECT_NO_THROW(lucent::decode_lbsp(bytes.data(), bytes.size(), generator));
    EXPECT_NO_THROW(lucent::fuzz::run_lbsp(bytes.data(), bytes.size())) << generator;
  }
}
