# tests for sorting: lucent_test(...) calls, see tests/CMakeLists.txt

# ---- exact order checker (sorting/src/order_check.cpp) ---------------------------------------------
lucent_test(order_check_test SOURCES order_check_test.cpp LIBS lucent_build)
# ---- end of exact order checker tests -------------------------------------------------------------------
