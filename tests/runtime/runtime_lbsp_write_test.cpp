// write_lbsp / read_lbsp on disk: atomic replacement, failures that leave the target intact and no
// temporary behind, and read errors that name the file.
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <unistd.h>
#include <csignal>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "lucent/runtime.hpp"
#include "runtime_temp_folder.hpp"
#include "runtime_test_model.hpp"

namespace lucent::test {
namespace {

namespace fs = std::filesystem;

using LbspFiles = TempFolderTest;

TEST_F(LbspFiles, WritesAndReadsBack) {
  const BspModel m = three_node_model();
  const std::string path = (dir_ / "scene.lbsp").string();
  write_lbsp(m, path);
  expect_same_model(read_lbsp(path), m);
  EXPECT_EQ(entries(), (std::vector<std::string>{"scene.lbsp"}));
  const std::vector<uint8_t> bytes = encode_lbsp(m);
  EXPECT_EQ(contents(path), std::string(bytes.begin(), bytes.end()));
}

TEST_F(LbspFiles, ReplacesAnExistingFile) {
  const std::string path = (dir_ / "scene.lbsp").string();
  put_file(path, "old contents");
  const BspModel m = chain_model(10);
  write_lbsp(m, path);
  expect_same_model(read_lbsp(path), m);
  EXPECT_EQ(entries(), (std::vector<std::string>{"scene.lbsp"}));
}

TEST_F(LbspFiles, MissingFolderFailsAndCreatesNothing) {
  const std::string path = (dir_ / "missing" / "scene.lbsp").string();
  EXPECT_THROW(write_lbsp(three_node_model(), path), std::runtime_error);
  EXPECT_TRUE(entries().empty());
}

TEST_F(LbspFiles, FailedRenameLeavesTargetAndNoTemporary) {
  // The target is a non-empty folder: the temporary is written, then rename() must fail.
  const fs::path target = dir_ / "scene.lbsp";
  fs::create_directory(target);
  put_file(target / "keep", "x");
  try {
    write_lbsp(three_node_model(), target.string());
    ADD_FAILURE() << "writing over a folder succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(target.string() + ": cannot rename"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_directory(target));
  EXPECT_EQ(contents(target / "keep"), "x");
  EXPECT_EQ(entries(), (std::vector<std::string>{"scene.lbsp"}));
}

// A write that fails half way (the file size limit stands in for a full disk; it holds for root too,
// unlike folder permissions) leaves the previous file and no temporary behind.
TEST_F(LbspFiles, FailedWriteLeavesTargetIntact) {
  const fs::path target = dir_ / "scene.lbsp";
  put_file(target, "previous");
  struct rlimit old_limit {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  auto old_handler = std::signal(SIGXFSZ, SIG_IGN);  // then write() fails with EFBIG instead
  struct rlimit small = old_limit;
  small.rlim_cur = 64;  // bytes: the header alone is larger
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  bool threw = false;
  try {
    write_lbsp(three_node_model(), target.string());
  } catch (const std::runtime_error&) {
    threw = true;
  }
  ::setrlimit(RLIMIT_FSIZE, &old_limit);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_TRUE(threw);
  EXPECT_EQ(contents(target), "previous");
  EXPECT_EQ(entries(), (std::vector<std::string>{"scene.lbsp"}));
}

TEST_F(LbspFiles, InvalidModelLeavesTargetIntact) {
  const fs::path target = dir_ / "scene.lbsp";
  put_file(target, "previous");
  BspModel bad = three_node_model();
  bad.indices[0] = 1000;
  EXPECT_THROW(write_lbsp(bad, target.string()), LbspError);
  EXPECT_EQ(contents(target), "previous");
  EXPECT_EQ(entries(), (std::vector<std::string>{"scene.lbsp"}));
}

TEST_F(LbspFiles, ReadErrorsNameTheFile) {
  const std::string missing = (dir_ / "none.lbsp").string();
  try {
    read_lbsp(missing);
    ADD_FAILURE();
  } catch (const LbspError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(missing + ": cannot open", 0), 0u) << e.what();
  }
  EXPECT_THROW(read_lbsp(dir_.string()), LbspError);  // a folder

  const std::string path = (dir_ / "cut.lbsp").string();
  const std::vector<uint8_t> bytes = encode_lbsp(three_node_model());
  put_file(path, std::string(bytes.begin(), bytes.begin() + 300));
  try {
    read_lbsp(path);
    ADD_FAILURE();
  } catch (const LbspError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": truncated", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace lucent::test
