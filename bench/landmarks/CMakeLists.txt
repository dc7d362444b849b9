facelab_add_bench(bench_landmarks SOURCES bench_landmarks.cpp LIBS facelab_faces facelab_io ${OpenCV_LIBS})
# The plugins the benchmark loads, built beside it (the host finds them in <exe>/../lib/facelab/plugins).
add_dependencies(bench_landmarks dlib68 mediapipe478)
set_target_properties(bench_landmarks PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
