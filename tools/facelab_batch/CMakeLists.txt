add_executable(facelab_batch main.cpp arguments.cpp cmd_info.cpp cmd_devices.cpp cmd_rig.cpp
  cmd_landmarks.cpp landmark_init_stage.cpp cmd_plugins.cpp cmd_synth.cpp cmd_render.cpp cmd_solve.cpp)
target_link_libraries(facelab_batch PRIVATE facelab_engine ${OpenCV_LIBS})
# bin/ beside lib/facelab/plugins, as in an installed tree: the plugin host looks in <exe>/../lib/facelab/plugins.
set_target_properties(facelab_batch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS facelab_batch RUNTIME DESTINATION bin)
