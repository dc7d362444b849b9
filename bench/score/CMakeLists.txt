# The accuracy scorer: its core is a library so that tests/bench/ can score constructed cases.
add_library(facelab_bench_score STATIC accuracy.cpp)
target_include_directories(facelab_bench_score PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(facelab_bench_score PUBLIC facelab_engine PRIVATE Eigen3::Eigen)

facelab_add_bench(bench_score SOURCES main.cpp LIBS facelab_bench_score)
