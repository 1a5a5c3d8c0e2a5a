# The `lucent` command, built at build/lucent. CLI11 is confined to options.cpp (it is slow to
# compile), which parses the command line into the argument structs of commands.hpp; the commands
# themselves live in the other files.
add_executable(lucent
  main.cpp
  options.cpp
  commands.cpp
  render_commands.cpp
  study_command.cpp
  input.cpp
  mesh_writer.cpp
  gltf_writer.cpp
  output_file.cpp
)
target_link_libraries(lucent PRIVATE lucent_build lucent_render CLI11::CLI11 nlohmann_json::nlohmann_json
  TinyGLTF::TinyGLTF)
target_compile_definitions(lucent PRIVATE LUCENT_VERSION="${PROJECT_VERSION}")
set_target_properties(lucent PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
