// AtomicFile: write to a temporary in the target's folder, sync, rename over the target, sync the
// folder (guarantees in lucent/atomic_file.hpp). The system calls are in platform.cpp.
#include "lucent/atomic_file.hpp"

#include <cerrno>
#include <filesystem>
#include <system_error>

#include "platform.hpp"

namespace lucent {

namespace fs = std::filesystem;

namespace {

std::string folder_of(const std::string& path) {
  const fs::path p(path);
  return p.has_parent_path() ? p.parent_path().string() : std::string(".");
}

// Why `path` cannot be created as a file, or "" when nothing is known against it.
std::string problem_with(const std::string& path, bool check_target) {
  if (path.empty()) return "empty output path";
  const std::string folder = folder_of(path);
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return "folder " + folder + " does not exist";
  if (check_target && fs::is_directory(path, ec)) return "it is a folder";
  if (!platform::folder_writable(folder)) return "folder " + folder + " is not writable";
  return "";
}

}  // namespace

void check_output_path(const std::string& path) {
  const std::string problem = problem_with(path, true);
  if (!problem.empty()) throw AtomicFileError(path.empty() ? "''" : path, problem);
}

AtomicFile::AtomicFile(const std::string& path)
    : path_(path), folder_(folder_of(path)), file_name_(fs::path(path).filename().string()) {
  // A target that is a folder is left to the rename to refuse: nothing is known against it before.
  const std::string problem = problem_with(path, false);
  if (!problem.empty()) throw AtomicFileError(path.empty() ? "''" : path, problem);
  if (const std::error_code error = platform::create_temporary(folder_, file_name_, file_, temp_))
    throw AtomicFileError(path_,
                          "cannot create a temporary file in folder " + folder_ + ": " + error.message());
}

AtomicFile::~AtomicFile() {
  discard();
}

void AtomicFile::discard() noexcept {
  if (done_) return;
  done_ = true;
  if (file_) std::fclose(file_);
  file_ = nullptr;
  if (!temp_.empty()) std::remove(temp_.c_str());
}

void AtomicFile::fail(const std::string& reason) {
  discard();
  throw AtomicFileError(path_, reason);
}

void AtomicFile::write(const void* bytes, std::size_t size) {
  if (done_) throw AtomicFileError(path_, "write after commit");
  if (size && std::fwrite(bytes, 1, size, file_) != size)
    fail("cannot write the temporary file: " + std::error_code(errno, std::generic_category()).message());
}

void AtomicFile::commit() {
  if (done_) throw AtomicFileError(path_, "commit after commit or failure");
  if (const std::error_code error = platform::sync_file(file_))
    fail("cannot write the temporary file: " + error.message());
  if (temp_.empty())
    if (const std::error_code error = platform::name_temporary(folder_, file_name_, file_, temp_))
      fail("cannot name the temporary file: " + error.message());
  const int closed = std::fclose(file_);
  file_ = nullptr;
  if (closed != 0)
    fail("cannot close the temporary file: " + std::error_code(errno, std::generic_category()).message());
  if (const std::error_code error = platform::replace_file(temp_, path_))
    fail("cannot rename the temporary file over the target: " + error.message());
  done_ = true;
  platform::sync_folder(folder_);
}

void write_file_atomically(const std::string& path, const void* bytes, std::size_t size) {
  AtomicFile out(path);
  out.write(bytes, size);
  out.commit();
}

}  // namespace lucent
