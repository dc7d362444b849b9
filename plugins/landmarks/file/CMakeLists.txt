# file: landmarks imported from facelab.landmarks/1 JSON or CSV files. It links the engine's landmark file
# reader so that it reads exactly what `facelab_batch landmarks` writes; --exclude-libs keeps those engine
# symbols private to the plugin.
facelab_add_plugin(file SOURCES file.cpp LIBS facelab_faces facelab_plugin_support)
target_link_options(file PRIVATE -Wl,--exclude-libs,ALL)
