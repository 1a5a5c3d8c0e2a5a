# libFuzzer targets (clang only; scripts/fuzz configures build-fuzz with clang, LUCENT_FUZZ and
# LUCENT_SANITIZE). Each target is fuzz_entry.cpp bound to one run_* function of fuzz_targets.hpp.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "LUCENT_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()

foreach(target lbsp scene_json mesh gltf build)
  add_executable(fuzz_${target} fuzz_entry.cpp)
  target_compile_definitions(fuzz_${target} PRIVATE LUCENT_FUZZ_RUN=run_${target})
  target_link_libraries(fuzz_${target} PRIVATE lucent_build nlohmann_json::nlohmann_json)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endforeach()

# Seeds for fuzz_lbsp in the current file format (scripts/fuzz runs it). A plain program, no libFuzzer.
add_executable(make_lbsp_seeds make_lbsp_seeds.cpp)
target_link_libraries(make_lbsp_seeds PRIVATE lucent_build)
set_target_properties(make_lbsp_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
