# The `lucent` command, built at build/lucent. CLI11 is confined to main.cpp (it is slow to compile).
add_executable(lucent main.cpp)
target_link_libraries(lucent PRIVATE lucent_build lucent_render CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(lucent PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
