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

# The ABI headers alone: what a plugin may depend on. Installed with the SDK as FaceLab::plugin_abi
# (find_package(FaceLab CONFIG); cmake/FaceLabConfig.cmake.in).
add_library(facelab_plugin_abi INTERFACE)
target_include_directories(facelab_plugin_abi INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/engine/include> $<INSTALL_INTERFACE:include>)
set_target_properties(facelab_plugin_abi PROPERTIES EXPORT_NAME plugin_abi)
install(TARGETS facelab_plugin_abi EXPORT FaceLabTargets)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/engine/include/facelab/plugin DESTINATION include/facelab
        FILES_MATCHING PATTERN "*.h")
include(CMakePackageConfigHelpers)
set(FACELAB_PLUGIN_DIR lib/facelab/plugins)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/FaceLabConfig.cmake.in
  ${PROJECT_BINARY_DIR}/FaceLabConfig.cmake INSTALL_DESTINATION lib/cmake/FaceLab PATH_VARS FACELAB_PLUGIN_DIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/FaceLabConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(EXPORT FaceLabTargets NAMESPACE FaceLab:: DESTINATION lib/cmake/FaceLab)
install(FILES ${PROJECT_BINARY_DIR}/FaceLabConfig.cmake ${PROJECT_BINARY_DIR}/FaceLabConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/FaceLabLossSource.cmake DESTINATION lib/cmake/FaceLab)

add_subdirectory(support)

# Every plugins/<kind>/<name>/ but losses/example, which is built out of tree against the installed SDK
# (tests/solve: the way a plugin author builds one).
file(GLOB _plugin_dirs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*/CMakeLists.txt)
foreach(_file IN LISTS _plugin_dirs)
  get_filename_component(_dir ${_file} DIRECTORY)
  if(NOT _dir STREQUAL "${CMAKE_CURRENT_SOURCE_DIR}/losses/example")
    add_subdirectory(${_dir})
  endif()
endforeach()
