# The accuracy scorer of bench/score on constructed cases (its library is built with the benchmarks).
if(FACELAB_BUILD_BENCH)
  facelab_add_test(test_bench_accuracy SOURCES test_accuracy.cpp LIBS facelab_bench_score LABELS unit)
endif()
