// lucent/atomic_file.hpp — output files that are never seen half-written.
//
// Every file lucent writes (.lbsp, PNG, metrics JSON, meshes) goes through AtomicFile or
// write_file_atomically().
//
// What it guarantees
//   - The target is either untouched or the complete new file, never a partial one: the bytes go to a
//     temporary file in the target's folder, which is renamed over the target only after everything was
//     written (a rename within one folder is atomic on POSIX file systems). This holds when the process
//     is killed (SIGKILL runs no destructor): on Linux the temporary is an unnamed file (O_TMPFILE) that
//     gets a name only at commit(), so a killed writer leaves no stray file either; elsewhere a killed
//     writer can leave a ".NAME.tmp.PID.N" file next to the target, never a damaged target.
//   - An AtomicFile destroyed without commit() (an exception, an early return) removes its temporary
//     and leaves the target as it was.
//   - Durability on POSIX: the file's data is fsync'ed before the rename and the folder after it, so
//     after commit() returns the new file survives a crash of the machine. Without POSIX (Windows)
//     there is no fsync; atomicity comes from std::filesystem::rename.
//   - The bytes in the target are exactly the bytes written, in order.
//
// Errors are thrown as AtomicFileError (a std::runtime_error) whose what() is "PATH: REASON", the
// reason naming the step and the system's message, e.g. "out/a.png: folder out does not exist" or
// "a.lbsp: cannot rename the temporary file over the target: Is a directory". path() and reason() give
// the two parts, for callers that phrase the message their own way.
//
// Usage, streaming (FILE* for fprintf or libpng's png_image_write_to_stdio):
//   lucent::AtomicFile out(path);
//   std::fprintf(out.stream(), ...);  // or out.write(bytes, n)
//   out.commit();
// Whole buffer: lucent::write_file_atomically(path, bytes.data(), bytes.size()).
#pragma once

#include <cstddef>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace lucent {

/// A file that could not be written; the target is untouched.
class AtomicFileError : public std::runtime_error {
 public:
  AtomicFileError(const std::string& path, const std::string& reason)
      : std::runtime_error(path + ": " + reason), path_(path), reason_(reason) {}
  const std::string& path() const { return path_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string path_;
  std::string reason_;
};

/// Throws AtomicFileError when `path` cannot become a file: empty, its folder is missing or is not
/// writable, or the path names a folder. For commands that check before expensive work; AtomicFile
/// itself reports the same problems when it gets to them.
void check_output_path(const std::string& path);

/// The temporary that becomes `path` on commit().
class AtomicFile {
 public:
  /// Creates the temporary in path's folder. Throws AtomicFileError (e.g. the folder does not exist).
  explicit AtomicFile(const std::string& path);
  /// Without commit(): closes and removes the temporary; the target stays as it was.
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// The open temporary, for writers that print or stream. Valid until commit().
  std::FILE* stream() const { return file_; }
  /// Appends `size` bytes. Throws AtomicFileError.
  void write(const void* bytes, std::size_t size);
  /// Flushes and syncs the temporary, renames it over the target and syncs the folder. Throws
  /// AtomicFileError (the temporary is then removed and the target untouched). Call at most once.
  void commit();

  const std::string& path() const { return path_; }

 private:
  [[noreturn]] void fail(const std::string& reason);
  void discard() noexcept;

  std::string path_;
  std::string folder_;
  std::string file_name_;  ///< the target's name in folder_
  std::FILE* file_ = nullptr;
  std::string temp_;   ///< the temporary's path; empty while it is unnamed
  bool done_ = false;  ///< committed or discarded
};

/// Writes `size` bytes to `path` through an AtomicFile. Throws AtomicFileError.
void write_file_atomically(const std::string& path, const void* bytes, std::size_t size);

}  // namespace lucent
