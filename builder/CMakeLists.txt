# lucent_build: the exact BSP builder and the exact order checker (CGAL). Its public header is
# include/lucent/build.hpp; everything in src/ is private to it.
add_library(lucent_build
  src/bsp_build.cpp
  src/bsp_splitter.cpp
  src/convex_shells.cpp
  src/bsp_output.cpp
  src/rounded_build.cpp
  src/exact_kernel.cpp
  src/float_scoring.cpp
  src/model_assembly.cpp
  src/order_check.cpp
  src/quality_presets.cpp
)
target_include_directories(lucent_build PUBLIC include)
target_link_libraries(lucent_build
  PUBLIC lucent_runtime lucent_geometry
  PRIVATE lucent_runtime_internal CGAL::CGAL TBB::tbb)
