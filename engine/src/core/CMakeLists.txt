add_library(facelab_core STATIC error.cpp log.cpp hash.cpp file.cpp json.cpp)
target_include_directories(facelab_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/engine/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(facelab_core PUBLIC nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(facelab_core PUBLIC FACELAB_VERSION="${PROJECT_VERSION}")
