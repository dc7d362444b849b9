# The example loss term, built out of tree against an installed FaceLab:
#   cmake -S plugins/losses/example -B build-example -DCMAKE_PREFIX_PATH=<FaceLab prefix>
#   cmake --build build-example && cmake --install build-example   (into <prefix>/lib/facelab/plugins)
cmake_minimum_required(VERSION 3.25)
project(facelab_example_loss LANGUAGES C)
find_package(FaceLab 0.1 CONFIG REQUIRED)

add_library(example MODULE example.c)
target_link_libraries(example PRIVATE FaceLab::plugin_abi)
facelab_embed_loss_source(example example_sample.h)
set_target_properties(example PROPERTIES PREFIX "" OUTPUT_NAME facelab_example C_STANDARD 99 C_VISIBILITY_PRESET hidden)
install(TARGETS example LIBRARY DESTINATION ${FACELAB_PLUGIN_INSTALL_DIR})
