#include "rounded_build.hpp"

namespace lucent::detail {

BuildResult build_bsp_rounded(const Scene& scene, const BuildOptions&) {
  throw BuildError(scene.source + ": kernel not implemented yet");
}

}  // namespace lucent::detail
