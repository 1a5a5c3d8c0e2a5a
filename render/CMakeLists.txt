# lucent_render: OSMesa context, draw passes, depth peeling, the other OIT methods, the CPU ray-cast
# reference, image metrics, PNG, comparisons. CGAL (the AABB tree) and TBB stay in ray_cast.cpp.
# GL/osmesa.h stays in gl_context.cpp; the other files call GL through gl_functions.hpp.
add_library(lucent_render
  src/gl_context.cpp
  src/renderer.cpp
  src/camera.cpp
  src/draw_passes.cpp
  src/depth_peel.cpp
  src/front_to_back_peel.cpp
  src/dual_depth_peel.cpp
  src/abuffer.cpp
  src/weighted_blended_oit.cpp
  src/planar_mirror.cpp
  src/ray_cast.cpp
  src/depth_complexity.cpp
  src/coverage.cpp
  src/image_metrics.cpp
  src/png_io.cpp
  src/contact_sheet.cpp
  src/compare.cpp
)
target_include_directories(lucent_render PUBLIC include)
# OSMesa's headers only: gl_context.cpp opens libOSMesa at run time (why: there).
target_include_directories(lucent_render PRIVATE ${OSMESA_INCLUDE_DIRS})
target_link_libraries(lucent_render PUBLIC lucent_runtime lucent_geometry PRIVATE PNG::PNG CGAL::CGAL TBB::tbb ${CMAKE_DL_LIBS})
if(LUCENT_SANITIZE)
  # libOSMesa leaks on purpose; every program that links the renderer (tests, the CLI) gets the
  # LeakSanitizer suppression, compiled into the program itself so that the sanitizer runtime finds it.
  target_sources(lucent_render INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src/lsan_suppressions.cpp)
endif()
