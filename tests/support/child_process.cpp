// child_process.cpp — one benchmark case in a forked child: fork, RLIMIT_AS, a pipe read with poll()
// until the deadline, SIGKILL past it, and wait4() for the child's peak RSS and how it ended.
#include "child_process.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

namespace lucent::bench {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

bool write_all(int fd, const void* data, std::size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    ssize_t n = write(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= std::size_t(n);
  }
  return true;
}

// A message on the pipe: its size (8 bytes), 1 if it is what the work returned, then the bytes.
bool write_message(int fd, const std::string& bytes, bool last) {
  const uint64_t size = bytes.size();
  const char tag = last ? 1 : 0;
  return write_all(fd, &size, sizeof size) && write_all(fd, &tag, 1) &&
         write_all(fd, bytes.data(), bytes.size());
}

// Whole messages at the front of `buffer`, in order; a torn one at the end (the child died writing it)
// is left out.
void read_messages(const std::string& buffer, ChildRun& run, bool& returned) {
  std::size_t at = 0;
  uint64_t size = 0;
  while (buffer.size() - at >= sizeof size + 1) {
    std::memcpy(&size, buffer.data() + at, sizeof size);
    if (buffer.size() - at - sizeof size - 1 < size) break;
    const bool last = buffer[at + sizeof size] != 0;
    std::string bytes = buffer.substr(at + sizeof size + 1, size);
    at += sizeof size + 1 + size;
    if (last) {
      run.bytes = std::move(bytes);
      returned = true;
    } else {
      run.sent.push_back(std::move(bytes));
    }
  }
}

}  // namespace

ChildRun run_in_child(const std::function<std::string()>& work, const ChildLimits& limits) {
  return run_in_child([&work](const SendToParent&) { return work(); }, limits);
}

ChildRun run_in_child(const std::function<std::string(const SendToParent& send)>& work,
                      const ChildLimits& limits) {
  ChildRun run;
  int fds[2];
  if (pipe(fds) != 0) {
    run.error = std::string("pipe: ") + std::strerror(errno);
    return run;
  }
  std::fflush(stdout);  // or the child's exit would repeat buffered lines
  std::fflush(stderr);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) {
    run.error = std::string("fork: ") + std::strerror(errno);
    close(fds[0]);
    close(fds[1]);
    return run;
  }
  if (pid == 0) {
    close(fds[0]);
    // AddressSanitizer reserves terabytes of address space for its shadow memory, so an address-space
    // limit makes every allocation fail in a sanitizer build: there the limit is not set.
    if (limits.max_memory_mb > 0 && !kAddressSanitizer) {
      const rlim_t bytes = rlim_t(limits.max_memory_mb * 1024.0 * 1024.0);
      rlimit limit{bytes, bytes};
      setrlimit(RLIMIT_AS, &limit);
    }
    // Sizes first, so that a child dying half-way through a write is told from one that finished.
    bool written = true;
    const SendToParent send = [&](const std::string& bytes) {
      written = written && write_message(fds[1], bytes, false);
    };
    const std::string bytes = work(send);
    _exit(written && write_message(fds[1], bytes, true) ? 0 : 1);
  }
  close(fds[1]);

  // Read the result, or give up at the deadline.
  std::string buffer;
  bool timed_out = false;
  for (;;) {
    const double left_ms = limits.max_seconds * 1000.0 - ms_since(t0);
    if (left_ms <= 0) {
      timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int ready = poll(&p, 1, int(std::min(left_ms, 1000.0)) + 1);
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) break;
    if (ready == 0) continue;
    char chunk[4096];
    const ssize_t n = read(fds[0], chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // the child closed the pipe: done (or died)
    buffer.append(chunk, std::size_t(n));
  }
  close(fds[0]);
  if (timed_out) kill(pid, SIGKILL);

  int status = 0;
  rusage usage{};
  while (wait4(pid, &status, 0, &usage) < 0 && errno == EINTR) {
  }
  run.wall_s = ms_since(t0) / 1000.0;
  run.peak_rss_bytes = uint64_t(usage.ru_maxrss) * 1024;  // Linux reports kilobytes
  bool returned = false;
  read_messages(buffer, run, returned);
  if (timed_out) {
    run.outcome = ChildRun::Outcome::TimedOut;
    char text[96];
    std::snprintf(text, sizeof text, "timed out after %g s", limits.max_seconds);
    run.error = text;
  } else if (returned) {
    run.outcome = ChildRun::Outcome::Returned;
  } else if (WIFSIGNALED(status)) {
    run.outcome = ChildRun::Outcome::Signaled;
    run.signal = WTERMSIG(status);
    run.error = std::string("child killed by signal ") + strsignal(run.signal);
  } else {
    run.outcome = ChildRun::Outcome::Exited;
    run.exit_status = status;
    run.error = "child exited without a result (status " + std::to_string(status) + ")";
  }
  return run;
}

}  // namespace lucent::bench
