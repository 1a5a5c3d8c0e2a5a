# The `lucent` command, built at build/lucent. CLI11 is confined to main.cpp (it is slow to compile);
# the commands themselves live in the other files.
add_executable(lucent
  main.cpp
  commands.cpp
  render_commands.cpp
  input.cpp
  mesh_writer.cpp
  output_file.cpp
)
target_link_libraries(lucent PRIVATE lucent_build lucent_render CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(lucent PRIVATE LUCENT_VERSION="${PROJECT_VERSION}")
set_target_properties(lucent PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
