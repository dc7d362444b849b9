# OpenMesh only for the comparison row (its OBJ reader on the neutral); the rig library keeps it private.
facelab_add_bench(bench_rig_load SOURCES bench_rig_load.cpp LIBS facelab_rig OpenMeshCore)
# GCC 12 flags OpenMesh's own PropertyT::push_back (a default-constructed VectorT) as maybe-uninitialized.
target_compile_options(bench_rig_load PRIVATE -Wno-maybe-uninitialized)
