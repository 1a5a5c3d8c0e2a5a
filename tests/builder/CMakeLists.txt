# Tests of lucent_build: the builder, its kernels and convex shells, the exact order checker, and the
# robustness suite (lucent_test(), see tests/CMakeLists.txt).
lucent_test(bsp_build_test SOURCES bsp_build_test.cpp LIBS lucent_build)
lucent_test(bsp_stability_test SOURCES bsp_stability_test.cpp LIBS lucent_build)
lucent_test(convex_shell_test SOURCES convex_shell_test.cpp LIBS lucent_build)
lucent_test(kernel_test SOURCES kernel_test.cpp LIBS lucent_build)
lucent_test(deep_tree_test SOURCES deep_tree_test.cpp LIBS lucent_build)
# The exact kernel itself (an internal header of builder/src).
lucent_test(exact_kernel_test SOURCES exact_kernel_test.cpp LIBS lucent_build lucent_runtime_internal)
target_include_directories(exact_kernel_test PRIVATE ${PROJECT_SOURCE_DIR}/builder/src)

lucent_test(order_check_test SOURCES order_check_test.cpp LIBS lucent_build)

# The robustness suite, the pass/fail part: every kernel on one small case of each class
# (tests/support/robustness_cases.cpp, shared with bench/robustness_bench).
lucent_test(kernel_robustness_test SOURCES kernel_robustness_test.cpp LIBS lucent_robustness_cases)
lucent_test(split_budget_test SOURCES split_budget_test.cpp LIBS lucent_build)

# The splitter's floating-point side tests (an internal header of builder/src).
lucent_test(float_scoring_test SOURCES float_scoring_test.cpp LIBS lucent_build lucent_runtime_internal)
target_include_directories(float_scoring_test PRIVATE ${PROJECT_SOURCE_DIR}/builder/src)
