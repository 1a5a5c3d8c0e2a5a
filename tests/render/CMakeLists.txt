# tests for render: lucent_test(...) calls, see tests/CMakeLists.txt
