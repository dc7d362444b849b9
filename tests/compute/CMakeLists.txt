facelab_add_test(test_compute_devices SOURCES test_devices.cpp LIBS facelab_compute LABELS unit)
facelab_add_test(test_compute_programs SOURCES test_programs.cpp LIBS facelab_compute LABELS unit)
# Its own executable: PoCL reads POCL_CACHE_DIR once, when the process first touches OpenCL.
facelab_add_test(test_compute_no_device SOURCES test_no_device.cpp LIBS facelab_compute LABELS unit)
