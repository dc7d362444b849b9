# Rendering on the device: rig evaluation (with its C++ twin) so far; normals, rasteriser, shading and
# review renders follow (DESIGN.md §3, §5).
add_library(facelab_render STATIC rig_eval.cpp visibility_buffer.cpp normals.cpp shading.cpp vertex_visibility.cpp
  rig_render.cpp image_encoding.cpp performance.cpp synth.cpp review_render.cpp)
target_link_libraries(facelab_render
  PUBLIC facelab_compute facelab_io facelab_rig
  PRIVATE facelab_kernel_headers embree OpenImageIO::OpenImageIO ${OpenCV_LIBS})
target_include_directories(facelab_render PRIVATE ${OpenCV_INCLUDE_DIRS})
