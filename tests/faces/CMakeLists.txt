# Tests of the faces module (plugin host, landmark files, tracks).

# Test plugins, one folder each so that a test chooses exactly the libraries its host sees.
set(_test_plugins ${CMAKE_CURRENT_BINARY_DIR}/plugins)
function(facelab_test_plugin variant)
  add_library(test_plugin_${variant} MODULE plugins/test_detector.c)
  target_link_libraries(test_plugin_${variant} PRIVATE facelab_plugin_abi)
  target_compile_definitions(test_plugin_${variant} PRIVATE ${ARGN})
  set_target_properties(test_plugin_${variant} PROPERTIES
    PREFIX "" OUTPUT_NAME "facelab_test_${variant}" C_VISIBILITY_PRESET hidden
    LIBRARY_OUTPUT_DIRECTORY ${_test_plugins}/${variant})
  set(_test_plugin_targets ${_test_plugin_targets} test_plugin_${variant} PARENT_SCOPE)
endfunction()
facelab_test_plugin(good)
facelab_test_plugin(duplicate)  # registers "test_good" again from another file
facelab_test_plugin(abi2 TEST_ABI_MAJOR=2)
facelab_test_plugin(no_register TEST_NO_REGISTER)
facelab_test_plugin(register_fails TEST_REGISTER_FAILS)
facelab_test_plugin(small_descriptor TEST_DETECTOR_NAME="test_small" TEST_STRUCT_SIZE=8)
facelab_test_plugin(abi10 TEST_DETECTOR_NAME="test_abi10"
                    "TEST_STRUCT_SIZE=offsetof(facelab_landmark_detector,set_frame)")

facelab_add_test(test_faces_plugin_host SOURCES test_plugin_host.cpp test_landmark_detector.cpp
  LIBS facelab_faces LABELS unit)
target_compile_definitions(test_faces_plugin_host PRIVATE FACELAB_TEST_PLUGINS="${_test_plugins}")
add_dependencies(test_faces_plugin_host ${_test_plugin_targets})

facelab_add_test(test_faces_landmarks_file SOURCES test_landmarks_file.cpp LIBS facelab_faces LABELS unit)

facelab_add_test(test_faces_tracks SOURCES test_tracks.cpp LIBS facelab_tracks LABELS unit)
facelab_add_test(test_faces_tracks_synth SOURCES test_tracks_synth.cpp LIBS facelab_tracks facelab_render
  LABELS rig integration)
target_compile_definitions(test_faces_tracks_synth PRIVATE
  FACELAB_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/lib/facelab/plugins")
add_dependencies(test_faces_tracks_synth mediapipe478)

facelab_add_test(test_faces_landmark_init SOURCES test_landmark_init.cpp
  LIBS facelab_landmark_init facelab_render facelab_rig LABELS rig integration)
facelab_add_test(test_faces_landmark_init_synth SOURCES test_landmark_init_synth.cpp
  LIBS facelab_landmark_init facelab_faces facelab_render facelab_rig LABELS rig integration)
target_compile_definitions(test_faces_landmark_init_synth PRIVATE
  FACELAB_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/lib/facelab/plugins")
add_dependencies(test_faces_landmark_init_synth dlib68)

facelab_add_test(test_faces_landmark_embedding SOURCES test_landmark_embedding.cpp
  LIBS facelab_landmark_embedding LABELS rig)
facelab_add_test(test_faces_landmark_calibration SOURCES test_landmark_embedding_calibration.cpp
  LIBS facelab_landmark_embedding facelab_faces LABELS rig integration)
target_compile_definitions(test_faces_landmark_calibration PRIVATE FACELAB_TEST_PLUGIN_DIR="$<TARGET_FILE_DIR:dlib68>")
add_dependencies(test_faces_landmark_calibration dlib68 mediapipe478)

facelab_add_test(test_faces_landmark_init_mediapipe SOURCES test_landmark_init_mediapipe.cpp
  LIBS facelab_landmark_init facelab_landmark_embedding facelab_faces facelab_render facelab_rig
  LABELS rig integration)
target_compile_definitions(test_faces_landmark_init_mediapipe PRIVATE
  FACELAB_TEST_PLUGIN_DIR="$<TARGET_FILE_DIR:mediapipe478>")
add_dependencies(test_faces_landmark_init_mediapipe mediapipe478)

facelab_add_test(test_faces_landmark_init_profile SOURCES test_landmark_init_profile.cpp
  LIBS facelab_landmark_init facelab_landmark_embedding facelab_faces facelab_render facelab_rig
  LABELS rig integration)
target_compile_definitions(test_faces_landmark_init_profile PRIVATE
  FACELAB_TEST_PLUGIN_DIR="$<TARGET_FILE_DIR:mediapipe478>")
add_dependencies(test_faces_landmark_init_profile mediapipe478 dlib68)
