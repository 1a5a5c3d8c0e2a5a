# tests for cli: lucent_test(...) calls, see tests/CMakeLists.txt
