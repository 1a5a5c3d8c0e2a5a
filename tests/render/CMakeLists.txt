# Renderer tests (OSMesa, 16x16 to 256x256 images). lsan_suppressions.cpp silences libOSMesa's own leak.
lucent_test(render_test SOURCES render_test.cpp lsan_suppressions.cpp LIBS lucent_render)
# BSP against peeling on generated scenes and ../shared/data/meshes (needs the builder).
lucent_test(bsp_compare_test SOURCES bsp_compare_test.cpp lsan_suppressions.cpp LIBS lucent_render lucent_build)
