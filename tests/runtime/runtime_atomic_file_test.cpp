// lucent::AtomicFile and write_file_atomically (lucent/atomic_file.hpp): the bytes arrive exactly, a
// missing folder is an error naming the path, and an AtomicFile dropped without commit() leaves the old
// file and no temporary.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "lucent/atomic_file.hpp"
#include "runtime_temp_folder.hpp"

namespace lucent::test {
namespace {

namespace fs = std::filesystem;

using AtomicFiles = TempFolderTest;

// Every byte value, a NUL and a CR LF among them (no text-mode translation), then a long tail.
std::string all_bytes() {
  std::string s;
  for (int i = 0; i < 256; ++i) s += char(i);
  s += "\r\n";
  for (int i = 0; i < 100000; ++i) s += char((i * 131 + 7) & 0xff);
  return s;
}

TEST_F(AtomicFiles, WritesExactlyTheBytes) {
  const std::string path = (dir_ / "out.bin").string();
  const std::string bytes = all_bytes();
  write_file_atomically(path, bytes.data(), bytes.size());
  EXPECT_EQ(contents(path), bytes);
  EXPECT_EQ(entries(), (std::vector<std::string>{"out.bin"}));
}

TEST_F(AtomicFiles, StreamAndWriteMixAndReplaceTheOldFile) {
  const fs::path path = dir_ / "out.txt";
  put_file(path, "old");
  {
    AtomicFile out(path.string());
    std::fprintf(out.stream(), "%d %s", 42, "printed");
    out.write(" written", 8);
    EXPECT_EQ(contents(path), "old");  // nothing visible before commit()
    out.commit();
  }
  EXPECT_EQ(contents(path), "42 printed written");
  EXPECT_EQ(entries(), (std::vector<std::string>{"out.txt"}));
}

TEST_F(AtomicFiles, EmptyFileIsCreated) {
  const std::string path = (dir_ / "empty").string();
  write_file_atomically(path, nullptr, 0);
  EXPECT_TRUE(fs::is_regular_file(path));
  EXPECT_EQ(fs::file_size(path), 0u);
}

TEST_F(AtomicFiles, MissingFolderNamesThePath) {
  const std::string path = (dir_ / "missing" / "out.bin").string();
  try {
    write_file_atomically(path, "x", 1);
    ADD_FAILURE() << "writing into a missing folder succeeded";
  } catch (const AtomicFileError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_EQ(std::string(e.what()), path + ": folder " + (dir_ / "missing").string() + " does not exist");
  }
  EXPECT_TRUE(entries().empty());
  EXPECT_THROW(check_output_path(path), AtomicFileError);
}

TEST_F(AtomicFiles, CheckOutputPathRefusesAFolderAndAnEmptyPath) {
  EXPECT_THROW(check_output_path(dir_.string()), AtomicFileError);
  EXPECT_THROW(check_output_path(""), AtomicFileError);
  EXPECT_NO_THROW(check_output_path((dir_ / "new.bin").string()));
  EXPECT_TRUE(entries().empty());
}

TEST_F(AtomicFiles, DestroyedWithoutCommitLeavesTheOldFileAndNoTemporary) {
  const fs::path path = dir_ / "keep.txt";
  put_file(path, "previous");
  {
    AtomicFile out(path.string());
    const std::string big(1 << 20, 'x');  // past stdio's buffer: the temporary really has data
    out.write(big.data(), big.size());
  }
  EXPECT_EQ(contents(path), "previous");
  EXPECT_EQ(entries(), (std::vector<std::string>{"keep.txt"}));
}

TEST_F(AtomicFiles, FailedRenameLeavesTheTargetAndNoTemporary) {
  const fs::path target = dir_ / "target";
  fs::create_directory(target);
  put_file(target / "inside", "x");
  try {
    write_file_atomically(target.string(), "abc", 3);
    ADD_FAILURE() << "writing over a folder succeeded";
  } catch (const AtomicFileError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(target.string() + ": cannot rename the temporary file", 0), 0u)
        << e.what();
  }
  EXPECT_EQ(contents(target / "inside"), "x");
  EXPECT_EQ(entries(), (std::vector<std::string>{"target"}));
}

TEST_F(AtomicFiles, CommitTwiceIsAnError) {
  const std::string path = (dir_ / "once").string();
  AtomicFile out(path);
  out.write("1", 1);
  out.commit();
  EXPECT_THROW(out.commit(), AtomicFileError);
  EXPECT_THROW(out.write("2", 1), AtomicFileError);
  EXPECT_EQ(contents(path), "1");
}

}  // namespace
}  // namespace lucent::test
