# OpenCL C sources. Each .cl is embedded into facelab_compute; shared/ holds headers that kernels and
# their C++ twins both include (one definition for both sides, written in the common subset of C99 and
# OpenCL C 1.2 through the macros of shared/portable.h).
set(FACELAB_KERNEL_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/rig.cl
  ${CMAKE_CURRENT_SOURCE_DIR}/raster.cl
  ${CMAKE_CURRENT_SOURCE_DIR}/normals.cl
  ${CMAKE_CURRENT_SOURCE_DIR}/shade.cl
  ${CMAKE_CURRENT_SOURCE_DIR}/linearize.cl
  ${CMAKE_CURRENT_SOURCE_DIR}/normal_derivatives.cl
  PARENT_SCOPE)
set(FACELAB_KERNEL_DIR ${CMAKE_CURRENT_SOURCE_DIR} PARENT_SCOPE)

add_library(facelab_kernel_headers INTERFACE)
target_include_directories(facelab_kernel_headers INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
