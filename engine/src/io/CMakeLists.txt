# Plates, camera, colour, shot and solution files (DESIGN.md §4, §8). OpenImageIO and OpenCV stay private:
# no public header includes them, so users of facelab_io compile without their headers.
add_library(facelab_io STATIC camera.cpp colour.cpp plates.cpp shot.cpp solution.cpp)
target_link_libraries(facelab_io
  PUBLIC facelab_core
  PRIVATE OpenImageIO::OpenImageIO ${OpenCV_LIBS})
target_include_directories(facelab_io PRIVATE ${OpenCV_INCLUDE_DIRS})
