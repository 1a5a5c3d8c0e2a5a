# embed_order: the README's embedding example, built against an installed lucent package.
#   cmake -S examples/embed_order -B build-embed -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build-embed
cmake_minimum_required(VERSION 3.20)
project(embed_order LANGUAGES CXX)
find_package(lucent REQUIRED)
add_executable(embed_order embed_order.cpp)
target_link_libraries(embed_order PRIVATE lucent::runtime)
