# End-to-end tests of the `lucent` executable (path in LUCENT_EXE, set by lucent_test()).
lucent_test(cli_test SOURCES cli_test.cpp LIBS nlohmann_json::nlohmann_json lucent_build)
add_dependencies(cli_test lucent)

# ---- SIGKILL during `lucent build` (atomic output) and determinism across processes --------
lucent_test(cli_kill_test SOURCES kill_test.cpp)
add_dependencies(cli_kill_test lucent)
lucent_test(cli_determinism_test SOURCES determinism_test.cpp)
add_dependencies(cli_determinism_test lucent)

# ---- docs/cli.md lists every option of every command's --help, and no other ------------------
lucent_test(cli_docs_test SOURCES cli_docs_test.cpp)
add_dependencies(cli_docs_test lucent)

# ---- glTF: export read back, --strict, bad glTF input ----------------------------------------
lucent_test(cli_gltf_test SOURCES gltf_cli_test.cpp LIBS lucent_geometry lucent_runtime)
add_dependencies(cli_gltf_test lucent)

# ---- lucent study: rows, errors against the ray cast, tables, the Pareto front, scripts/study-plot ---
lucent_test(cli_study_test SOURCES study_test.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(cli_study_test lucent)
