# lucent_runtime configures on its own too (cmake -S runtime): it needs nothing but a C++17 compiler.
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.20)
  project(lucent_runtime VERSION 0.1.0 LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    add_compile_options(-Wall -Wextra -Wshadow -ffp-contract=off)
  endif()
endif()

# lucent_runtime: .lbsp reader/writer, traversal, baseline sorts, atomic file writing. Plain C++17: it
# must never link CGAL, OpenMesh, GMP or GL (tests/runtime/runtime_deps_test enforces it). Its public
# headers are include/lucent/runtime.hpp and include/lucent/atomic_file.hpp; the operating-system calls
# are in src/platform.cpp (POSIX, with a plain C++17 fallback).
add_library(lucent_runtime
  src/atomic_file.cpp
  src/platform.cpp
  src/lbsp_io.cpp
  src/traversal.cpp
  src/robust_orient3d.cpp
  src/baseline_sort.cpp
  src/scene_order.cpp src/order_update.cpp
)
target_include_directories(lucent_runtime
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE internal)

# The runtime's internal headers (robust_orient3d.hpp, huge_pages.hpp, order_kernels.hpp, platform.hpp), for the
# builder, the tests and the benchmarks inside this repository only; never installed.
add_library(lucent_runtime_internal INTERFACE)
target_include_directories(lucent_runtime_internal INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/internal>)
target_link_libraries(lucent_runtime_internal INTERFACE lucent_runtime)
