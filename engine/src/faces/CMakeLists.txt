# Faces and landmarks (DESIGN.md §2): the plugin host, landmark detectors, landmark files, tracks.
add_library(facelab_faces STATIC plugin_host.cpp host_callbacks.cpp landmark_detector.cpp landmarks_file.cpp)
target_link_libraries(facelab_faces PUBLIC facelab_core PRIVATE ${CMAKE_DL_LIBS})
# The last place find_data_file looks: the source tree's data/, so that a build tree runs without installing.
target_compile_definitions(facelab_faces PRIVATE FACELAB_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
