facelab_add_test(test_render_rig_eval SOURCES test_rig_eval.cpp LIBS facelab_render LABELS unit)
facelab_add_test(test_render_rig_eval_ict SOURCES test_rig_eval_ict.cpp LIBS facelab_render facelab_rig
                 LABELS rig)
facelab_add_test(test_render_shading SOURCES test_shading.cpp LIBS facelab_render facelab_kernel_headers
                 LABELS unit)
facelab_add_test(test_render_vertex_visibility SOURCES test_vertex_visibility.cpp LIBS facelab_render
                 LABELS unit)
facelab_add_test(test_render_vertex_visibility_ict SOURCES test_vertex_visibility_ict.cpp
                 LIBS facelab_render facelab_rig LABELS rig)
facelab_add_test(test_render_raster SOURCES test_raster.cpp LIBS facelab_render LABELS unit)
facelab_add_test(test_render_raster_ict SOURCES test_raster_ict.cpp LIBS facelab_render facelab_rig LABELS rig)
facelab_add_test(test_render_normals SOURCES test_normals.cpp LIBS facelab_render LABELS unit)
facelab_add_test(test_render_performance SOURCES test_performance.cpp LIBS facelab_render LABELS unit)
facelab_add_test(test_render_synth_ict SOURCES test_synth_ict.cpp LIBS facelab_render LABELS rig)
facelab_add_test(test_render_review_render_ict SOURCES test_review_render_ict.cpp
                 LIBS facelab_render OpenImageIO::OpenImageIO LABELS rig)
facelab_add_test(test_render_synth SOURCES test_synth.cpp LIBS facelab_render facelab_kernel_headers LABELS unit)
facelab_add_test(test_render_rig_render_key_ict SOURCES test_rig_render_key_ict.cpp LIBS facelab_render facelab_rig
                 LABELS rig)
