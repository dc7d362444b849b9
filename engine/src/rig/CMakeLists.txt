# The rig model and its compiled cache. OpenMesh stays private: no public header includes it.
add_library(facelab_rig STATIC rig.cpp obj_reader.cpp manifold_check.cpp rig_cache.cpp)
target_link_libraries(facelab_rig PUBLIC facelab_core PRIVATE OpenMeshCore)
