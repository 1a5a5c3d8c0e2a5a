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

}  // namespace lucent::platform
