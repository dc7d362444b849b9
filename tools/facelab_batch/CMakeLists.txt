add_executable(facelab_batch main.cpp arguments.cpp cmd_info.cpp cmd_devices.cpp cmd_rig.cpp
  cmd_landmarks.cpp cmd_plugins.cpp)
target_sources(facelab_batch PRIVATE cmd_synth.cpp cmd_render.cpp)
target_link_libraries(facelab_batch PRIVATE facelab_engine ${OpenCV_LIBS})
install(TARGETS facelab_batch RUNTIME DESTINATION bin)
