facelab_add_bench(bench_landmarks SOURCES bench_landmarks.cpp LIBS facelab_faces facelab_io ${OpenCV_LIBS})
# The plugins it loads: built beside it, found in this build tree after the usual search path.
add_dependencies(bench_landmarks dlib68 mediapipe478)
target_compile_definitions(bench_landmarks PRIVATE FACELAB_BENCH_PLUGIN_DIR="${PROJECT_BINARY_DIR}/lib/facelab/plugins")
