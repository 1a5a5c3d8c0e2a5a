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

# lucent_runtime: .lbsp reader/writer, traversal, baseline sorts, atomic file writing, and the C API.
# Plain C++17: it must never link CGAL, OpenMesh, GMP or GL (tests/runtime/runtime_deps_test enforces
# it, for both libraries). Its public headers are include/lucent/runtime.hpp, runtime.h (C) and
# atomic_file.hpp; the operating-system calls are in src/platform.cpp (POSIX, with a plain C++17
# fallback).
#
# The sources are compiled once (position-independent) into two libraries with the same file name:
# lucent_runtime, static (liblucent_runtime.a, what the rest of this repository links), and
# lucent_runtime_shared (liblucent_runtime.so). Installed, they are lucent::runtime and
# lucent::runtime_shared (docs/architecture.md, "The package").
add_library(lucent_runtime_objects OBJECT
  src/atomic_file.cpp
  src/platform.cpp
  src/lbsp_io.cpp
  src/traversal.cpp
  src/robust_orient3d.cpp
  src/baseline_sort.cpp
  src/c_api.cpp
  src/scene_order.cpp
  src/order_update.cpp
)
set_target_properties(lucent_runtime_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(lucent_runtime_objects
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE internal)
target_compile_definitions(lucent_runtime_objects PRIVATE LUCENT_VERSION_STRING="${PROJECT_VERSION}")

include(GNUInstallDirs)
foreach(kind IN ITEMS static shared)
  if(kind STREQUAL "static")
    set(target lucent_runtime)
    add_library(${target} STATIC $<TARGET_OBJECTS:lucent_runtime_objects>)
    set_target_properties(${target} PROPERTIES EXPORT_NAME runtime)
  else()
    set(target lucent_runtime_shared)
    add_library(${target} SHARED $<TARGET_OBJECTS:lucent_runtime_objects>)
    set_target_properties(${target} PROPERTIES EXPORT_NAME runtime_shared OUTPUT_NAME lucent_runtime
      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  endif()
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_17)
endforeach()
add_library(lucent::runtime ALIAS lucent_runtime)
add_library(lucent::runtime_shared ALIAS lucent_runtime_shared)

# The package: headers, both libraries, lucentTargets.cmake (the export set lucentTargets, which other
# folders of this repository may add targets to), lucentConfig.cmake, lucentConfigVersion.cmake and
# lucent.pc. `cmake --install <build> --prefix <folder>`.
install(TARGETS lucent_runtime lucent_runtime_shared EXPORT lucentTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# Every public header (runtime.hpp includes scene_order.hpp, so one left out breaks the package).
install(DIRECTORY include/lucent DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(LUCENT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/lucent)
install(EXPORT lucentTargets NAMESPACE lucent:: DESTINATION ${LUCENT_CMAKE_DIR})
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/lucentConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/lucentConfig.cmake
  INSTALL_DESTINATION ${LUCENT_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lucentConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lucentConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/lucentConfigVersion.cmake
  DESTINATION ${LUCENT_CMAKE_DIR})
# lucent.pc names its prefix relative to its own folder, so an installation can be moved.
file(RELATIVE_PATH LUCENT_PC_PREFIX "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
string(REGEX REPLACE "/$" "" LUCENT_PC_PREFIX "${LUCENT_PC_PREFIX}")
configure_file(cmake/lucent.pc.in ${CMAKE_CURRENT_BINARY_DIR}/lucent.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lucent.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# The runtime's internal headers (robust_orient3d.hpp, huge_pages.hpp, order_kernels.hpp, platform.hpp), for the
# builder, the tests and the benchmarks inside this repository only; never installed.
add_library(lucent_runtime_internal INTERFACE)
target_include_directories(lucent_runtime_internal INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/internal>)
target_link_libraries(lucent_runtime_internal INTERFACE lucent_runtime)
