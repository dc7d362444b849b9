# The machine's limits (fp32 FMA GFLOP/s, memory GB/s) on the OpenCL device: a library, so that other benchmarks
# measure them again in their own run and state their kernels as a fraction of the limit under the same load.
find_package(Threads REQUIRED)
add_library(facelab_bench_peak STATIC peak.cpp)
target_include_directories(facelab_bench_peak PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(facelab_bench_peak PUBLIC facelab_bench_support facelab_compute Threads::Threads)
facelab_add_bench(bench_peak SOURCES bench_peak.cpp LIBS facelab_bench_peak)
