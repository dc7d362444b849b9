facelab_add_bench(bench_landmarks SOURCES bench_landmarks.cpp LIBS facelab_faces facelab_io ${OpenCV_LIBS})
# The plugins it loads: built beside it, found in this build tree after the usual search path.
add_dependencies(bench_landmarks dlib68 mediapipe478)
target_compile_definitions(bench_landmarks PRIVATE FACELAB_BENCH_PLUGIN_DIR="${PROJECT_BINARY_DIR}/lib/facelab/plugins")

# Faces of every size on group plates made with the tests' plate generator (group_plate.cpp).
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
facelab_add_bench(bench_face_scales SOURCES bench_face_scales.cpp
  ${PROJECT_SOURCE_DIR}/tests/plugins/mediapipe478/group_plate.cpp LIBS facelab_tracks facelab_io opencv_core opencv_imgproc)
target_include_directories(bench_face_scales PRIVATE ${PROJECT_SOURCE_DIR}/tests/plugins/mediapipe478)
add_dependencies(bench_face_scales dlib68 mediapipe478)
target_compile_definitions(bench_face_scales PRIVATE FACELAB_BENCH_PLUGIN_DIR="${PROJECT_BINARY_DIR}/lib/facelab/plugins")
