# Tests of lucent_runtime: .lbsp I/O, atomic file writing, traversal, baseline orders, the predicate
# (lucent_test(), see tests/CMakeLists.txt).
# Linked to lucent_runtime only. runtime_alloc_counter.cpp replaces the global operator new of this
# binary to count allocations (steady-state traversal, decoding huge counts).
lucent_test(runtime_test
  SOURCES runtime_lbsp_io_test.cpp runtime_lbsp_write_test.cpp runtime_atomic_file_test.cpp
          runtime_traversal_test.cpp
          runtime_baseline_test.cpp runtime_orient3d_test.cpp runtime_prepared_order_test.cpp
          runtime_mapped_test.cpp runtime_alloc_counter.cpp
  LIBS lucent_runtime)
# runtime_orient3d_test.cpp tests the internal predicate header.
target_link_libraries(runtime_test PRIVATE lucent_runtime_internal)

# runtime_deps_test fails if lucent_runtime links CGAL, OpenMesh, GMP/MPFR or GL. It gets the built
# archive (checked with nm at run time) and the target's transitive link closure (computed when the
# whole project has been configured, so links added anywhere later are seen too).
lucent_test(runtime_deps_test SOURCES runtime_deps_test.cpp LIBS lucent_runtime)
target_compile_definitions(runtime_deps_test PRIVATE LUCENT_RUNTIME_ARCHIVE="$<TARGET_FILE:lucent_runtime>"
  LUCENT_RUNTIME_SHARED_LIBRARY="$<TARGET_FILE:lucent_runtime_shared>")

# Every item target `root` links, directly or through other targets: names, paths, flags, and
# generator expressions (kept as text).
function(lucent_link_closure root out_var)
  set(queue ${root})
  set(seen "")
  set(items "")
  while(queue)
    list(POP_FRONT queue target)
    get_target_property(aliased ${target} ALIASED_TARGET)
    if(aliased)
      set(target ${aliased})
    endif()
    if(target IN_LIST seen)
      continue()
    endif()
    list(APPEND seen ${target})
    get_target_property(imported ${target} IMPORTED)
    set(properties INTERFACE_LINK_LIBRARIES)
    if(imported)
      list(APPEND properties IMPORTED_LOCATION IMPORTED_LINK_INTERFACE_LIBRARIES)
      get_target_property(configs ${target} IMPORTED_CONFIGURATIONS)
      if(configs)
        foreach(config ${configs})
          list(APPEND properties IMPORTED_LOCATION_${config} IMPORTED_LINK_INTERFACE_LIBRARIES_${config})
        endforeach()
      endif()
    else()
      get_target_property(type ${target} TYPE)
      if(NOT type STREQUAL "INTERFACE_LIBRARY")
        list(APPEND properties LINK_LIBRARIES)
      endif()
    endif()
    foreach(property ${properties})
      get_target_property(libs ${target} ${property})
      if(NOT libs)
        continue()
      endif()
      foreach(lib ${libs})
        if(lib MATCHES "^::@")
          continue()  # CMake's marker for links made from another directory (holds an address)
        endif()
        list(APPEND items "${lib}")
        string(REGEX REPLACE "^\\$<LINK_ONLY:(.+)>$" "\\1" name "${lib}")
        if(TARGET "${name}")
          list(APPEND queue "${name}")
        endif()
      endforeach()
    endforeach()
  endwhile()
  set(${out_var} "${items}" PARENT_SCOPE)
endfunction()

function(lucent_define_runtime_link_closure)
  foreach(pair IN ITEMS "lucent_runtime|LUCENT_RUNTIME_LINK_CLOSURE"
                        "lucent_runtime_shared|LUCENT_RUNTIME_SHARED_LINK_CLOSURE")
    string(REPLACE "|" ";" pair "${pair}")
    list(GET pair 0 target)
    list(GET pair 1 macro)
    lucent_link_closure(${target} closure)
    # As text for the test: '|' between items, and $<...> disarmed so that CMake does not evaluate it.
    string(REPLACE "$<" "$[" closure "${closure}")
    string(REPLACE ">" "]" closure "${closure}")
    string(REPLACE "\"" "'" closure "${closure}")
    string(REPLACE ";" "|" closure "${closure}")
    set_property(TARGET runtime_deps_test APPEND PROPERTY
      COMPILE_DEFINITIONS "${macro}=\"${closure}\"")
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL lucent_define_runtime_link_closure)
# The huge-page allocation helper of runtime/internal.
lucent_test(huge_pages_test SOURCES huge_pages_test.cpp LIBS lucent_runtime_internal)

# c_api_test: the C API used from C (compiled as C11), linked to the shared library. Its model is built
# by `lucent build` first (a CTest fixture); every file of the hostile corpus tests/corpus/lbsp is given
# to it too, and it makes more hostile inputs itself (every truncation, every flipped byte).
add_executable(c_api_test c_api_test.c)
set_target_properties(c_api_test PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(c_api_test PRIVATE lucent_runtime_shared)
set(c_api_model ${CMAKE_CURRENT_BINARY_DIR}/c_api_model.lbsp)
add_test(NAME c_api_model COMMAND lucent build data/meshes/tetra_intersected_by_triangle.off -o ${c_api_model}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(c_api_model PROPERTIES FIXTURES_SETUP c_api_model)
file(GLOB_RECURSE hostile_lbsp ${PROJECT_SOURCE_DIR}/tests/corpus/lbsp/*)
add_test(NAME c_api_test COMMAND c_api_test ${c_api_model} ${hostile_lbsp})
set_tests_properties(c_api_test PROPERTIES FIXTURES_REQUIRED c_api_model)
# The same checks on a file built with a split budget (an unresolved leaf, header flag bit 3).
set(c_api_budget_model ${CMAKE_CURRENT_BINARY_DIR}/c_api_budget_model.lbsp)
add_test(NAME c_api_budget_model COMMAND lucent build data/meshes/tetra_intersected_by_triangle.off
  -o ${c_api_budget_model} --max-growth 1 WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(c_api_budget_model PROPERTIES FIXTURES_SETUP c_api_budget_model)
add_test(NAME c_api_budget_test COMMAND c_api_test ${c_api_budget_model})
set_tests_properties(c_api_budget_test PROPERTIES FIXTURES_REQUIRED c_api_budget_model)

# Moving objects and frame-to-frame updates (lucent/scene_order.hpp) on built meshes, with the exact
# order checker of lucent_build on the combined triangles (a test of the runtime's API; the runtime
# itself still links none of these).
lucent_test(runtime_scene_test
  SOURCES runtime_order_update_test.cpp runtime_scene_order_test.cpp runtime_budgeted_test.cpp
  LIBS lucent_runtime lucent_build lucent_geometry CGAL::CGAL)
# The checker's exact points are moved exactly with CGAL (an internal header of builder/src).
target_include_directories(runtime_scene_test PRIVATE ${PROJECT_SOURCE_DIR}/builder/src)
# The order update test runs every side-test kernel (order_kernels.hpp, internal).
target_link_libraries(runtime_scene_test PRIVATE lucent_runtime_internal)
