// Command-line arguments of the bench harnesses (lucent_build_bench, lucent_robustness_bench): one flag
// after another, with the readers of a flag's value and of a number both harnesses share. A missing or
// malformed value prints one line naming the program and the flag, then calls the harness's usage(1).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>

namespace lucent::bench {

class ArgReader {
 public:
  ArgReader(const char* program, int argc, char** argv, void (*usage)(int))
      : program_(program), argc_(argc), argv_(argv), usage_(usage) {}

  /// Moves to the next flag; false past the last argument.
  bool next() {
    if (++i_ >= argc_) return false;
    flag_ = argv_[i_];
    return true;
  }
  const std::string& flag() const { return flag_; }

  /// The argument after the flag.
  std::string value() {
    if (i_ + 1 >= argc_) {
      std::fprintf(stderr, "%s: %s needs a value\n", program_, flag_.c_str());
      stop();
    }
    return argv_[++i_];
  }

  /// The argument after the flag as a number >= min.
  double number(double min) {
    const std::string v = value();
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (end == v.c_str() || *end != '\0' || !(x >= min)) {
      std::fprintf(stderr, "%s: %s: expected a number >= %g, got '%s'\n", program_, flag_.c_str(), min,
                   v.c_str());
      stop();
    }
    return x;
  }

 private:
  const char* program_;
  int argc_;
  char** argv_;
  void (*usage_)(int);
  int i_ = 0;
  [[noreturn]] void stop() {
    usage_(1);
    std::exit(1);  // usage does not return; this keeps [[noreturn]] true if it ever did
  }
  std::string flag_;
};

}  // namespace lucent::bench
