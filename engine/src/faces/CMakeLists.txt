# Faces and landmarks (DESIGN.md §2): the plugin host, landmark detectors, landmark files, tracks.
add_library(facelab_faces INTERFACE)
