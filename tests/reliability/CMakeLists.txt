# Reliability: fuzz corpus regressions in the normal build, and size limits on hostile input.
lucent_test(corpus_regression_test SOURCES corpus_regression_test.cpp
  LIBS lucent_build nlohmann_json::nlohmann_json)
lucent_test(limits_test SOURCES limits_test.cpp LIBS lucent_geometry)
lucent_test(data_path_test SOURCES data_path_test.cpp)
