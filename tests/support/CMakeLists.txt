# Support shared by the tests and the benchmarks (added by the top level when either is built).

# LUCENT_DATA_DIR: where tests and benchmarks read data files (meshes/, scenes/); the environment
# variable of the same name overrides it at run time (data.hpp).
set(LUCENT_DATA_DIR "${PROJECT_SOURCE_DIR}/data" CACHE PATH "Folder of the test and benchmark data")

# Header-only: data.hpp, invariants.hpp, scenes.hpp (included as "support/NAME.hpp").
add_library(lucent_test_support INTERFACE)
target_include_directories(lucent_test_support INTERFACE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(lucent_test_support INTERFACE LUCENT_DATA_DIR="${LUCENT_DATA_DIR}")

# Fork, limits and wait of a child process, for the harnesses that run one case per child.
add_library(lucent_child_process STATIC child_process.cpp)
target_include_directories(lucent_child_process PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# The robustness suite's cases and measurements, shared by tests/builder/kernel_robustness_test and
# bench/robustness_bench.
add_library(lucent_robustness_cases STATIC robustness_cases.cpp)
target_include_directories(lucent_robustness_cases PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lucent_robustness_cases
  PUBLIC lucent_build lucent_render lucent_geometry lucent_child_process lucent_test_support)
