// order_kernels.hpp — which SIMD variant BackToFrontOrder's first pass runs, and how its second pass
// prefetches (traversal.cpp).
//
// All variants give the same side decisions and the same orders; a call uses the fastest one this
// processor runs. Tests choose each supported one in turn to check that they agree.
#pragma once

#include <cstdint>

namespace lucent::detail {

enum class OrderKernel { Scalar, Avx2 };

bool order_kernel_supported(OrderKernel kernel);
/// The variant in use (the fastest supported, unless use_order_kernel chose another).
OrderKernel order_kernel();
/// For tests: makes every later call in this process use `kernel`. Throws std::invalid_argument when
/// this processor does not run it. Not thread-safe against concurrent orders.
void use_order_kernel(OrderKernel kernel);
const char* order_kernel_name(OrderKernel kernel);

/// For tests and benchmarks: orders prepared after this call prefetch the output ranges of subtrees of
/// at most `triangles` triangles (see kPrefetchTriangles in traversal.cpp; 0: no prefetching). Only
/// the speed changes, never the order. Not thread-safe against concurrent preparations.
void use_prefetch_limit(uint32_t triangles);
uint32_t default_prefetch_limit();

}  // namespace lucent::detail
