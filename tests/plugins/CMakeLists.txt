# Tests of the plugins in plugins/, loaded through the plugin host.
add_subdirectory(support)
add_subdirectory(mediapipe478)
add_subdirectory(dlib68)
add_subdirectory(file)
