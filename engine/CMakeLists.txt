# The engine: one static library per module (DESIGN.md §3), so that dependencies point one way
# (render → compute/rig/io → core) and a test links only the module it covers. facelab_engine is all of them.
add_subdirectory(src/core)
add_subdirectory(src/rig)
add_subdirectory(src/io)
add_subdirectory(src/compute)
add_subdirectory(src/render)
add_subdirectory(src/faces)
add_subdirectory(src/solve)

add_library(facelab_engine INTERFACE)
target_link_libraries(facelab_engine INTERFACE
  facelab_core facelab_rig facelab_io facelab_compute facelab_render facelab_faces facelab_tracks facelab_landmark_init facelab_landmark_embedding facelab_solve)
add_library(FaceLab::engine ALIAS facelab_engine)
