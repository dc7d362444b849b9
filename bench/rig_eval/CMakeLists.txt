facelab_add_bench(bench_rig_eval SOURCES bench_rig_eval.cpp LIBS facelab_render facelab_rig Threads::Threads)
