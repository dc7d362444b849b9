facelab_add_test(test_render_rig_eval SOURCES test_rig_eval.cpp LIBS facelab_render LABELS unit)
facelab_add_test(test_render_rig_eval_ict SOURCES test_rig_eval_ict.cpp LIBS facelab_render facelab_rig
                 LABELS rig)
