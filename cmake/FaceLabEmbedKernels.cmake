# facelab_embed_kernels(OUTPUT <cpp> ROOT <kernels dir> SOURCES <file.cl>...)
# Generates a C++ file that holds every kernel's source with its `#include "shared/..."` lines inlined, so
# that a binary never reads kernels from disk (an installed tool on a farm node has no source tree).
function(facelab_embed_kernels)
  cmake_parse_arguments(ARG "" "OUTPUT;ROOT" "SOURCES" ${ARGN})
  file(GLOB_RECURSE _shared CONFIGURE_DEPENDS ${ARG_ROOT}/shared/*.h
       ${PROJECT_SOURCE_DIR}/engine/include/facelab/plugin/*.h)
  add_custom_command(
    OUTPUT ${ARG_OUTPUT}
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${ARG_OUTPUT} -DROOT=${ARG_ROOT}
            -DINCLUDE_ROOT=${PROJECT_SOURCE_DIR}/engine/include
            "-DSOURCES=${ARG_SOURCES}" -P ${PROJECT_SOURCE_DIR}/cmake/embed_kernels.cmake
    DEPENDS ${ARG_SOURCES} ${_shared} ${PROJECT_SOURCE_DIR}/cmake/embed_kernels.cmake
    COMMENT "Embedding OpenCL kernels"
    VERBATIM)
endfunction()
