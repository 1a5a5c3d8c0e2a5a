// Counts heap allocations made by this thread while a CountAllocations is alive. The test binary
// replaces the global operator new (runtime_alloc_counter.cpp) to do it; nothing else changes.
#pragma once

#include <cstddef>

namespace lucent::test {

class CountAllocations {
 public:
  CountAllocations();
  ~CountAllocations();
  CountAllocations(const CountAllocations&) = delete;
  CountAllocations& operator=(const CountAllocations&) = delete;

  std::size_t count() const;    ///< operator new calls so far
  std::size_t largest() const;  ///< largest single request, in bytes
};

}  // namespace lucent::test
