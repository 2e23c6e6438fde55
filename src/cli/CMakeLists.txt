add_executable(saki main.cc robot_commands.cc render_command.cc sim_command.cc skill_commands.cc
                    plan_commands.cc format_commands.cc run_command.cc perception_commands.cc)
target_include_directories(saki PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(saki PRIVATE ${SAKI_WARNINGS})
target_link_libraries(saki PRIVATE saki::eval saki::execution saki::wholebody saki::grounding saki::assembly saki::scene saki::sim saki::robot
                                   saki::skill saki::perception saki::core
                                   CLI11::CLI11 mujoco::mujoco)
set_target_properties(saki PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# Command-line tests: each command runs, writes what it says, and fails clearly (exit status and
# message) on bad input.
function(saki_cli_test name exit_status match)
  add_test(NAME cli_${name}
           COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:saki>;${ARGN}" -DEXIT=${exit_status}
                   "-DMATCH=${match}" -DWORKDIR=${PROJECT_BINARY_DIR}
                   -P ${PROJECT_SOURCE_DIR}/cmake/expect.cmake)
  set_tests_properties(cli_${name} PROPERTIES LABELS "unit;cli")
endfunction()
saki_cli_test(version 0 "saki [0-9]+[.][0-9]+[.][0-9]+" version)
saki_cli_test(help 0 "robot.*render.*sim" --help)
saki_cli_test(robot_check 0 "OK: largest disagreement" robot check --samples 100)
saki_cli_test(sim 0 "OK: maximum tracking error under" sim --seconds 2)
saki_cli_test(render 0 "marker_a" render --world camera_check --camera head_left
              -o cli_test/head.png --depth cli_test/depth.png --seg cli_test/seg.png)
saki_cli_test(render_unknown_world 1 "no_such_world.xml: no such world file" render --world
              no_such_world)
saki_cli_test(render_unknown_camera 1 "no camera named .nope." render --world empty --camera nope)
saki_cli_test(robot_check_missing_file 1 "/nonexistent.xml: MuJoCo could not load" robot check
              --robot /nonexistent.xml)
saki_cli_test(sim_bad_option 2 "seconds" sim --seconds -3)
saki_cli_test(unknown_subcommand 2 "fly" fly)
saki_cli_test(schema 0 "SAKI skill asset" schema skill)
saki_cli_test(schema_unknown 2 "format" schema nothing)
saki_cli_test(validate_bundled 0 "OK .skill .can_disposal., accepted"
              validate ${SAKI_ASSET_DIR}/skills/can_disposal.skill.json
              ${SAKI_ASSET_DIR}/demos/can_disposal.track.json
              ${SAKI_ASSET_DIR}/objects/eraser.object.json)
saki_cli_test(validate_missing 1 "/nonexistent.skill.json: /: cannot open file" validate
              /nonexistent.skill.json)
saki_cli_test(validate_not_saki 1 "not a SAKI file" validate
              ${PROJECT_SOURCE_DIR}/docs/schemas/track.schema.json)
saki_cli_test(validate_not_json 1 "parse error at line 1" validate ${PROJECT_SOURCE_DIR}/.clang-format)
saki_cli_test(demo_track 0 "frames over" demo-track --task wiping --seed 4 -o cli_test/w.track.json)
saki_cli_test(prepare 0 "accepted" prepare --track ${SAKI_ASSET_DIR}/demos/tape_placement.track.json
              --task tape_placement -o cli_test/tape.skill.json --plots cli_test/plots)
saki_cli_test(prepare_wrong_task 1 "the track's object is a .tape." prepare
              --track ${SAKI_ASSET_DIR}/demos/tape_placement.track.json --task can_disposal
              -o cli_test/x.skill.json)

# Assembly and grounding of the bundled L1 task, and their errors.
set(CLI_DATA ${CMAKE_CURRENT_SOURCE_DIR}/test/data)
saki_cli_test(assemble_l1 0 "1-can_disposal.*2-tape_placement.*3-wiping .*then hold" assemble
              --scene ${SAKI_ASSET_DIR}/scenes/l1.scene.json --goal ${SAKI_ASSET_DIR}/goals/l1.goal.json
              --robot-state ${CLI_DATA}/start.robot-state.json -o cli_test/l1.sequence.json)
set_tests_properties(cli_assemble_l1 PROPERTIES FIXTURES_SETUP l1_sequence)
saki_cli_test(ground_l1 0 "3-wiping +wiping +[0-9]+ samples.*plot cli_test/l1.svg" ground
              --sequence cli_test/l1.sequence.json --scene ${SAKI_ASSET_DIR}/scenes/l1.scene.json
              --robot-state ${CLI_DATA}/start.robot-state.json -o cli_test/l1.targets.json
              --plot cli_test/l1.svg)
set_tests_properties(cli_ground_l1 PROPERTIES FIXTURES_SETUP l1_targets FIXTURES_REQUIRED l1_sequence)
saki_cli_test(validate_plans 0 "l1.targets.json: OK .targets of 3 invocations." validate
              ${SAKI_ASSET_DIR}/scenes/l1.scene.json ${SAKI_ASSET_DIR}/goals/l1.goal.json
              ${CLI_DATA}/start.robot-state.json cli_test/l1.sequence.json cli_test/l1.targets.json)
set_tests_properties(cli_validate_plans PROPERTIES FIXTURES_REQUIRED l1_targets)
saki_cli_test(ground_wrong_scene 1 "grounding invocation 1-can_disposal .can_disposal.: the scene has no entity .can_1."
              ground --sequence cli_test/l1.sequence.json --scene ${SAKI_ASSET_DIR}/scenes/s5.scene.json
              -o cli_test/wrong.targets.json)
set_tests_properties(cli_ground_wrong_scene PROPERTIES FIXTURES_REQUIRED l1_sequence)
saki_cli_test(ground_bad_robot_state 1 "bad_yaw.robot-state.json: /yaw: expected a number" ground
              --sequence cli_test/l1.sequence.json --scene ${SAKI_ASSET_DIR}/scenes/l1.scene.json
              --robot-state ${CLI_DATA}/bad_yaw.robot-state.json -o cli_test/bad.targets.json)
set_tests_properties(cli_ground_bad_robot_state PROPERTIES FIXTURES_REQUIRED l1_sequence)
saki_cli_test(assemble_cycle 1 "dependencies form a cycle among: can, tape" assemble
              --scene ${SAKI_ASSET_DIR}/scenes/l1.scene.json --goal ${CLI_DATA}/cycle.goal.json
              -o cli_test/cycle.sequence.json)
saki_cli_test(assemble_missing_entity 1 "goal predicate .pour. .poured.cup_1, tray_1..: the scene has no entity .cup_1."
              assemble --scene ${SAKI_ASSET_DIR}/scenes/s4.scene.json
              --goal ${SAKI_ASSET_DIR}/goals/s5.goal.json -o cli_test/missing.sequence.json)

# Whole-body planning of the L1 can disposal, the plan file, and errors.
saki_cli_test(plan_l1_can 0 "1-can_disposal +ok .*cli_test/l1.plan.json: 1 invocation" plan
              --targets cli_test/l1.targets.json --scene ${SAKI_ASSET_DIR}/scenes/l1.scene.json
              --robot-state ${CLI_DATA}/start.robot-state.json --invocation 1-can_disposal
              -o cli_test/l1.plan.json --plots cli_test/plan_plots)
set_tests_properties(cli_plan_l1_can PROPERTIES FIXTURES_SETUP l1_plan FIXTURES_REQUIRED l1_targets)
saki_cli_test(validate_plan 0 "l1.plan.json: OK .plan of 1 invocations." validate
              cli_test/l1.plan.json)
set_tests_properties(cli_validate_plan PROPERTIES FIXTURES_REQUIRED l1_plan)
saki_cli_test(plan_unknown_invocation 1 "no invocation .nope." plan
              --targets cli_test/l1.targets.json --scene ${SAKI_ASSET_DIR}/scenes/l1.scene.json
              --invocation nope -o cli_test/nope.plan.json)
set_tests_properties(cli_plan_unknown_invocation PROPERTIES FIXTURES_REQUIRED l1_targets)
saki_cli_test(plan_bad_start 1 "short.robot-state.json: /configuration has 3 entries, the robot"
              plan --targets cli_test/l1.targets.json --scene ${SAKI_ASSET_DIR}/scenes/l1.scene.json
              --robot-state ${CLI_DATA}/short.robot-state.json -o cli_test/bad.plan.json)
set_tests_properties(cli_plan_bad_start PROPERTIES FIXTURES_REQUIRED l1_targets)
saki_cli_test(plan_bad_targets 1 "not_targets.json: /format" plan
              --targets ${CLI_DATA}/not_targets.json --scene ${SAKI_ASSET_DIR}/scenes/l1.scene.json
              -o cli_test/bad.plan.json)

# The published schemas (docs/schemas) are what the loaders' field tables generate.
add_test(NAME schemas_current
         COMMAND ${CMAKE_COMMAND} -DSAKI=$<TARGET_FILE:saki> -DDIR=${PROJECT_SOURCE_DIR}/docs/schemas
                 -P ${PROJECT_SOURCE_DIR}/cmake/schemas_current.cmake)
set_tests_properties(schemas_current PROPERTIES LABELS "unit;cli")

# Closed-loop trials in the S4 world (seeds 0, 1, 2): each must run to an outcome, success or a
# named failure (the rate is a finding reported in the note, not something a test hides).
foreach(seed 0 1)
  saki_cli_test(run_s4_seed${seed} 0 "outcome: (success|failure [(])" run --world s4 --seed ${seed}
                -o ${PROJECT_BINARY_DIR}/test_out/run_s4_${seed})
endforeach()
saki_cli_test(run_s4_seed2 0 "truth: .*run_s4_2/truth.jsonl.*outcome: (success|failure [(])" run
              --world s4 --seed 2 --truth -o ${PROJECT_BINARY_DIR}/test_out/run_s4_2
              --plans ${PROJECT_BINARY_DIR}/test_out/run_s4_2/plans)
# The first invocation's plan it sent, with what it was solved from: valid files, and saki plan
# solves them again.
add_test(NAME cli_run_plans
         COMMAND ${CMAKE_COMMAND} -DSAKI=$<TARGET_FILE:saki>
                 -DDIR=${PROJECT_BINARY_DIR}/test_out/run_s4_2/plans
                 -P ${PROJECT_SOURCE_DIR}/cmake/sent_plans_check.cmake)
set_tests_properties(cli_run_plans PROPERTIES LABELS "unit;cli" DEPENDS cli_run_s4_seed2)
saki_cli_test(run_unknown_world 2 "--world: s99 not in" run --world s99)
saki_cli_test(log_plot 0 "wrote .*visual_update.svg.*wrote .*paths.svg" log plot
              ${PROJECT_BINARY_DIR}/test_out/run_s4_0/run.log.jsonl -o ${PROJECT_BINARY_DIR}/test_out/log_plot)
set_tests_properties(cli_log_plot PROPERTIES DEPENDS cli_run_s4_seed0)
saki_cli_test(log_plot_missing 2 "LOG: File does not exist" log plot /nonexistent.jsonl -o x)
saki_cli_test(eval_s4_one 0 "RESULT s4 prepared [01]/1 [(]" eval --suite s4 --trials 1 --seed 3
              -o ${PROJECT_BINARY_DIR}/test_out/eval_s4)

# Perception: a small synthetic recording, its recovery, one pair's disparity, and errors.
saki_cli_test(record_demo 0 "wrote cli_test/demo_pour: [0-9]+ frames 640x480 at 3 Hz, masks of cup_0"
              record-demo --task pouring --seed 2 -o cli_test/demo_pour --rate 3)
set_tests_properties(cli_record_demo PROPERTIES FIXTURES_SETUP demo_pour)
saki_cli_test(recover 0 "wrote cli_test/cup.track.json: .*measured.*entity tray_0 +tray.*against"
              recover cli_test/demo_pour --object cup_0 -o cli_test/cup.track.json
              --truth cli_test/demo_pour/ground_truth.track.json --plots cli_test/cup_plots)
set_tests_properties(cli_recover PROPERTIES FIXTURES_REQUIRED demo_pour)
saki_cli_test(stereo 0 "wrote cli_test/d0.pfm: 640x480, [0-9.]+ % of pixels valid" stereo
              cli_test/demo_pour/frames/000000_left.png cli_test/demo_pour/frames/000000_right.png
              -o cli_test/d0.pfm)
set_tests_properties(cli_stereo PROPERTIES FIXTURES_REQUIRED demo_pour)
saki_cli_test(recover_unknown_object 1 "masks/nope_0 is missing .mask folders: cup_0, table_0, tray_0."
              recover cli_test/demo_pour --object nope_0 --class cup -o cli_test/nope.track.json)
set_tests_properties(cli_recover_unknown_object PROPERTIES FIXTURES_REQUIRED demo_pour)
saki_cli_test(recover_missing_folder 1 "demonstration folder /nonexistent does not exist"
              recover /nonexistent --object can_0 -o cli_test/x.track.json)
saki_cli_test(record_demo_unknown_task 2 "--task: juggling not in" record-demo --task juggling
              -o cli_test/x)
saki_cli_test(record_calibration 0 "wrote 8 chessboard pairs" record-calibration
              -o cli_test/calib --pairs 8 --seed 1)
set_tests_properties(cli_record_calibration PROPERTIES FIXTURES_SETUP calib_pairs)
saki_cli_test(calibrate 0 "wrote cli_test/calib.json: 8 of 8 pairs used, RMS reprojection error 0[.][0-9]+ px.*baseline 0[.]1[12]"
              calibrate --left cli_test/calib/left_*.png --right cli_test/calib/right_*.png
              --board 9x6 --square 0.03 -o cli_test/calib.json)
set_tests_properties(cli_calibrate PROPERTIES FIXTURES_REQUIRED calib_pairs FIXTURES_SETUP calib_file)
saki_cli_test(rectify 0 "wrote 8 rectified pairs to cli_test/rectified" rectify cli_test/calib.json
              --left cli_test/calib/left_*.png --right cli_test/calib/right_*.png -o cli_test/rectified)
set_tests_properties(cli_rectify PROPERTIES FIXTURES_REQUIRED "calib_pairs;calib_file")
saki_cli_test(calibrate_bad_board 1 "--board: expected COLSxROWS inner corners, e.g. 9x6 .found .9by6.."
              calibrate --left x --right y --board 9by6 --square 0.03 -o cli_test/x.json)
saki_cli_test(calibrate_no_files 1 "no file matches ./nonexistent/L[*].png." calibrate
              --left /nonexistent/L*.png --right /nonexistent/R*.png --board 9x6 --square 0.03
              -o cli_test/x.json)
