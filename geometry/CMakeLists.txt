# lucent_geometry: scene model, loading (OpenMesh, JSON), validation, generators, and the exact kernel
# (CGAL). CGAL is confined to exact_kernel.cpp; OpenMesh to mesh_io.cpp.
add_library(lucent_geometry
  src/mesh_io.cpp
  src/obj_reader.cpp
  src/off_reader.cpp
  src/ply_reader.cpp
  src/mesh_ops.cpp
  src/scene_json.cpp
  src/generators.cpp
  src/validate.cpp
  src/exact_kernel.cpp
)
target_include_directories(lucent_geometry
  PUBLIC include
  # internal headers shared with lucent_build only (exact kernel); not part of the public API
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/internal>)
target_link_libraries(lucent_geometry
  PUBLIC glm::glm
  PRIVATE OpenMeshCore nlohmann_json::nlohmann_json CGAL::CGAL)
