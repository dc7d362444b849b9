facelab_add_test(test_plugin_file SOURCES test_file_plugin.cpp LIBS facelab_faces LABELS unit)
target_compile_definitions(test_plugin_file PRIVATE FACELAB_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/lib/facelab/plugins")
add_dependencies(test_plugin_file file)
