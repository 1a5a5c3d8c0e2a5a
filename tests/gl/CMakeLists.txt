# lucent_gl in an OSMesa context of the test's own (GL 3.3 core) and an EGL surfaceless OpenGL ES 3.0 one,
# against lucent_render's sorted draw of the same scene and camera (the projection from
# render/src/frame.hpp, internal to the renderer).
lucent_test(gl_test SOURCES gl_test.cpp LIBS lucent_gl lucent_render lucent_build ${CMAKE_DL_LIBS})
target_include_directories(gl_test PRIVATE ${PROJECT_SOURCE_DIR}/render/src ${OSMESA_INCLUDE_DIRS})
