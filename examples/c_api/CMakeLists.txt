# c_api: the C API (lucent/runtime.h) from a C program, built against an installed lucent package and
# linked to the shared library.
#   cmake -S examples/c_api -B build-c-api -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build-c-api
cmake_minimum_required(VERSION 3.20)
project(c_api LANGUAGES C)
find_package(lucent REQUIRED)
add_executable(c_api c_api.c)
set_target_properties(c_api PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_link_libraries(c_api PRIVATE lucent::runtime_shared)
