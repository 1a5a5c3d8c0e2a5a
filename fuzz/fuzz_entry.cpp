// fuzz/fuzz_entry.cpp — the libFuzzer entry point, compiled once per target with LUCENT_FUZZ_RUN set to
// one of the run_* functions of fuzz_targets.hpp. A wrong result traps; an unexpected exception escapes,
// which libFuzzer reports as a crash too.
#include <cstdio>

#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    lucent::fuzz::LUCENT_FUZZ_RUN(data, size);
  } catch (const lucent::fuzz::OracleFailure& e) {
    std::fprintf(stderr, "oracle failure: %s\n", e.what());
    __builtin_trap();
  }
  return 0;
}
