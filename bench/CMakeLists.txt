# Benchmarks: built by the normal build (scripts/test), run in full by scripts/bench (see README).
# Each prints one line per case and writes CSV; speed claims are ratios within one run.

# The robustness sweep: every case x kernel in its own child; CSV and docs/robustness.md (scripts/robustness).
add_executable(lucent_robustness_bench robustness_bench.cpp)
target_link_libraries(lucent_robustness_bench PRIVATE lucent_robustness_cases)

# The build harness: one child process per case, so peak RSS is per case.
add_executable(lucent_build_bench build_bench.cpp)
target_link_libraries(lucent_build_bench PRIVATE lucent_build lucent_geometry lucent_child_process lucent_test_support)

# Order emission (BSP traversal) against memcpy and a per-frame std::sort, in the same run.
add_executable(lucent_order_bench order_bench.cpp)
target_link_libraries(lucent_order_bench PRIVATE lucent_runtime lucent_build lucent_geometry benchmark::benchmark)
target_link_libraries(lucent_order_bench PRIVATE lucent_runtime_internal)  # order_kernels.hpp

# CI smoke: each runs briefly from the repository root (meshes from LUCENT_DATA_DIR), output to the
# build folder so that a test run leaves out/ alone. The build harness's CSV files start afresh each
# run (a file whose header has other columns is refused: bench_build_csv_old_header).
set(LUCENT_SMOKE_DIR ${PROJECT_BINARY_DIR}/bench-smoke)
add_test(NAME bench_smoke_csv_setup
  COMMAND ${CMAKE_COMMAND} -E rm -f ${LUCENT_SMOKE_DIR}/build.csv ${LUCENT_SMOKE_DIR}/build-tries.csv
          ${LUCENT_SMOKE_DIR}/build-presets.csv ${LUCENT_SMOKE_DIR}/build-threads.csv)
add_test(NAME bench_old_header_setup
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/testdata/build-csv-old-header.csv
          ${LUCENT_SMOKE_DIR}/old-header.csv)
set_tests_properties(bench_smoke_csv_setup PROPERTIES FIXTURES_SETUP bench_csv)
set_tests_properties(bench_old_header_setup PROPERTIES FIXTURES_SETUP bench_old_csv)
add_test(NAME bench_smoke_build
  COMMAND lucent_build_bench --quick --csv ${LUCENT_SMOKE_DIR}/build.csv
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_test(NAME bench_smoke_build_tries
  COMMAND lucent_build_bench --filter pig --tries 2 --csv ${LUCENT_SMOKE_DIR}/build-tries.csv
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
# Every preset on the smallest mesh; and the smallest scaling case with 1 and 2 threads, which fails
# (exit 3) if the two .lbsp files differ.
add_test(NAME bench_smoke_build_presets
  COMMAND lucent_build_bench --presets --filter tetra --csv ${LUCENT_SMOKE_DIR}/build-presets.csv
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_test(NAME bench_smoke_build_threads
  COMMAND lucent_build_bench --filter knot-1k --compare-threads 2 --csv ${LUCENT_SMOKE_DIR}/build-threads.csv
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(bench_smoke_build bench_smoke_build_tries bench_smoke_build_presets bench_smoke_build_threads
  PROPERTIES FIXTURES_REQUIRED bench_csv TIMEOUT 60 LABELS bench)
# The old header (before the tries columns): refused, nothing appended. PASS_REGULAR_EXPRESSION ignores
# the exit status, so the message is what is checked.
add_test(NAME bench_build_csv_old_header
  COMMAND lucent_build_bench --quick --filter tetra --csv ${LUCENT_SMOKE_DIR}/old-header.csv
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(bench_build_csv_old_header PROPERTIES FIXTURES_REQUIRED bench_old_csv
  PASS_REGULAR_EXPRESSION "old-header.csv: its header is not this harness's" LABELS bench TIMEOUT 60)
add_test(NAME bench_smoke_order
  COMMAND lucent_order_bench --benchmark_min_time=0.01 --benchmark_filter=^synthetic-1k/
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(bench_smoke_build bench_smoke_build_tries bench_smoke_order PROPERTIES TIMEOUT 60 LABELS bench)
# The robustness sweep on one scale's small cases, report not written (the full sweep writes docs/robustness.md).
add_test(NAME bench_smoke_robustness
  COMMAND lucent_robustness_bench --quick --filter scale-1/ --csv ${PROJECT_BINARY_DIR}/bench-smoke/robustness.csv
          --report -
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(bench_smoke_robustness PROPERTIES TIMEOUT 60 LABELS bench)

# The frame-to-frame index buffer (OrderUpdate) against a full order and a full upload, on an orbit and
# a walk (docs/performance.md). Its smoke run: pig only, 31 frames; it fails if the buffers ever differ.
add_executable(lucent_frame_update_bench frame_update_bench.cpp)
target_link_libraries(lucent_frame_update_bench PRIVATE lucent_runtime lucent_build lucent_geometry lucent_test_support)
add_test(NAME bench_smoke_frame_update
  COMMAND lucent_frame_update_bench --quick --repeat 1 --csv ${LUCENT_SMOKE_DIR}/frame_update.csv
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(bench_smoke_frame_update PROPERTIES TIMEOUT 60 LABELS bench FIXTURES_REQUIRED bench_csv)
