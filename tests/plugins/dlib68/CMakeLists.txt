facelab_add_test(test_plugin_dlib68 SOURCES test_dlib68.cpp LIBS facelab_faces facelab_io LABELS integration)
target_compile_definitions(test_plugin_dlib68 PRIVATE
  FACELAB_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/lib/facelab/plugins"
  FACELAB_TEST_REFERENCES="${CMAKE_CURRENT_SOURCE_DIR}/../data/ibug68_references.json")
add_dependencies(test_plugin_dlib68 dlib68)

facelab_add_test(test_plugin_dlib68_synth SOURCES test_dlib68_synth.cpp LIBS facelab_faces facelab_render facelab_io
  LABELS rig integration)
target_compile_definitions(test_plugin_dlib68_synth PRIVATE
  FACELAB_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/lib/facelab/plugins")
add_dependencies(test_plugin_dlib68_synth dlib68)

find_package(OpenCV REQUIRED COMPONENTS core imgproc)
facelab_add_test(test_plugin_dlib68_small_faces SOURCES test_dlib68_small_faces.cpp
  ${PROJECT_SOURCE_DIR}/tests/plugins/mediapipe478/group_plate.cpp
  LIBS facelab_faces facelab_io opencv_core opencv_imgproc LABELS integration)
target_include_directories(test_plugin_dlib68_small_faces PRIVATE ${PROJECT_SOURCE_DIR}/tests/plugins/mediapipe478)
target_compile_definitions(test_plugin_dlib68_small_faces PRIVATE
  FACELAB_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/lib/facelab/plugins")
add_dependencies(test_plugin_dlib68_small_faces dlib68)
