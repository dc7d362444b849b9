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
facelab_cli_test(cli.info_names_each_actors_specular_scale 0 "driver .*  specular 1" "rig;integration" info
  ${_carphone} --no-rigs)
facelab_cli_test(cli.rig_eval_on_carphone_agrees_with_twin 0 "\\(agree\\)" "rig;integration"
  rig eval --shot ${_carphone} --out ${PROJECT_BINARY_DIR}/test-out/rig_eval_carphone --runs 3)

facelab_cli_test(cli.plugins_lists_the_builtin_detectors 0 "mediapipe478.*" unit plugins)
facelab_cli_test(cli.calibration_yaw_range_is_checked_first 2 "--yaw-range must lie in" unit
  rig calibrate-landmarks nonexistent/rig.json --plugin dlib68 --yaw-range 95)
facelab_cli_test(cli.number_options_name_a_bad_value 2 "option --fov expects a number, got 'wide'" unit
  synth --rig nonexistent/rig.json --out x --fov wide)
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
# With --key-shadows the ground truth carries the key, which the review renders with its cast shadows.
set(_key_synth ${PROJECT_BINARY_DIR}/test-out/cli_synth_key)
facelab_cli_test(cli.synth_writes_a_key_shadow_shot 0 "gt.json" "rig;integration"
  synth --rig ${FACELAB_TEST_RIG} --out ${_key_synth} --frames 1 --size 160x120 --key-shadows)
facelab_cli_test(cli.render_reviews_the_key_shadow_gt 0 "rendered 1" "rig;integration"
  render ${_key_synth}/shot.json --solution ${_key_synth}/gt.json --out ${_key_synth}/review)
set_tests_properties(cli.synth_writes_a_key_shadow_shot PROPERTIES FIXTURES_SETUP key_shadow_shot)
set_tests_properties(cli.render_reviews_the_key_shadow_gt PROPERTIES FIXTURES_REQUIRED key_shadow_shot)

# The landmark init on a synthetic shot: landmarks --init writes an initial solution that render accepts.
# dlib68 without a calibrated embedding falls back to rig.json's ibug68 vertices; mediapipe478 has no such
# fallback, and a cache without its embedding is an error that names the command calibrating one.
set(_init ${PROJECT_BINARY_DIR}/test-out/cli_init)
facelab_cli_test(cli.synth_writes_a_shot_for_the_init 0 "gt.json" "rig;integration"
  synth --rig ${FACELAB_TEST_RIG} --out ${_init} --frames 4 --size 320x240)
facelab_cli_test(cli.landmarks_init_solves_every_frame 0 "landmark init: 4 frames ok, 0 no face, 0 failed"
  "rig;integration" landmarks ${_init}/shot.json --plugin dlib68 --out ${_init}/landmarks --init --no-overlays)
facelab_cli_test(cli.render_reviews_the_init 0 "rendered 4 " "rig;integration"
  render ${_init}/shot.json --solution ${_init}/landmarks/init.json --out ${_init}/review)
facelab_cli_test(cli.landmarks_init_without_an_embedding_names_the_calibration 1
  "rig calibrate-landmarks .*rig.json --plugin mediapipe478" "rig;integration"
  landmarks ${_init}/shot.json --plugin mediapipe478 --out ${_init}/uncalibrated --init)
set_tests_properties(cli.landmarks_init_without_an_embedding_names_the_calibration PROPERTIES
  ENVIRONMENT_MODIFICATION "FACELAB_CACHE=set:${PROJECT_BINARY_DIR}/test-out/cli_init_empty_cache")
facelab_cli_test(cli.landmarks_init_on_a_plate_is_a_usage_error 2 "--init needs a SHOT" unit
  landmarks ${FACELAB_TEST_SHARED}/images/astronaut.png --plugin dlib68 --out x --init)
facelab_cli_test(cli.landmarks_embedding_without_init_is_a_usage_error 2 "--embedding is an option of --init" unit
  landmarks ${FACELAB_TEST_SHARED}/images/astronaut.png --plugin dlib68 --out x --embedding e.json)
set_tests_properties(cli.synth_writes_a_shot_for_the_init PROPERTIES FIXTURES_SETUP init_shot)
set_tests_properties(cli.landmarks_init_solves_every_frame PROPERTIES FIXTURES_REQUIRED init_shot
  FIXTURES_SETUP init_solution)
set_tests_properties(cli.landmarks_init_without_an_embedding_names_the_calibration PROPERTIES
  FIXTURES_REQUIRED init_shot)
set_tests_properties(cli.render_reviews_the_init PROPERTIES FIXTURES_REQUIRED init_solution)

# Two actors: each is solved on its own track (8 = 2 actors x 4 frames).
set(_two ${PROJECT_BINARY_DIR}/test-out/cli_init_two)
facelab_cli_test(cli.synth_writes_a_two_actor_shot 0 "gt.json" "rig;integration"
  synth --rig ${FACELAB_TEST_RIG} --out ${_two} --actors 2 --frames 4)
facelab_cli_test(cli.landmarks_init_solves_both_actors 0
  "landmark init: 8 frames ok, 0 no face, 0 failed" "rig;integration"
  landmarks ${_two}/shot.json --plugin dlib68 --out ${_two}/landmarks --init --no-overlays)
set_tests_properties(cli.synth_writes_a_two_actor_shot PROPERTIES FIXTURES_SETUP two_actor_shot)
set_tests_properties(cli.landmarks_init_solves_both_actors PROPERTIES FIXTURES_REQUIRED two_actor_shot)

# A known actor: the same shot with the identity of its ground truth, which the init keeps.
add_test(NAME cli.known_actor_shot COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/with_known_identity.sh
  ${_init}/shot.json gt.json ${_init}/known_actor.json)
set_tests_properties(cli.known_actor_shot PROPERTIES LABELS "rig;integration" FIXTURES_REQUIRED init_shot
  FIXTURES_SETUP known_actor_shot)
facelab_cli_test(cli.landmarks_init_keeps_a_known_identity 0 "keyframes solved .*identity given"
  "rig;integration" landmarks ${_init}/known_actor.json --plugin dlib68 --out ${_init}/known --init --no-overlays)
set_tests_properties(cli.landmarks_init_keeps_a_known_identity PROPERTIES FIXTURES_REQUIRED known_actor_shot
  FIXTURES_SETUP known_actor_init)
# The synthetic truth draws every mode of the rig's identity, twice the solver's: the solve keeps them all.
add_test(NAME cli.solve_keeps_every_mode_of_a_known_identity
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/solve_known_identity.sh $<TARGET_FILE:facelab_batch> ${_init})
set_tests_properties(cli.solve_keeps_every_mode_of_a_known_identity PROPERTIES LABELS "rig;integration"
  FIXTURES_REQUIRED known_actor_init ENVIRONMENT "${FACELAB_TEST_ENVIRONMENT}")
# The shot's specular scale is the solve's (no default stage frees it), and the solution records it.
add_test(NAME cli.solve_records_the_shots_specular_scale
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/solve_specular_scale.sh $<TARGET_FILE:facelab_batch> ${_init})
set_tests_properties(cli.solve_records_the_shots_specular_scale PROPERTIES LABELS "rig;integration"
  FIXTURES_REQUIRED known_actor_init ENVIRONMENT "${FACELAB_TEST_ENVIRONMENT}")

# The solve: its refusals, then the whole policy on the init's synthetic shot (4 frames, 320x240, dlib68 init),
# and on the two-actor shot, each actor in its own region.
facelab_cli_test(cli.solve_explains_itself 0 "usage: facelab_batch solve" unit solve --help)
facelab_cli_test(cli.solve_needs_an_out_folder 2 "solve needs --out DIR" unit solve ${_carphone})
facelab_cli_test(cli.solve_albedo_update_is_checked 2 "--albedo-update: closed_form or adam" unit
  solve ${_carphone} --out x --albedo-update newton)
facelab_cli_test(cli.plugins_lists_the_builtin_loss_terms 0 "photometric  1.2.0  device" unit plugins)
facelab_cli_test(cli.solve_solves_every_frame_of_the_init 0
  "solved 4 \\(actor, frame\\) pairs.*solution.json" "rig;integration"
  solve ${_init}/shot.json --init ${_init}/landmarks/init.json --out ${_init}/solve)
set_tests_properties(cli.solve_solves_every_frame_of_the_init PROPERTIES FIXTURES_REQUIRED init_solution
  FIXTURES_SETUP solve_solution)
facelab_cli_test(cli.render_reviews_the_solve 0 "rendered 4 " "rig;integration"
  render ${_init}/shot.json --solution ${_init}/solve/solution.json --out ${_init}/solve_review)
set_tests_properties(cli.render_reviews_the_solve PROPERTIES FIXTURES_REQUIRED solve_solution)
facelab_cli_test(cli.solve_resumes_after_the_last_stage 0 "resuming after stage windows" "rig;integration"
  solve ${_init}/shot.json --init ${_init}/landmarks/init.json --out ${_init}/solve --resume)
set_tests_properties(cli.solve_resumes_after_the_last_stage PROPERTIES FIXTURES_REQUIRED solve_solution
  DEPENDS cli.render_reviews_the_solve)
facelab_cli_test(cli.solve_solves_both_actors 0 "solved 8 \\(actor, frame\\) pairs" "rig;integration"
  solve ${_two}/shot.json --init ${_two}/landmarks/init.json --out ${_two}/solve --no-windows)
set_tests_properties(cli.solve_solves_both_actors PROPERTIES FIXTURES_REQUIRED two_actor_shot
  DEPENDS cli.landmarks_init_solves_both_actors)

# Convergence of the solve on a synthetic shot (24 frames, 640x480, mediapipe478 init), for a known and an unknown
# actor: it must improve on the init; its bounds are in the scripts, at 1.5x what was measured.
if(FACELAB_BUILD_BENCH)  # the scorer is a benchmark tool (bench/score)
  set(_accuracy ${PROJECT_BINARY_DIR}/test-out/solve_synth)
  add_test(NAME cli.synth_writes_the_accuracy_shot COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/synth_accuracy_shot.sh
    ${_batch} ${FACELAB_TEST_RIG} ${_accuracy})
  add_test(NAME cli.solve_converges_on_a_synthetic_shot COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/solve_synth_accuracy.sh
    ${_batch} $<TARGET_FILE:bench_score> ${_accuracy})
  add_test(NAME cli.solve_converges_on_a_synthetic_shot_of_an_unknown_actor
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/solve_synth_unknown.sh ${_batch} $<TARGET_FILE:bench_score> ${_accuracy})
  set_tests_properties(cli.synth_writes_the_accuracy_shot PROPERTIES FIXTURES_SETUP accuracy_shot)
  set_tests_properties(cli.solve_converges_on_a_synthetic_shot cli.solve_converges_on_a_synthetic_shot_of_an_unknown_actor
    PROPERTIES FIXTURES_REQUIRED accuracy_shot)
  set_tests_properties(cli.synth_writes_the_accuracy_shot cli.solve_converges_on_a_synthetic_shot
    cli.solve_converges_on_a_synthetic_shot_of_an_unknown_actor PROPERTIES LABELS "rig;integration"
    ENVIRONMENT "${FACELAB_TEST_ENVIRONMENT}" ENVIRONMENT_MODIFICATION
    "FACELAB_CACHE=set:${PROJECT_BINARY_DIR}/test-out/solve_synth_cache")
endif()
add_test(NAME cli.solve_improves_on_the_init_on_carphone COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/solve_carphone.sh
  ${_batch} ${FACELAB_TEST_RIG} ${_carphone} ${PROJECT_BINARY_DIR}/test-out/solve_carphone)
set_tests_properties(cli.solve_improves_on_the_init_on_carphone PROPERTIES LABELS "rig;integration"
  ENVIRONMENT "${FACELAB_TEST_ENVIRONMENT}" ENVIRONMENT_MODIFICATION
  "FACELAB_CACHE=set:${PROJECT_BINARY_DIR}/test-out/solve_carphone_cache")
# The gradient check during a real solve names each term and block: the host-placed landmarks' Jacobian agrees
# with finite differences of their cost (measured 1e-12 .. 4e-9).
facelab_cli_test(cli.solve_checks_the_landmark_terms_gradient 0
  "gradient check: landmarks pose rotation [0-9.]+e-(0[6-9]|[1-9][0-9])" "rig;integration"
  solve ${_init}/shot.json --init ${_init}/landmarks/init.json --out ${_init}/solve_checked --check-gradients
  --no-windows --frames 1-2)
set_tests_properties(cli.solve_checks_the_landmark_terms_gradient PROPERTIES FIXTURES_REQUIRED init_solution)
