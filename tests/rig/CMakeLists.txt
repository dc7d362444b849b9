add_library(facelab_tiny_rig STATIC tiny_rig.cpp)
target_link_libraries(facelab_tiny_rig PUBLIC facelab_core)

facelab_add_test(test_rig_validation SOURCES test_rig_validation.cpp LIBS facelab_rig facelab_tiny_rig LABELS unit)
facelab_add_test(test_rig_cache SOURCES test_rig_cache.cpp LIBS facelab_rig facelab_tiny_rig LABELS unit)
facelab_add_test(test_rig_ict SOURCES test_rig_ict.cpp LIBS facelab_rig facelab_tiny_rig LABELS rig)
