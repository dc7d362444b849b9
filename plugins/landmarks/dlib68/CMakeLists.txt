# dlib68: dlib's HOG face detector + 68-point shape predictor (Debian: libdlib-dev, libdlib-data).
find_package(dlib REQUIRED)
find_package(nlohmann_json REQUIRED)
facelab_add_plugin(dlib68 SOURCES dlib68.cpp LIBS dlib::dlib facelab_plugin_support nlohmann_json::nlohmann_json)
