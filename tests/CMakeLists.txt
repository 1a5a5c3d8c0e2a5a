include(GoogleTest)

# lucent_test(NAME SOURCES... LIBS libs...): one GoogleTest executable, tests discovered by CTest.
# Tests run from the repository root; data files are found through support/data.hpp (LUCENT_DATA_DIR).
function(lucent_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} lucent_test_support GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    LUCENT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LUCENT_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "LUCENT_EXE=$<TARGET_FILE:lucent>")
endfunction()

add_subdirectory(geometry)
add_subdirectory(runtime)
add_subdirectory(builder)
add_subdirectory(render)
add_subdirectory(gl)
add_subdirectory(cli)
add_subdirectory(reliability)
