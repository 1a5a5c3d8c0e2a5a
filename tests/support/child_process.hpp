// child_process.hpp — runs one benchmark case in a forked child process (bench/ internal).
//
// A child is how the harnesses measure a case's own peak RSS (ru_maxrss from wait4), keep it from
// exhausting a shared machine (RLIMIT_AS), stop it at a deadline (SIGKILL), and survive it crashing:
// whatever happens to the child, the parent gets an outcome it can record.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace lucent::bench {

struct ChildLimits {
  double max_seconds = 120.0;     ///< wall-clock deadline; the child is killed (SIGKILL) past it
  double max_memory_mb = 8192.0;  ///< RLIMIT_AS of the child; 0 = none
};

struct ChildRun {
  enum class Outcome {
    Returned,    ///< the work returned and its bytes arrived whole
    TimedOut,    ///< killed at the deadline
    Signaled,    ///< died of a signal (a crash, or killed from outside)
    Exited,      ///< exited without sending its bytes (exit_status says how)
    NotStarted,  ///< pipe or fork failed (error says why)
  };
  Outcome outcome = Outcome::NotStarted;
  std::string bytes;  ///< what the work returned (Returned only)
  /// What the work sent before it returned (see the second overload); whole messages only.
  std::vector<std::string> sent;
  int signal = 0;               ///< Signaled: the signal number
  int exit_status = 0;          ///< the raw wait status (Exited)
  std::string error;            ///< a readable line for every outcome but Returned
  uint64_t peak_rss_bytes = 0;  ///< the child's ru_maxrss
  double wall_s = 0.0;
};

/// Forks; the child applies the limits, runs `work` and sends its bytes back through a pipe, then
/// exits with _exit (no destructors, no atexit handlers, no flushing of inherited buffers: the parent
/// flushes stdout before forking). Exceptions must be caught inside `work`; an escaping one aborts
/// the child (outcome Signaled).
ChildRun run_in_child(const std::function<std::string()>& work, const ChildLimits& limits);

/// Sends one message to the parent from inside the child (it arrives in ChildRun::sent).
using SendToParent = std::function<void(const std::string&)>;
/// The same, with `work` able to send messages before it returns: what it had done by then survives a
/// timeout or a crash later on.
ChildRun run_in_child(const std::function<std::string(const SendToParent& send)>& work,
                      const ChildLimits& limits);

}  // namespace lucent::bench
