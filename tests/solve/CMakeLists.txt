# Tests of the solve module: loss-term plugins, the device linearisation and its twin, the optimiser, the policy.

# Test loss plugins, one folder each so that a test chooses exactly the libraries its host sees.
set(_test_losses ${CMAKE_CURRENT_BINARY_DIR}/plugins)
function(facelab_test_loss variant)
  add_library(test_loss_${variant} MODULE plugins/test_loss.c)
  target_link_libraries(test_loss_${variant} PRIVATE facelab_plugin_abi)
  target_compile_definitions(test_loss_${variant} PRIVATE ${ARGN})
  set_target_properties(test_loss_${variant} PROPERTIES
    PREFIX "" OUTPUT_NAME "facelab_test_loss_${variant}" C_VISIBILITY_PRESET hidden
    LIBRARY_OUTPUT_DIRECTORY ${_test_losses}/${variant})
  set(_test_loss_targets ${_test_loss_targets} test_loss_${variant} PARENT_SCOPE)
endfunction()
facelab_test_loss(wrong)
facelab_test_loss(broken_source TEST_BROKEN_SOURCE)
facelab_test_loss(abi2 TEST_ABI_MAJOR=2)
facelab_test_loss(no_register TEST_NO_REGISTER)

facelab_add_test(test_solve_linearize_ict SOURCES test_linearize_ict.cpp
  LIBS facelab_solve facelab_render LABELS rig)
target_compile_definitions(test_solve_linearize_ict PRIVATE
  FACELAB_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/lib/facelab/plugins" FACELAB_TEST_LOSSES="${_test_losses}")
add_dependencies(test_solve_linearize_ict ${_test_loss_targets} photometric)

facelab_add_test(test_solve_frame_ict SOURCES test_solve_frame_ict.cpp
  LIBS facelab_solve facelab_render LABELS rig)
target_compile_definitions(test_solve_frame_ict PRIVATE FACELAB_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/lib/facelab/plugins")
add_dependencies(test_solve_frame_ict photometric)

facelab_add_test(test_solve_stage_report SOURCES test_stage_report.cpp LIBS facelab_solve LABELS unit)

facelab_add_test(test_solve_loss_host SOURCES test_loss_host.cpp LIBS facelab_solve LABELS unit)
target_compile_definitions(test_solve_loss_host PRIVATE
  FACELAB_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/lib/facelab/plugins" FACELAB_TEST_LOSSES="${_test_losses}")
add_dependencies(test_solve_loss_host ${_test_loss_targets} photometric landmarks sparsity priors temporal)

facelab_add_test(test_solve_sdk_example SOURCES test_sdk_example.cpp LIBS facelab_solve LABELS integration)
target_compile_definitions(test_solve_sdk_example PRIVATE
  FACELAB_TEST_BUILD_DIR="${PROJECT_BINARY_DIR}" FACELAB_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

facelab_add_test(test_solve_host_terms SOURCES test_host_terms.cpp LIBS facelab_solve LABELS unit)
target_compile_definitions(test_solve_host_terms PRIVATE FACELAB_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/lib/facelab/plugins")
add_dependencies(test_solve_host_terms sparsity priors temporal)

facelab_add_test(test_solve_normal_derivatives_ict SOURCES test_normal_derivatives_ict.cpp
  LIBS facelab_solve facelab_render facelab_kernel_headers LABELS rig)

facelab_add_test(test_solve_device_rig_samples_ict SOURCES test_device_rig_samples_ict.cpp
  LIBS facelab_solve facelab_render LABELS rig)

facelab_add_test(test_solve_policy SOURCES test_policy.cpp LIBS facelab_solve LABELS unit)

facelab_add_test(test_solve_damped_step SOURCES test_damped_step.cpp LIBS facelab_solve LABELS unit)
facelab_add_test(test_solve_face_level_window SOURCES test_face_level_window.cpp LIBS facelab_solve LABELS unit)

facelab_add_test(test_solve_photometric_sample SOURCES test_photometric_sample.cpp
  LIBS facelab_solve facelab_kernel_headers LABELS unit)
target_compile_definitions(test_solve_photometric_sample PRIVATE
  FACELAB_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/lib/facelab/plugins")
add_dependencies(test_solve_photometric_sample photometric)
target_include_directories(test_solve_photometric_sample PRIVATE ${PROJECT_SOURCE_DIR}/plugins/losses/photometric)
