# orbit: lucent_gl drawing an orbit around a model into an OSMesa context, written as PNG frames and a
# contact sheet; built against an installed lucent package.
#   cmake -S examples/orbit -B build-orbit -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build-orbit
cmake_minimum_required(VERSION 3.20)
project(orbit LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(lucent REQUIRED)
find_package(PNG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
add_executable(orbit orbit.cpp)
target_link_libraries(orbit PRIVATE lucent::gl PkgConfig::OSMESA PNG::PNG)
