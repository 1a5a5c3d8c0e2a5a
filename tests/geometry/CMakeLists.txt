# Tests for lucent_geometry: loading (mesh files, scene files), generators, validation.
lucent_test(lucent_geometry_tests
  SOURCES
    test_mesh_io.cpp
    test_scene_json.cpp
    test_generators.cpp
    test_validate.cpp
  LIBS lucent_geometry)
