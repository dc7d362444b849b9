# Faces and landmarks (DESIGN.md §2): the plugin host, landmark detectors, landmark files, tracks.
add_library(facelab_faces STATIC plugin_host.cpp host_callbacks.cpp landmark_detector.cpp landmarks_file.cpp)
target_link_libraries(facelab_faces PUBLIC facelab_core PRIVATE ${CMAKE_DL_LIBS})
# The last place find_data_file looks: the source tree's data/, so that a build tree runs without installing.
target_compile_definitions(facelab_faces PRIVATE FACELAB_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

# Tracks (DESIGN.md §2): detections linked into one track per actor; the shot's actors and hints come from io.
add_library(facelab_tracks STATIC tracks.cpp)
target_link_libraries(facelab_tracks PUBLIC facelab_faces facelab_io)

# Landmark embedding per rig (DESIGN.md §8): surface points and jaw contour picks, calibrated on renders of the
# rig (render) with a detector plugin (faces).
add_library(facelab_landmark_embedding STATIC landmark_embedding.cpp calibration.cpp)
target_link_libraries(facelab_landmark_embedding PUBLIC facelab_rig facelab_io facelab_compute
  PRIVATE facelab_faces facelab_render)

# Landmark initialisation (DESIGN.md §2): PnP first guess (OpenCV calib3d), then Ceres on visible landmarks;
# contour landmarks follow the embedding's pose rule.
find_package(OpenCV REQUIRED COMPONENTS calib3d)
add_library(facelab_landmark_init STATIC landmark_init.cpp)
target_link_libraries(facelab_landmark_init PUBLIC facelab_io facelab_rig
  PRIVATE facelab_landmark_embedding facelab_render Ceres::ceres opencv_calib3d)
target_include_directories(facelab_landmark_init PRIVATE ${OpenCV_INCLUDE_DIRS})
