// Shared by the end-to-end tests of the `lucent` executable: the executable's path (LUCENT_EXE, set by
// lucent_test()), a fresh temp folder per test, and small file and shell helpers.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace lucent::test {

namespace fs = std::filesystem;

inline std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// Single-quoted for /bin/sh.
inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// A test with the absolute path of `lucent` in exe_ and its own empty temp folder in dir_ (the
/// commands run there), removed afterwards.
class LucentExeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* exe = std::getenv("LUCENT_EXE");
    ASSERT_NE(exe, nullptr) << "LUCENT_EXE is not set (run through ctest)";
    exe_ = fs::absolute(exe).string();
    char tmpl[] = "/tmp/lucent-e2e-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  std::string exe_;
  fs::path dir_;
};

}  // namespace lucent::test
