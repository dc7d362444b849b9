# Benchmarks: not part of ctest. Each prints a table and writes a JSON report (bench/reports/ holds the
# committed ones). Run them with scripts/bench.sh, which builds them in Release and names the machine.
add_library(facelab_bench_support STATIC support/report.cpp)
target_include_directories(facelab_bench_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(facelab_bench_support PUBLIC facelab_core)

# facelab_add_bench(<name> SOURCES <cpp>... LIBS <targets>...)
function(facelab_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} facelab_bench_support)
endfunction()

# Every bench/<name>/ with a CMakeLists.txt is one benchmark.
file(GLOB _bench_dirs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(_file IN LISTS _bench_dirs)
  get_filename_component(_dir ${_file} DIRECTORY)
  get_filename_component(_name ${_dir} NAME)
  if(NOT _name STREQUAL "support")
    add_subdirectory(${_name})
  endif()
endforeach()
