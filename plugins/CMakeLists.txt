# Plugins: shared libraries behind the C ABI of engine/include/facelab/plugin/ (DESIGN.md §7), built into
# ${CMAKE_BINARY_DIR}/lib/facelab/plugins so that tools find them as an installed tree would
# (<exe>/../lib/facelab/plugins).
set(FACELAB_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/lib/facelab/plugins)

# facelab_add_plugin(<name> SOURCES <files>... [LIBS <targets>...])
function(facelab_add_plugin name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_library(${name} MODULE ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE facelab_plugin_abi ${ARG_LIBS})
  set_target_properties(${name} PROPERTIES
    PREFIX "" OUTPUT_NAME "facelab_${name}"
    LIBRARY_OUTPUT_DIRECTORY ${FACELAB_PLUGIN_OUTPUT_DIR}
    C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  install(TARGETS ${name} LIBRARY DESTINATION lib/facelab/plugins)
endfunction()

# The ABI headers alone: what a plugin may depend on.
add_library(facelab_plugin_abi INTERFACE)
target_include_directories(facelab_plugin_abi INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/engine/include> $<INSTALL_INTERFACE:include>)

add_subdirectory(support)

file(GLOB _plugin_dirs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*/CMakeLists.txt)
foreach(_file IN LISTS _plugin_dirs)
  get_filename_component(_dir ${_file} DIRECTORY)
  add_subdirectory(${_dir})
endforeach()
