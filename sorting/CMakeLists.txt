# lucent_runtime: .lbsp reader/writer, traversal, baseline sorts. Plain C++17: it must never link CGAL,
# OpenMesh, GMP or GL (tests/sorting/runtime_deps_test enforces it).
add_library(lucent_runtime
  src/lbsp_io.cpp
  src/traversal.cpp
  src/robust_orient3d.cpp
  src/baseline_sort.cpp
)
target_include_directories(lucent_runtime PUBLIC include)

# lucent_build: the exact BSP builder and the exact order checker (CGAL, via lucent_geometry).
add_library(lucent_build
  src/bsp_build.cpp
  src/bsp_splitter.cpp
  src/convex_shells.cpp
  src/bsp_output.cpp
  src/rounded_build.cpp
  src/exact_kernel.cpp
  src/model_assembly.cpp
  src/order_check.cpp
)
target_include_directories(lucent_build PUBLIC include)
target_link_libraries(lucent_build PUBLIC lucent_runtime lucent_geometry PRIVATE CGAL::CGAL TBB::tbb)
