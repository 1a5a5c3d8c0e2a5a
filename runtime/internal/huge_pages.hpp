// Internal: transparent huge pages for the builder's big arrays.
//
// Why: a build of 10^6 triangles touches about 700 MB of fresh memory, and with 4 KiB pages that is a
// page fault per 4 KiB. On the project's virtual machines a fault costs microseconds, and faults were a
// fifth of a 10^6-triangle build (perf: pvm_irq_enable under exc_page_fault). Linux backs memory that is
// marked MADV_HUGEPAGE with 2 MiB pages where transparent huge pages are enabled as "madvise" (Debian's
// default) or "always": one fault per 2 MiB. Elsewhere the advice is ignored and nothing changes. The
// system calls (mmap, madvise) are in platform.hpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <new>
#include <vector>

#include "platform.hpp"

namespace lucent::detail {

/// Buffers of at least this many bytes get huge pages; smaller ones come from operator new. Under
/// AddressSanitizer every buffer comes from operator new, so that it checks them all.
#if defined(__SANITIZE_ADDRESS__)
#define LUCENT_HUGE_PAGES_OFF 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define LUCENT_HUGE_PAGES_OFF 1
#endif
#endif
#ifdef LUCENT_HUGE_PAGES_OFF
constexpr std::size_t kHugePageMinBytes = std::size_t(-1);
#else
constexpr std::size_t kHugePageMinBytes = std::size_t(4) << 20;
#endif
constexpr std::size_t kHugePage = std::size_t(2) << 20;

/// Marks the 2 MiB-aligned inside of [p, p + bytes) for huge pages, before it is first touched (a page
/// already faulted in stays small until the kernel's background merging). For memory the caller cannot
/// allocate itself, such as a std::vector's after reserve(). Does nothing for small ranges.
inline void advise_huge_pages(const void* p, std::size_t bytes) {
  if (bytes < kHugePageMinBytes) return;
  const auto begin = (reinterpret_cast<std::uintptr_t>(p) + kHugePage - 1) & ~(kHugePage - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kHugePage - 1);
  if (end > begin) platform::advise_huge_pages(reinterpret_cast<void*>(begin), end - begin);
}

/// v.reserve(n), with the new storage advised for huge pages (a std::vector whose type is not ours).
template <class Vector>
void reserve_huge(Vector& v, std::size_t n) {
  v.reserve(n);
  advise_huge_pages(v.data(), v.capacity() * sizeof(typename Vector::value_type));
}

/// A std::allocator that maps big blocks itself, 2 MiB-aligned and advised for huge pages. Every
/// growth of a vector that uses it is advised too, which reserve() and advise_huge_pages cannot do.
template <class T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) {}

  static std::size_t mapped_bytes(std::size_t n) {
    return (n * sizeof(T) + kHugePage - 1) & ~(kHugePage - 1);
  }

  T* allocate(std::size_t n) {
    if (n > std::size_t(-1) / sizeof(T)) throw std::bad_array_new_length();
    if (n * sizeof(T) < kHugePageMinBytes) return static_cast<T*>(::operator new(n * sizeof(T)));
    const std::size_t bytes = mapped_bytes(n);
    void* p = platform::map_aligned(bytes, kHugePage);
    if (!p) throw std::bad_alloc();
    advise_huge_pages(p, bytes);
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    if (n * sizeof(T) < kHugePageMinBytes)
      ::operator delete(p);
    else
      platform::unmap_aligned(p, mapped_bytes(n), kHugePage);
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const {
    return true;
  }
  template <class U>
  bool operator!=(const HugePageAllocator<U>&) const {
    return false;
  }
};

/// A vector for the builder's arrays of up to hundreds of megabytes.
template <class T>
using BigVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace lucent::detail
