# Renderer tests (OSMesa, 64x64 to 256x256 images). LeakSanitizer: see design.md (suppress libOSMesa).
lucent_test(render_test SOURCES render_test.cpp LIBS lucent_render)
