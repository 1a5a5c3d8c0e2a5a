# lucent_geometry: scene model, loading (OpenMesh, JSON), validation and generators. CGAL is confined to
# degenerate.cpp (one exact predicate); OpenMesh to mesh_io.cpp (STL)
# and mesh_topology.cpp (the halfedge mesh that validation checks connectivity with); tinygltf to
# gltf_reader.cpp (and the CLI's glTF writer).
add_library(lucent_geometry
  src/mesh_io.cpp
  src/mesh_topology.cpp
  src/gltf_reader.cpp
  src/obj_reader.cpp
  src/off_reader.cpp
  src/ply_reader.cpp
  src/mesh_ops.cpp
  src/scene_json.cpp
  src/generators.cpp
  src/validate.cpp
  src/degenerate.cpp
)
target_include_directories(lucent_geometry PUBLIC include)
target_link_libraries(lucent_geometry
  PUBLIC glm::glm
  PRIVATE OpenMeshCore nlohmann_json::nlohmann_json CGAL::CGAL TinyGLTF::TinyGLTF)
