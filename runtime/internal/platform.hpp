// Internal: the operating-system calls of lucent_runtime, in one place (runtime/src/platform.cpp).
//
// Everything else in the runtime is plain C++17. On POSIX systems (Linux, macOS, the BSDs) these use
// open/O_EXCL, fsync, rename and mmap; Linux adds O_TMPFILE and linkat for temporaries that have no name
// until they are complete, and madvise(MADV_HUGEPAGE). Elsewhere (Windows) a fallback branch uses only
// <cstdio>, <filesystem> and aligned operator new: the same results, without the durability (no fsync)
// and without huge pages.
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>
#include <system_error>

namespace lucent::platform {

/// Creates a new, empty temporary file in `folder` for the target file name `target_name`, open for
/// writing in `file`. Unnamed where the system allows it (Linux O_TMPFILE: `name` is left empty, and a
/// killed process leaves nothing behind); else `name` is a fresh path ".<target_name>.tmp.<pid>.<n>" in
/// the folder, created exclusively.
std::error_code create_temporary(const std::string& folder, const std::string& target_name, std::FILE*& file,
                                 std::string& name);

/// Gives an unnamed temporary a fresh name in `folder`, as create_temporary would have chosen it.
std::error_code name_temporary(const std::string& folder, const std::string& target_name, std::FILE* file,
                               std::string& name);

/// Flushes the stream and forces its data to the disk (fsync).
std::error_code sync_file(std::FILE* file);

/// Renames `from` onto `to` (atomic on POSIX when both are in one folder), replacing `to`.
std::error_code replace_file(const std::string& from, const std::string& to);

/// Forces a folder's entries (a rename in it) to the disk. Best effort: failures are ignored, since the
/// files themselves are complete either way.
void sync_folder(const std::string& folder);

/// False when the folder is known not to be writable by this process.
bool folder_writable(const std::string& folder);

/// `bytes` (a multiple of `alignment`, a power of two) of zeroed memory aligned to `alignment`, or
/// nullptr when the system has none. Freed with unmap_aligned(p, bytes, alignment).
void* map_aligned(std::size_t bytes, std::size_t alignment);
void unmap_aligned(void* p, std::size_t bytes, std::size_t alignment) noexcept;

/// Asks for huge pages on [p, p + bytes), both multiples of the huge page size. Ignored where the system
/// has no such advice.
void advise_huge_pages(void* p, std::size_t bytes) noexcept;

/// A whole file mapped read-only into memory (POSIX mmap), or, where the system has no mmap or the file
/// cannot be mapped (empty, a pipe), read into an owned buffer aligned to 16 bytes: either way `data`
/// holds `size` bytes at an address aligned to at least 16, for as long as the object lives.
class FileBytes {
 public:
  FileBytes() = default;
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;
  FileBytes(FileBytes&& other) noexcept;
  FileBytes& operator=(FileBytes&& other) noexcept;
  ~FileBytes();

  const unsigned char* data() const { return data_; }
  std::size_t size() const { return size_; }
  bool mapped() const { return mapped_; }  ///< true when the bytes are the system's mapping of the file

 private:
  friend std::error_code map_file(const std::string& path, bool map, FileBytes& out);
  void release() noexcept;
  unsigned char* data_ = nullptr;
  std::size_t size_ = 0;
  bool mapped_ = false;
};

/// Opens a regular file and maps it read-only (`map` true, where the system can) or reads it into an
/// owned buffer. Errors: the file cannot be opened or read (errno's code), or it is not a regular file
/// (std::errc::invalid_argument). A file that shrinks while it is read reads short (`out.size()` is what
/// was read); a mapped file must not be truncated while it is mapped (the system would signal SIGBUS on
/// access), which is why read_lbsp reads and only MappedLbsp maps.
std::error_code map_file(const std::string& path, bool map, FileBytes& out);

}  // namespace lucent::platform
