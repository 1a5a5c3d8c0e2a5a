// Where the tests and benchmarks find their data files: one setting, one helper.
//
// The folder is $LUCENT_DATA_DIR when that environment variable is set, else the LUCENT_DATA_DIR the
// build was configured with (a CMake cache variable, by default the repository's data/). A file that is
// not there is an error naming the file and the folder, so a test whose data is missing fails and says
// what is missing; nothing is skipped.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

#ifndef LUCENT_DATA_DIR
#error "LUCENT_DATA_DIR must be defined (the lucent_test_support target does it)"
#endif

namespace lucent::test {

/// The data folder (no trailing slash).
inline std::string data_dir() {
  const char* env = std::getenv("LUCENT_DATA_DIR");
  return env && *env ? std::string(env) : std::string(LUCENT_DATA_DIR);
}

/// `relative` inside the data folder; throws std::runtime_error when the file does not exist.
inline std::string data_path(const std::string& relative) {
  const std::string path = data_dir() + "/" + relative;
  if (!std::filesystem::exists(path))
    throw std::runtime_error("test data missing: " + path + " (data folder " + data_dir() +
                             ", set by LUCENT_DATA_DIR)");
  return path;
}

/// A mesh of data/meshes (see its MANIFEST.md).
inline std::string mesh_path(const std::string& name) {
  return data_path("meshes/" + name);
}

}  // namespace lucent::test
