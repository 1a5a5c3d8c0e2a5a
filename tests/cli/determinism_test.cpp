// Determinism (issue 5): the same input and options give a byte-identical .lbsp in separate processes
// and under different thread settings, and `lucent order` prints the same orders. The builder is
// single-threaded today (nothing in sorting/ or geometry/ starts a thread; TBB is linked but unused), so
// the thread variables below must change nothing; they are set so that this test notices the day a
// parallel step (OpenMP or TBB, which has no environment variable, so the CPU affinity is narrowed too)
// starts depending on them.
#include <gtest/gtest.h>

#include "cli_fixture.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <sys/wait.h>

namespace fs = std::filesystem;

namespace {

using lucent::test::quote;
using lucent::test::read_bytes;

class Determinism : public lucent::test::LucentExeTest {
 protected:
  // Runs `env lucent args...` in the temp folder; returns stdout, or fails the test.
  std::string lucent(const std::string& env, const std::vector<std::string>& args) {
    std::string cmd = "cd " + quote(dir_.string()) + " && " + env + " " + quote(exe_);
    for (const auto& a : args) cmd += " " + quote(a);
    cmd += " >" + quote((dir_ / ".stdout").string()) + " 2>/dev/null";
    const int status = std::system(cmd.c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
    const std::string out = read_bytes(dir_ / ".stdout");
    fs::remove(dir_ / ".stdout");
    return out;
  }

};

const char* const kEnvs[] = {
    "OMP_NUM_THREADS=1",
    "OMP_NUM_THREADS=2",
    "OMP_NUM_THREADS=8 taskset -c 0",  // one CPU: TBB sizes its pool from the affinity mask
};

}  // namespace

TEST_F(Determinism, SameLbspAndOrdersAcrossProcessesAndThreadSettings) {
  // Splits, T-junctions, several objects, and a mesh file with per-face colours.
  const std::vector<std::string> inputs = {R"(gen:soup:{"n":400,"seed":5})", "data/scenes/pinwheel.json",
                                           "../shared/data/meshes/tetra_intersected_by_triangle.off"};
  const std::string root = LUCENT_SOURCE_DIR;
  for (const std::string& raw : inputs) {
    const std::string input = raw.rfind("gen:", 0) == 0 ? raw : root + "/" + raw;
    if (raw.rfind("gen:", 0) != 0 && !fs::exists(input)) continue;  // ../shared is optional
    std::string first_file, first_orders;
    for (std::size_t i = 0; i < std::size(kEnvs); ++i) {
      const std::string name = "run" + std::to_string(i) + ".lbsp";
      lucent(kEnvs[i], {"build", input, "-o", name});
      std::string orders;
      // The order as a mesh in draw order (a PLY keeps every fragment's vertices and colour).
      for (const char* eye : {"3,2,5", "-4,0.5,-2", "0.01,-6,0.3"}) {
        lucent(kEnvs[i], {"order", name, "--eye", eye, "-o", "order.ply"});
        orders += read_bytes(dir_ / "order.ply");
      }
      lucent(kEnvs[i], {"order", name, "--ortho", "0,0,-1", "-o", "order.ply"});
      orders += read_bytes(dir_ / "order.ply");
      const std::string bytes = read_bytes(dir_ / name);
      ASSERT_FALSE(bytes.empty()) << input;
      if (i == 0) {
        first_file = bytes;
        first_orders = orders;
        EXPECT_FALSE(orders.empty());
        continue;
      }
      EXPECT_TRUE(bytes == first_file) << input << ": .lbsp differs under " << kEnvs[i];
      EXPECT_TRUE(orders == first_orders) << input << ": orders differ under " << kEnvs[i];
    }
  }
}
