// Replacement global operator new/delete that count this thread's allocations while enabled, so tests
// can prove "no allocation in steady state" and "no allocation from an unvalidated count".
#include "runtime_alloc_counter.hpp"

#include <cstdlib>
#include <new>

namespace {
thread_local bool t_counting = false;
thread_local std::size_t t_count = 0;
thread_local std::size_t t_largest = 0;
}  // namespace

void* operator new(std::size_t size) {
  if (t_counting) {
    ++t_count;
    if (size > t_largest) t_largest = size;
  }
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace lucent::test {

CountAllocations::CountAllocations() {
  t_count = 0;
  t_largest = 0;
  t_counting = true;
}
CountAllocations::~CountAllocations() {
  t_counting = false;
}
std::size_t CountAllocations::count() const {
  return t_count;
}
std::size_t CountAllocations::largest() const {
  return t_largest;
}

}  // namespace lucent::test
