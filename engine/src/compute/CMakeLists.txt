# OpenCL runtime: devices, contexts, the program cache, and the kernel sources embedded at build time.
facelab_embed_kernels(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_kernels.cpp
  ROOT ${FACELAB_KERNEL_DIR}
  SOURCES ${FACELAB_KERNEL_SOURCES})

add_library(facelab_compute STATIC
  device.cpp context.cpp kernel_sources.cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_kernels.cpp)
target_include_directories(facelab_compute PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(facelab_compute PUBLIC facelab_core OpenCL::OpenCL OpenCL::HeadersCpp)
# opencl.hpp 2023.02.06 does not compile with MINIMUM 120 + TARGET 300; MINIMUM 110 keeps the 1.2 floor
# (200 would let the wrapper call 2.0-only entry points).
target_compile_definitions(facelab_compute PUBLIC
  CL_HPP_MINIMUM_OPENCL_VERSION=110 CL_HPP_TARGET_OPENCL_VERSION=300)
