# Renderer tests (OSMesa, 16x16 to 256x256 images).
lucent_test(render_test SOURCES render_test.cpp LIBS lucent_render)
# BSP against peeling on generated scenes and the meshes of data/meshes (needs the builder).
lucent_test(bsp_compare_test SOURCES bsp_compare_test.cpp LIBS lucent_render lucent_build)
# The methods against the CPU ray-cast reference (generated scenes, hand-built stacks).
lucent_test(methods_test SOURCES methods_test.cpp LIBS lucent_render lucent_build)
# glTF materials: MASK cut-offs and FlightHelmet from glTF against its OBJ (needs flat_model).
lucent_test(gltf_render_test SOURCES gltf_render_test.cpp LIBS lucent_render lucent_build)
# Planar mirrors: each step of the stencil recipe, the mirrored eye's order, against the ray cast.
lucent_test(mirror_test SOURCES mirror_test.cpp LIBS lucent_render lucent_build)
