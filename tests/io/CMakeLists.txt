facelab_add_test(test_io_camera SOURCES test_camera.cpp LIBS facelab_io LABELS unit)
facelab_add_test(test_io_colour SOURCES test_colour.cpp LIBS facelab_io LABELS unit)
# The plate tests write their fixtures with OpenImageIO and OpenCV directly, independently of FaceLab's writer.
facelab_add_test(test_io_plates SOURCES test_plates.cpp
  LIBS facelab_io OpenImageIO::OpenImageIO ${OpenCV_LIBS} LABELS unit)
facelab_add_test(test_io_shot SOURCES test_shot.cpp LIBS facelab_io LABELS unit)
facelab_add_test(test_io_solution SOURCES test_solution.cpp LIBS facelab_io LABELS unit)
