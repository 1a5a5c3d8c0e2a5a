// The test data helper (tests/support/data.hpp): a missing file is an error that names it and the data
// folder, so a test whose data is missing fails instead of passing on nothing; LUCENT_DATA_DIR moves
// the folder.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "support/data.hpp"

namespace {

// Sets LUCENT_DATA_DIR for the scope of one test, restoring what was there.
class DataDirOverride {
 public:
  explicit DataDirOverride(const std::string& dir) {
    if (const char* old = std::getenv("LUCENT_DATA_DIR")) old_ = old, had_ = true;
    setenv("LUCENT_DATA_DIR", dir.c_str(), 1);
  }
  ~DataDirOverride() {
    if (had_)
      setenv("LUCENT_DATA_DIR", old_.c_str(), 1);
    else
      unsetenv("LUCENT_DATA_DIR");
  }

 private:
  std::string old_;
  bool had_ = false;
};

TEST(DataPath, FindsTheRepositoryMeshes) {
  const std::string path = lucent::test::mesh_path("pig.off");
  EXPECT_TRUE(std::filesystem::is_regular_file(path)) << path;
}

TEST(DataPath, MissingFileNamesTheFileAndTheFolder) {
  const std::string empty = (std::filesystem::temp_directory_path() / "lucent-empty-data").string();
  std::filesystem::create_directories(empty);
  DataDirOverride override_dir(empty);
  try {
    lucent::test::mesh_path("pig.off");
    FAIL() << "a missing mesh was not reported";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("test data missing: " + empty + "/meshes/pig.off"), std::string::npos) << what;
    EXPECT_NE(what.find("LUCENT_DATA_DIR"), std::string::npos) << what;
  }
}

TEST(DataPath, EnvironmentMovesTheFolder) {
  const std::string dir = (std::filesystem::temp_directory_path() / "lucent-moved-data").string();
  std::filesystem::create_directories(dir + "/meshes");
  { std::ofstream(dir + "/meshes/x.off") << "OFF\n0 0 0\n"; }
  DataDirOverride override_dir(dir);
  EXPECT_EQ(lucent::test::data_dir(), dir);
  EXPECT_EQ(lucent::test::mesh_path("x.off"), dir + "/meshes/x.off");
}

}  // namespace
