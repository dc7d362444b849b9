# The solve (DESIGN.md §6): loss-term plugins, the device linearisation and its twin, the optimiser and policy.
add_library(facelab_solve STATIC loss_term.cpp linearize.cpp normal_derivatives.cpp device_rig.cpp gradient_check.cpp
  damped_step.cpp policy.cpp solver.cpp)
target_include_directories(facelab_solve PRIVATE ${PROJECT_SOURCE_DIR}/engine/src/faces)
target_link_libraries(facelab_solve PUBLIC facelab_faces facelab_compute facelab_io facelab_rig facelab_render facelab_landmark_init
  PRIVATE facelab_kernel_headers Eigen3::Eigen)
