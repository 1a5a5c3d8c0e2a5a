include(GoogleTest)

# lucent_test(NAME SOURCES... LIBS libs...): one GoogleTest executable, tests discovered by CTest.
# Tests run from the repository root so that ../shared/... and data/... resolve.
function(lucent_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    LUCENT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LUCENT_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "LUCENT_EXE=$<TARGET_FILE:lucent>")
endfunction()

add_subdirectory(geometry)
add_subdirectory(sorting)
add_subdirectory(render)
add_subdirectory(cli)

# The builder's suite (owned with sorting/src/bsp_build.cpp and the files bsp_builder.hpp names).
lucent_test(bsp_build_test SOURCES sorting/bsp_build_test.cpp LIBS lucent_build)
lucent_test(bsp_stability_test SOURCES sorting/bsp_stability_test.cpp LIBS lucent_build)
lucent_test(convex_shell_test SOURCES sorting/convex_shell_test.cpp LIBS lucent_build)
lucent_test(kernel_test SOURCES sorting/kernel_test.cpp LIBS lucent_build)
lucent_test(deep_tree_test SOURCES sorting/deep_tree_test.cpp LIBS lucent_build)
# The exact kernel itself (an internal header of sorting/src).
lucent_test(exact_kernel_test SOURCES sorting/exact_kernel_test.cpp LIBS lucent_build)
target_include_directories(exact_kernel_test PRIVATE ${PROJECT_SOURCE_DIR}/sorting/src)
lucent_test(huge_pages_test SOURCES sorting/huge_pages_test.cpp)
target_include_directories(huge_pages_test PRIVATE ${PROJECT_SOURCE_DIR}/sorting/src)

# Issue 5: fuzz corpus regressions and input size limits.
add_subdirectory(reliability)
