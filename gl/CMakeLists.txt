# lucent_gl: draws a BspModel in the caller's GL 3.3 core / ES 3.0 context (lucent/gl.hpp). It links
# lucent_runtime only: the GL entry points come from the caller's loader, so no GL library is linked,
# and only the Khronos header GL/glcorearb.h (types and constants) is used, privately.
add_library(lucent_gl STATIC src/gl_model.cpp)
set_target_properties(lucent_gl PROPERTIES EXPORT_NAME gl POSITION_INDEPENDENT_CODE ON)
target_include_directories(lucent_gl PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lucent_gl PUBLIC lucent_runtime)
add_library(lucent::gl ALIAS lucent_gl)

include(GNUInstallDirs)
install(TARGETS lucent_gl EXPORT lucentTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES include/lucent/gl.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lucent)
