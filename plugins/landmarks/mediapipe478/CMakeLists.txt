# mediapipe478: MediaPipe's BlazeFace + FaceLandmarker v2 on OpenCV dnn. The model pipeline is a static
# library of its own so that the tests link it directly; the plugin is the C ABI layer on top of it.
find_package(OpenCV REQUIRED COMPONENTS core imgproc dnn)

add_library(mediapipe478_model STATIC face_detector.cpp face_mesh.cpp dnn_network.cpp model_file.cpp)
target_include_directories(mediapipe478_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mediapipe478_model PUBLIC facelab_plugin_support PRIVATE opencv_core opencv_imgproc opencv_dnn)
set_target_properties(mediapipe478_model PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

facelab_add_plugin(mediapipe478 SOURCES plugin.cpp LIBS mediapipe478_model nlohmann_json::nlohmann_json)
