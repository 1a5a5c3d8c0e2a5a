# tests for geometry: lucent_test(...) calls, see tests/CMakeLists.txt
