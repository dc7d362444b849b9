facelab_add_bench(bench_solve SOURCES bench_solve.cpp LIBS facelab_solve facelab_render facelab_bench_peak)
target_compile_definitions(bench_solve PRIVATE FACELAB_BENCH_PLUGIN_DIR="${PROJECT_BINARY_DIR}/lib/facelab/plugins")
add_dependencies(bench_solve photometric landmarks sparsity priors temporal)
