# The ground-truth generator's rig evaluation (the Python generator beside it renders what this evaluates).
facelab_add_bench(bench_gt_mesh SOURCES mesh_export.cpp LIBS facelab_engine)
