// placeholder until the builder lands
#include "lucent/build.hpp"
namespace lucent {
BuildResult build_bsp(const Scene&, const BuildOptions&) { throw BuildError("build_bsp: not built yet"); }
}  // namespace lucent
