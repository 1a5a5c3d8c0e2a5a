// The operating-system calls of lucent_runtime (see platform.hpp): a POSIX branch and a plain C++17
// fallback for systems without <unistd.h>.
#include "platform.hpp"

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <new>

#if defined(__unix__) || defined(__APPLE__)
#define LUCENT_POSIX 1
#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace lucent::platform {

namespace {

std::error_code last_error() {
  return std::error_code(errno, std::generic_category());
}

std::atomic<unsigned long> temp_counter{0};

#ifdef LUCENT_POSIX
std::string process_tag() {
  return std::to_string(::getpid());
}
#else
std::string process_tag() {
  // No process id without POSIX: the address of a local differs between processes often enough, and
  // an existing name is skipped anyway.
  int here = 0;
  return std::to_string(reinterpret_cast<std::uintptr_t>(&here) & 0xffffff);
}
#endif

// A candidate name for the next temporary; callers retry while the name exists.
std::string temporary_name(const std::string& folder, const std::string& target_name) {
  return (std::filesystem::path(folder) /
          ("." + target_name + ".tmp." + process_tag() + "." + std::to_string(temp_counter++)))
      .string();
}

constexpr int kNameAttempts = 100;

std::error_code flush(std::FILE* file) {
  errno = 0;
  if (std::fflush(file) == 0 && !std::ferror(file)) return {};
  return errno ? last_error() : std::make_error_code(std::errc::io_error);
}

}  // namespace

#ifdef LUCENT_POSIX

std::error_code create_temporary(const std::string& folder, const std::string& target_name, std::FILE*& file,
                                 std::string& name) {
  file = nullptr;
  name.clear();
  int fd = -1;
#ifdef O_TMPFILE
  // Naming an unnamed file later goes through /proc/self/fd; without /proc it cannot be named.
  if (::access("/proc/self/fd", X_OK) == 0)
    fd = ::open(folder.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0666);
#endif
  for (int attempt = 0; attempt < kNameAttempts && fd < 0; ++attempt) {
    name = temporary_name(folder, target_name);
    fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) {
    const std::error_code error = last_error();
    name.clear();
    return error;
  }
  file = ::fdopen(fd, "wb");
  if (!file) {
    const std::error_code error = last_error();
    ::close(fd);
    if (!name.empty()) ::unlink(name.c_str());
    name.clear();
    return error;
  }
  return {};
}

std::error_code name_temporary(const std::string& folder, const std::string& target_name, std::FILE* file,
                               std::string& name) {
  const std::string self = "/proc/self/fd/" + std::to_string(::fileno(file));
  for (int attempt = 0; attempt < kNameAttempts; ++attempt) {
    const std::string candidate = temporary_name(folder, target_name);
    if (::linkat(AT_FDCWD, self.c_str(), AT_FDCWD, candidate.c_str(), AT_SYMLINK_FOLLOW) == 0) {
      name = candidate;
      return {};
    }
    if (errno != EEXIST) break;
  }
  return last_error();
}

std::error_code sync_file(std::FILE* file) {
  if (const std::error_code error = flush(file)) return error;
  while (::fsync(::fileno(file)) != 0)
    if (errno != EINTR) return last_error();
  return {};
}

std::error_code replace_file(const std::string& from, const std::string& to) {
  if (::rename(from.c_str(), to.c_str()) != 0) return last_error();
  return {};
}

void sync_folder(const std::string& folder) {
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

bool folder_writable(const std::string& folder) {
  return ::access(folder.c_str(), W_OK) == 0;
}

void* map_aligned(std::size_t bytes, std::size_t alignment) {
  // Map one alignment more than needed, then unmap the unaligned head and the tail.
  void* raw = ::mmap(nullptr, bytes + alignment, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) return nullptr;
  const auto start = reinterpret_cast<std::uintptr_t>(raw);
  const auto aligned = (start + alignment - 1) & ~(alignment - 1);
  if (aligned > start) ::munmap(raw, aligned - start);
  const std::uintptr_t tail = aligned + bytes, end = start + bytes + alignment;
  if (end > tail) ::munmap(reinterpret_cast<void*>(tail), end - tail);
  return reinterpret_cast<void*>(aligned);
}

void unmap_aligned(void* p, std::size_t bytes, std::size_t) noexcept {
  ::munmap(p, bytes);
}

void advise_huge_pages(void* p, std::size_t bytes) noexcept {
#ifdef MADV_HUGEPAGE
  ::madvise(p, bytes, MADV_HUGEPAGE);
#else
  (void)p, (void)bytes;
#endif
}

#else  // no POSIX: <cstdio>, <filesystem> and operator new only

std::error_code create_temporary(const std::string& folder, const std::string& target_name, std::FILE*& file,
                                 std::string& name) {
  file = nullptr;
  for (int attempt = 0; attempt < kNameAttempts; ++attempt) {
    name = temporary_name(folder, target_name);
    std::error_code ec;
    if (std::filesystem::exists(name, ec)) continue;
    file = std::fopen(name.c_str(), "wb");
    if (file) return {};
    const std::error_code error = last_error();
    name.clear();
    return error;
  }
  name.clear();
  return std::make_error_code(std::errc::file_exists);
}

std::error_code name_temporary(const std::string&, const std::string&, std::FILE*, std::string&) {
  return std::make_error_code(std::errc::operation_not_supported);  // temporaries always have names here
}

std::error_code sync_file(std::FILE* file) {
  return flush(file);  // no fsync without POSIX
}

std::error_code replace_file(const std::string& from, const std::string& to) {
  std::error_code ec;
  std::filesystem::rename(from, to, ec);  // replaces an existing target, unlike std::rename on Windows
  return ec;
}

void sync_folder(const std::string&) {}

bool folder_writable(const std::string&) {
  return true;  // unknown here: creating the temporary reports it
}

void* map_aligned(std::size_t bytes, std::size_t alignment) {
  void* p = ::operator new(bytes, std::align_val_t(alignment), std::nothrow);
  if (p) std::memset(p, 0, bytes);
  return p;
}

void unmap_aligned(void* p, std::size_t, std::size_t alignment) noexcept {
  ::operator delete(p, std::align_val_t(alignment));
}

void advise_huge_pages(void*, std::size_t) noexcept {}

#endif

}  // namespace lucent::platform
