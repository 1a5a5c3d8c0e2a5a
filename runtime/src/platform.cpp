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
#include <sys/stat.h>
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
constexpr std::size_t kBufferAlignment = 16;

// Reads up to `size` bytes of `file` into a new buffer aligned to kBufferAlignment; `read` is what was
// read (less when the file shrank).
std::error_code read_buffer(std::FILE* file, std::size_t size, unsigned char*& data, std::size_t& read) {
  data = nullptr;
  read = 0;
  if (size == 0) return {};
  data = static_cast<unsigned char*>(::operator new(size, std::align_val_t(kBufferAlignment), std::nothrow));
  if (!data) return std::make_error_code(std::errc::not_enough_memory);
  errno = 0;
  read = std::fread(data, 1, size, file);
  if (std::ferror(file)) {
    const std::error_code error = errno ? last_error() : std::make_error_code(std::errc::io_error);
    ::operator delete(data, std::align_val_t(kBufferAlignment));
    data = nullptr;
    read = 0;
    return error;
  }
  return {};
}

std::error_code flush(std::FILE* file) {
  errno = 0;
  if (std::fflush(file) == 0 && !std::ferror(file)) return {};
  return errno ? last_error() : std::make_error_code(std::errc::io_error);
}

}  // namespace

FileBytes::FileBytes(FileBytes&& other) noexcept
    : data_(other.data_), size_(other.size_), mapped_(other.mapped_) {
  other.data_ = nullptr;
  other.size_ = 0;
  other.mapped_ = false;
}

FileBytes& FileBytes::operator=(FileBytes&& other) noexcept {
  if (this != &other) {
    release();
    data_ = other.data_;
    size_ = other.size_;
    mapped_ = other.mapped_;
    other.data_ = nullptr;
    other.size_ = 0;
    other.mapped_ = false;
  }
  return *this;
}

FileBytes::~FileBytes() {
  release();
}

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

void FileBytes::release() noexcept {
  if (mapped_)
    ::munmap(data_, size_);
  else if (data_)
    ::operator delete(data_, std::align_val_t(kBufferAlignment));
  data_ = nullptr;
  size_ = 0;
  mapped_ = false;
}

std::error_code map_file(const std::string& path, bool map, FileBytes& out) {
  out = FileBytes();
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return last_error();
  struct stat st;
  if (::fstat(fd, &st) != 0) {
    const std::error_code error = last_error();
    ::close(fd);
    return error;
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    return std::make_error_code(std::errc::invalid_argument);
  }
  const auto size = static_cast<std::size_t>(st.st_size);
  if (map && size > 0) {
    void* p = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
    if (p != MAP_FAILED) {
      ::close(fd);  // the mapping keeps the file
      out.data_ = static_cast<unsigned char*>(p);
      out.size_ = size;
      out.mapped_ = true;
      return {};
    }
  }
  std::FILE* file = ::fdopen(fd, "rb");
  if (!file) {
    const std::error_code error = last_error();
    ::close(fd);
    return error;
  }
  const std::error_code error = read_buffer(file, size, out.data_, out.size_);
  std::fclose(file);
  return error;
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

void FileBytes::release() noexcept {
  if (data_) ::operator delete(data_, std::align_val_t(kBufferAlignment));
  data_ = nullptr;
  size_ = 0;
  mapped_ = false;
}

std::error_code map_file(const std::string& path, bool, FileBytes& out) {
  out = FileBytes();
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) return last_error();
  std::error_code ec;
  const bool regular = std::filesystem::is_regular_file(path, ec);
  const auto size = regular ? std::filesystem::file_size(path, ec) : 0;
  if (!regular || ec) {
    std::fclose(file);
    return ec ? ec : std::make_error_code(std::errc::invalid_argument);
  }
  const std::error_code error = read_buffer(file, static_cast<std::size_t>(size), out.data_, out.size_);
  std::fclose(file);
  return error;
}

#endif

}  // namespace lucent::platform
