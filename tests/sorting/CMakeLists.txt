# tests for sorting: lucent_test(...) calls, see tests/CMakeLists.txt
