// cli/output_file.hpp — outputs that never exist half-written.
//
// Every file the CLI writes goes to a temporary in the same folder first and is renamed over the
// target only when complete, so a failed command leaves no partial output (rename within one folder is
// atomic on POSIX file systems).
#pragma once

#include <cstdio>
#include <string>

namespace lucent::cli {

/// Fails early (CliError kExitIo) when `path` cannot be created: its folder is missing or not a folder,
/// or the path names a folder. Commands call it before expensive work.
void check_output_path(const std::string& path);

/// The temporary that becomes `path` on commit(). Destroyed without commit(), it removes itself.
class OutputFile {
 public:
  explicit OutputFile(const std::string& path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  std::FILE* stream() const { return file_; }
  /// The temporary's name; with O_TMPFILE it exists only during commit().
  const std::string& temp_path() const { return temp_; }
  /// Flushes, closes and renames the temporary onto the target. Throws CliError(kExitIo).
  void commit();

 private:
  std::string path_;
  std::string temp_;
  std::FILE* file_ = nullptr;
  bool unnamed_ = false;  ///< O_TMPFILE: temp_ exists only from commit() on
  bool committed_ = false;
};

/// Writes `bytes` to `path` through an OutputFile.
void write_file_atomically(const std::string& path, const void* bytes, std::size_t size);

}  // namespace lucent::cli
