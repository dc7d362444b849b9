# ctest suite on PoCL's CPU device. Labels: `unit` (fast, no rig), `rig` (needs the unpacked ICT rig),
# `integration` (slow, end to end). Tests find the rig through FACELAB_TEST_RIG (set below from the
# git-ignored assets/ folder that scripts/fetch-assets.sh fills) and fail, never skip, when it is absent.
include(GoogleTest)

set(FACELAB_TEST_RIG "${PROJECT_SOURCE_DIR}/assets/ict-facekit/rig.json" CACHE FILEPATH
    "rig.json of the unpacked ICT-FaceKit rig used by the tests")
set(FACELAB_TEST_SHARED "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "the read-only shared/ asset folder")
set(FACELAB_TEST_ENVIRONMENT
  "POCL_CACHE_DIR=${PROJECT_BINARY_DIR}/pocl-cache"
  "FACELAB_CACHE=${PROJECT_BINARY_DIR}/facelab-cache"
  "FACELAB_TEST_RIG=${FACELAB_TEST_RIG}"
  "FACELAB_TEST_SHARED=${FACELAB_TEST_SHARED}")

# facelab_add_test(<name> SOURCES <cpp>... LIBS <targets>... LABELS <labels>...)
function(facelab_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} facelab_test_support GTest::gtest_main)
  gtest_discover_tests(${name}
    DISCOVERY_MODE PRE_TEST
    PROPERTIES LABELS "${ARG_LABELS}" ENVIRONMENT "${FACELAB_TEST_ENVIRONMENT}")
endfunction()

add_library(facelab_test_support STATIC support/test_support.cpp)
target_include_directories(facelab_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(facelab_test_support PUBLIC facelab_core GTest::gtest)

add_subdirectory(core)
add_subdirectory(rig)
add_subdirectory(io)
add_subdirectory(compute)
add_subdirectory(render)
add_subdirectory(tools)
