// `lucent build` killed with SIGKILL at any moment leaves either no output and no temporary, or the
// previous output byte-identical (atomic output). SIGKILL runs no destructor and no handler,
// so this holds only because the output is written to an unnamed temporary (O_TMPFILE) that is named
// and renamed onto the target when complete (lucent::AtomicFile, runtime/src/atomic_file.cpp).
#include <gtest/gtest.h>

#include "cli_fixture.hpp"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

using lucent::test::quote;
using lucent::test::read_bytes;

class KillBuild : public lucent::test::LucentExeTest {
 protected:
  // Starts `lucent build input -o out` in the temp folder; returns the child's pid.
  pid_t start_build(const std::string& input, const std::string& out) {
    const pid_t pid = fork();
    if (pid == 0) {
      if (chdir(dir_.c_str()) != 0) _exit(127);
      const int null = open("/dev/null", O_WRONLY);
      dup2(null, 1);
      dup2(null, 2);
      execl(exe_.c_str(), exe_.c_str(), "build", input.c_str(), "-o", out.c_str(),
            static_cast<char*>(nullptr));
      _exit(127);
    }
    return pid;
  }

  // Runs a build to completion; returns its exit status.
  int run_build(const std::string& input, const std::string& out) {
    int status = 0;
    waitpid(start_build(input, out), &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  // Kills a build after `delay`; true when the kill came before it had finished.
  bool kill_build_after(const std::string& input, const std::string& out, std::chrono::microseconds delay) {
    const pid_t pid = start_build(input, out);
    std::this_thread::sleep_for(delay);
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFSIGNALED(status);
  }

  std::vector<std::string> names() const {
    std::vector<std::string> n;
    for (const auto& e : fs::directory_iterator(dir_)) n.push_back(e.path().filename().string());
    return n;
  }
};

// Takes about half a second in Release (a few seconds under ASan): long enough for kills before, during and
// after the build, short enough for CI's sanitizer suite.
const char* const kInput = R"(gen:soup:{"n":2500})";

// Moments across the whole run: start-up, loading, building, and (fractions of a whole build's time,
// near 1) the write and rename.
std::vector<std::chrono::microseconds> kill_moments(std::chrono::microseconds full) {
  std::vector<std::chrono::microseconds> t = {std::chrono::milliseconds(5), std::chrono::milliseconds(50),
                                              std::chrono::milliseconds(200),
                                              std::chrono::milliseconds(1000)};
  for (double f : {0.5, 0.9, 0.98, 1.0})
    t.push_back(std::chrono::microseconds(static_cast<long>(f * double(full.count()))));
  return t;
}

}  // namespace

TEST_F(KillBuild, NoOutputAndNoTemporaryOrTheCompleteFile) {
  // Reference: the complete output, and how long a whole build takes.
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(run_build(kInput, "ref.lbsp"), 0);
  const auto full =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0);
  const std::string reference = read_bytes(dir_ / "ref.lbsp");
  ASSERT_FALSE(reference.empty());

  int killed = 0;
  for (const auto delay : kill_moments(full)) {
    fs::remove(dir_ / "out.lbsp");
    const bool was_killed = kill_build_after(kInput, "out.lbsp", delay);
    killed += was_killed;
    for (const std::string& n : names()) {
      if (n == "ref.lbsp") continue;
      // Only the finished file may be there, and only complete.
      ASSERT_EQ(n, "out.lbsp") << "stray file after a kill at " << delay.count() << " us";
      EXPECT_TRUE(read_bytes(dir_ / n) == reference)
          << "partial output after a kill at " << delay.count() << " us";
    }
  }
  EXPECT_GE(killed, 4) << "the builds finished before most kills: use a bigger input";
}

TEST_F(KillBuild, PreviousOutputStaysIntact) {
  // A different previous file (another seed), so that a finished rebuild is distinguishable from it.
  ASSERT_EQ(run_build(R"(gen:soup:{"n":300,"seed":9})", "out.lbsp"), 0);
  const std::string previous = read_bytes(dir_ / "out.lbsp");
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(run_build(kInput, "ref.lbsp"), 0);
  const auto full =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0);
  const std::string reference = read_bytes(dir_ / "ref.lbsp");

  for (const auto delay : kill_moments(full)) {
    const bool was_killed = kill_build_after(kInput, "out.lbsp", delay);
    const std::vector<std::string> n = names();
    EXPECT_EQ(n.size(), 2u) << "stray file after a kill at " << delay.count() << " us";
    const std::string now = read_bytes(dir_ / "out.lbsp");
    // Either untouched, or (the build got to its rename before the kill) the complete new file.
    EXPECT_TRUE(now == previous || now == reference)
        << "damaged output after a kill at " << delay.count() << " us";
    if (was_killed && now == reference) {
      // Put the previous file back for the next moment.
      std::ofstream(dir_ / "out.lbsp", std::ios::binary) << previous;
    }
    if (!was_killed) std::ofstream(dir_ / "out.lbsp", std::ios::binary) << previous;
  }
}
