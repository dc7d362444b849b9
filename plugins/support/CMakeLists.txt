# Code the built-in plugins share on their side of the ABI (never the engine's): linked statically into
# each plugin, with hidden symbols.
add_library(facelab_plugin_support STATIC sha256.cpp)
target_include_directories(facelab_plugin_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(facelab_plugin_support PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
