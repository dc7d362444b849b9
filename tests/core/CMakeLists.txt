facelab_add_test(test_core_error SOURCES test_error.cpp LIBS facelab_core LABELS unit)
facelab_add_test(test_core_json SOURCES test_json.cpp LIBS facelab_core LABELS unit)
facelab_add_test(test_core_file SOURCES test_file.cpp LIBS facelab_core LABELS unit)
facelab_add_test(test_core_hash SOURCES test_hash.cpp LIBS facelab_core LABELS unit)
