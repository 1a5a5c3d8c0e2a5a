// cli/output_file.cpp — write to a temporary in the target's folder, rename when complete.
#include "output_file.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>

#include <fcntl.h>
#include <unistd.h>

#include "commands.hpp"

namespace lucent::cli {

namespace fs = std::filesystem;

namespace {
[[noreturn]] void io_error(const std::string& path, const std::string& what) {
  throw CliError(kExitIo, "cannot write " + path + ": " + what);
}
}  // namespace

void check_output_path(const std::string& path) {
  if (path.empty()) io_error("''", "empty output path");
  fs::path p(path);
  fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) io_error(path, "folder " + dir.string() + " does not exist");
  if (fs::is_directory(p, ec)) io_error(path, "it is a folder");
  if (access(dir.c_str(), W_OK) != 0) io_error(path, "folder " + dir.string() + " is not writable");
}

OutputFile::OutputFile(const std::string& path) : path_(path) {
  check_output_path(path);
  fs::path p(path);
  // Same folder as the target, so that the final rename never crosses file systems.
  temp_ = (p.parent_path() / ("." + p.filename().string() + ".tmp" + std::to_string(getpid()))).string();
  // Preferably an unnamed file in that folder (O_TMPFILE), named only in commit(): a process killed
  // while writing (SIGKILL runs no destructor) then leaves no stray temporary behind. File systems
  // without O_TMPFILE (or without /proc, which naming it needs) get the named temporary from the start.
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  const int fd =
      access("/proc/self/fd", X_OK) == 0 ? open(dir.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0666) : -1;
  if (fd >= 0) {
    file_ = fdopen(fd, "wb");
    if (file_)
      unnamed_ = true;
    else
      close(fd);
  }
  if (!file_) file_ = std::fopen(temp_.c_str(), "wb");
  if (!file_) io_error(path, std::strerror(errno));
}

OutputFile::~OutputFile() {
  if (committed_) return;
  if (file_) std::fclose(file_);
  if (!unnamed_) std::remove(temp_.c_str());
}

void OutputFile::commit() {
  bool ok = std::fflush(file_) == 0 && !std::ferror(file_);
  int saved = errno;
  if (ok && unnamed_) {
    // Give the complete file its temporary name, then rename as for a named temporary.
    const std::string self = "/proc/self/fd/" + std::to_string(fileno(file_));
    std::remove(temp_.c_str());  // a stale temporary of an earlier process with this pid
    ok = linkat(AT_FDCWD, self.c_str(), AT_FDCWD, temp_.c_str(), AT_SYMLINK_FOLLOW) == 0;
    saved = errno;
  }
  ok = (std::fclose(file_) == 0) && ok;
  file_ = nullptr;
  if (!ok) {
    std::remove(temp_.c_str());
    committed_ = true;
    io_error(path_, saved ? std::strerror(saved) : "write failed");
  }
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    saved = errno;
    std::remove(temp_.c_str());
    committed_ = true;
    io_error(path_, std::strerror(saved));
  }
  committed_ = true;
}

void write_file_atomically(const std::string& path, const void* bytes, std::size_t size) {
  OutputFile out(path);
  if (size && std::fwrite(bytes, 1, size, out.stream()) != size) io_error(path, std::strerror(errno));
  out.commit();
}

}  // namespace lucent::cli
