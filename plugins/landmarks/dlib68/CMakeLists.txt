# dlib68: dlib's HOG face detector + 68-point shape predictor (Debian: libdlib-dev, libdlib-data).
find_package(dlib REQUIRED)
find_package(OpenSSL REQUIRED)  # SHA-256 of the model file, the landmark file's producer.model_sha256
find_package(nlohmann_json REQUIRED)
facelab_add_plugin(dlib68 SOURCES dlib68.cpp LIBS dlib::dlib OpenSSL::Crypto nlohmann_json::nlohmann_json)
