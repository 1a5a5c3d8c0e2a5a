# lucent_render: OSMesa context, draw passes, depth peeling, image metrics, PNG. GL/osmesa.h stays in
# gl_context.cpp.
add_library(lucent_render
  src/gl_context.cpp
)
target_include_directories(lucent_render PUBLIC include)
target_link_libraries(lucent_render PUBLIC lucent_runtime lucent_geometry PRIVATE PkgConfig::OSMESA PNG::PNG)
