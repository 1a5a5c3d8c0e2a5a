// Internal: the builder of the inexact kernels (`--kernel filtered|double`), a classic BSP builder over
// polygons with double coordinates. build_bsp() dispatches to it; see rounded_build.cpp.
#pragma once

#include "lucent/build.hpp"

namespace lucent::detail {

/// build_bsp for options.kernel Filtered or Double. Throws BuildError.
BuildResult build_bsp_rounded(const Scene& scene, const BuildOptions& options);

}  // namespace lucent::detail
