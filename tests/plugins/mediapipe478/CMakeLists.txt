# mediapipe478: the model pipeline linked directly (unit: the model-free geometry; integration: the models on
# the shared images and the carphone plate) and the plugin's exported C functions through dlopen.
add_library(mediapipe478_test_images STATIC test_images.cpp)
target_link_libraries(mediapipe478_test_images PUBLIC facelab_io facelab_test_support PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(mediapipe478_test_images PRIVATE
  MEDIAPIPE478_REFERENCE_FACES="${CMAKE_CURRENT_SOURCE_DIR}/data/reference_faces.json")

facelab_add_test(test_mediapipe478_geometry SOURCES test_geometry.cpp LIBS mediapipe478_model
  LABELS unit)

facelab_add_test(test_mediapipe478_models SOURCES test_models.cpp LIBS mediapipe478_model mediapipe478_test_images
  LABELS integration)
target_compile_definitions(test_mediapipe478_models PRIVATE
  MEDIAPIPE478_MODEL_DIR="${PROJECT_SOURCE_DIR}/data/models/mediapipe")

facelab_add_test(test_mediapipe478_plugin SOURCES test_plugin.cpp LIBS facelab_plugin_abi mediapipe478_test_images
  ${CMAKE_DL_LIBS} LABELS integration)
target_compile_definitions(test_mediapipe478_plugin PRIVATE MEDIAPIPE478_PLUGIN="$<TARGET_FILE:mediapipe478>"
  FACELAB_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
add_dependencies(test_mediapipe478_plugin mediapipe478)

# Group plates made in the test (group_plate.cpp: faces pasted over texture) through the plugin host.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
facelab_add_test(test_mediapipe478_group_plates SOURCES test_group_plates.cpp group_plate.cpp
  LIBS facelab_faces mediapipe478_test_images opencv_core opencv_imgproc LABELS integration)
target_compile_definitions(test_mediapipe478_group_plates PRIVATE
  FACELAB_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/lib/facelab/plugins")
add_dependencies(test_mediapipe478_group_plates mediapipe478)

# A synthetic shot shrunk into a larger plate: faces found frame after frame, tracked, initialised.
facelab_add_test(test_mediapipe478_distant_shot SOURCES test_distant_shot.cpp group_plate.cpp
  LIBS facelab_tracks facelab_landmark_init facelab_render facelab_rig facelab_io opencv_core opencv_imgproc
  LABELS rig integration)
target_compile_definitions(test_mediapipe478_distant_shot PRIVATE
  FACELAB_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/lib/facelab/plugins")
add_dependencies(test_mediapipe478_distant_shot mediapipe478 dlib68)
