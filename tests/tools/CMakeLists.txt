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

facelab_cli_test(cli.plugins_lists_the_builtin_detectors 0 "mediapipe478.*" unit plugins)
facelab_cli_test(cli.synth_explains_itself 0 "usage: facelab_batch synth" unit synth --help)
facelab_cli_test(cli.render_needs_a_solution 2 "render needs --solution" unit render ${_carphone} --out x)
facelab_cli_test(cli.landmarks_finds_the_astronaut 0 "faces found in 1 of 1 frames" integration
  landmarks ${FACELAB_TEST_SHARED}/images/astronaut.png --plugin mediapipe478
  --out ${PROJECT_BINARY_DIR}/test-out/landmarks_astronaut)

# A synthetic shot, then its review renders from its own ground truth: the two commands a supervisor chains.
set(_synth ${PROJECT_BINARY_DIR}/test-out/cli_synth)
facelab_cli_test(cli.synth_writes_a_shot 0 "gt.json" "rig;integration"
  synth --rig ${FACELAB_TEST_RIG} --out ${_synth} --frames 2 --size 160x120)
facelab_cli_test(cli.render_reviews_the_synthetic_gt 0 "rendered 2" "rig;integration"
  render ${_synth}/shot.json --solution ${_synth}/gt.json --out ${_synth}/review)
set_tests_properties(cli.synth_writes_a_shot PROPERTIES FIXTURES_SETUP synthetic_shot)
set_tests_properties(cli.render_reviews_the_synthetic_gt PROPERTIES FIXTURES_REQUIRED synthetic_shot)
