# End-to-end tests of the `lucent` executable (path in LUCENT_EXE, set by lucent_test()).
lucent_test(cli_test SOURCES cli_test.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(cli_test lucent)
