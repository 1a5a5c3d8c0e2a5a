// order_kernels.hpp — which SIMD variant BackToFrontOrder's first pass runs (traversal.cpp).
//
// All variants give the same side decisions and the same orders; a call uses the fastest one this
// processor runs. Tests choose each supported one in turn to check that they agree.
#pragma once

namespace lucent::detail {

enum class OrderKernel { Scalar, Avx2 };

bool order_kernel_supported(OrderKernel kernel);
/// The variant in use (the fastest supported, unless use_order_kernel chose another).
OrderKernel order_kernel();
/// For tests: makes every later call in this process use `kernel`. Throws std::invalid_argument when
/// this processor does not run it. Not thread-safe against concurrent orders.
void use_order_kernel(OrderKernel kernel);
const char* order_kernel_name(OrderKernel kernel);

}  // namespace lucent::detail
