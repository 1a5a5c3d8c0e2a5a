// Determinism: the same input and options give a byte-identical .lbsp in separate processes and for
// any number of build threads, and `lucent order` prints the same orders. The exact builder runs
// subtrees in parallel on TBB, so each run below takes another `--threads` (and one is narrowed to a
// single CPU, from which TBB sizes its default pool).
#include <gtest/gtest.h>

#include "cli_fixture.hpp"
#include "support/data.hpp"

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

// How each run is started: a command prefix and the build's --threads.
struct Run {
  const char* prefix;
  const char* threads;
};
const Run kRuns[] = {
    {"", "1"}, {"", "2"}, {"", "8"}, {"taskset -c 0", "0"},  // 0: one thread per core TBB sees, here one
};

}  // namespace

TEST_F(Determinism, SameLbspAndOrdersAcrossProcessesAndThreadSettings) {
  // Splits, T-junctions, several objects, and a mesh file with per-face colours.
  const std::vector<std::string> inputs = {
      R"(gen:soup:{"n":400,"seed":5})", lucent::test::data_path("scenes/pinwheel.json"),
      lucent::test::mesh_path("tetra_intersected_by_triangle.off"), lucent::test::mesh_path("bones.off")};
  for (const std::string& input : inputs) {
    std::string first_file, first_orders;
    for (std::size_t i = 0; i < std::size(kRuns); ++i) {
      const char* env = kRuns[i].prefix;
      const std::string name = "run" + std::to_string(i) + ".lbsp";
      lucent(env, {"build", input, "-o", name, "--threads", kRuns[i].threads});
      std::string orders;
      // The order as a mesh in draw order (a PLY keeps every fragment's vertices and colour).
      for (const char* eye : {"3,2,5", "-4,0.5,-2", "0.01,-6,0.3"}) {
        lucent(env, {"order", name, "--eye", eye, "-o", "order.ply"});
        orders += read_bytes(dir_ / "order.ply");
      }
      lucent(env, {"order", name, "--ortho", "0,0,-1", "-o", "order.ply"});
      orders += read_bytes(dir_ / "order.ply");
      const std::string bytes = read_bytes(dir_ / name);
      ASSERT_FALSE(bytes.empty()) << input;
      if (i == 0) {
        first_file = bytes;
        first_orders = orders;
        EXPECT_FALSE(orders.empty());
        continue;
      }
      EXPECT_TRUE(bytes == first_file)
          << input << ": .lbsp differs with --threads " << kRuns[i].threads << " " << env;
      EXPECT_TRUE(orders == first_orders)
          << input << ": orders differ with --threads " << kRuns[i].threads << " " << env;
    }
  }
}
