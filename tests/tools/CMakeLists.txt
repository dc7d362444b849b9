# facelab_batch as a user and a farm wrapper see it: exit codes and what it prints.
set(_expect ${CMAKE_CURRENT_SOURCE_DIR}/expect.sh)
set(_batch $<TARGET_FILE:facelab_batch>)
set(_carphone ${PROJECT_SOURCE_DIR}/examples/carphone/shot.json)

# facelab_cli_test(<name> <exit code> <regex> <labels> <args>...)
function(facelab_cli_test name code regex labels)
  add_test(NAME ${name} COMMAND ${_expect} ${code} ${regex} -- ${_batch} ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" ENVIRONMENT "${FACELAB_TEST_ENVIRONMENT}")
endfunction()

facelab_cli_test(cli.help_lists_commands 0 "usage: facelab_batch.*" unit --help)
facelab_cli_test(cli.no_command_is_a_usage_error 2 "usage: facelab_batch" unit)
facelab_cli_test(cli.unknown_command_is_a_usage_error 2 "unknown command 'solvee'" unit solvee)
facelab_cli_test(cli.unknown_option_is_named 2 "unknown option --frobnicate" unit info --frobnicate x.json)
facelab_cli_test(cli.missing_shot_names_the_file 1 "nonexistent/shot.json" unit info nonexistent/shot.json)
facelab_cli_test(cli.version 0 "facelab_batch ${PROJECT_VERSION}" unit --version)
facelab_cli_test(cli.devices_lists_pocl 0 "\\* 0 +cpu" unit devices)
facelab_cli_test(cli.bad_device_is_a_usage_error 2 "no OpenCL device matches" unit --device nosuchgpu devices)
facelab_cli_test(cli.rig_info_counts_ict 0 "vertices +26719" rig rig info ${FACELAB_TEST_RIG})
facelab_cli_test(cli.info_summarises_carphone 0 "frames 1-120 \\(120 frames\\)" "rig;integration" info ${_carphone})
facelab_cli_test(cli.rig_eval_on_carphone_agrees_with_twin 0 "\\(agree\\)" "rig;integration"
  rig eval --shot ${_carphone} --out ${PROJECT_BINARY_DIR}/test-out/rig_eval_carphone --runs 3)
