# Tests for lucent_geometry: loading (mesh files, scene files, mirrors), generators, validation, mesh topology.
lucent_test(lucent_geometry_tests
  SOURCES
    test_mesh_io.cpp
    test_gltf.cpp
    test_scene_json.cpp
    test_mirrors.cpp
    test_generators.cpp
    test_validate.cpp
    test_mesh_topology.cpp
  LIBS lucent_geometry)
