include(GoogleTest)

# Tests mirror lib/: one executable per library so that a change relinks only its tests.
add_executable(core_test
  robot/robot_model_test.cc
  robot/kinematics_test.cc
  robot/ik_branches_test.cc
  sensing/wrench_test.cc
  sensing/ft_sensor_test.cc
  common/random_test.cc
  common/text_test.cc
  common/child_process_test.cc
  common/profile_test.cc
  control/velocity_controller_test.cc
  control/torque_controller_test.cc
  perception/kinematic_tracker_test.cc
  agent/wiping_agent_test.cc
  agent/agent_params_test.cc
  agent/insertion_agent_test.cc
)
target_link_libraries(core_test PRIVATE kpam2_core GTest::gtest_main)
target_compile_definitions(core_test PRIVATE KPAM2_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(core_test DISCOVERY_TIMEOUT 60)

add_executable(sim_test
  sim/bullet_convert_test.cc
  sim/world_test.cc
  sim/grasp_test.cc
  sim/insertion_test.cc
  sim/control_in_sim_test.cc
)
# The wall's own tests may see Bullet (to check the conversions and the linked precision).
target_link_libraries(sim_test PRIVATE kpam2_sim PkgConfig::BULLET GTest::gtest_main)
gtest_discover_tests(sim_test DISCOVERY_TIMEOUT 60)

add_test(NAME cli_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:kpam2> ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME plot_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/plot_test.sh $<TARGET_FILE:kpam2> ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME report_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/report_test.sh $<TARGET_FILE:kpam2> ${CMAKE_CURRENT_SOURCE_DIR}/data)

add_subdirectory(render)
add_subdirectory(objects)

# The scenario format, the records, the tables (no simulation).
add_executable(scenario_test scenario/scenario_test.cc scenario/draws_test.cc results/trial_record_test.cc
  report/tables_test.cc report/compare_test.cc report/wrench_spread_test.cc)
target_include_directories(scenario_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scenario_test PRIVATE kpam2_experiment GTest::gtest_main)
gtest_discover_tests(scenario_test DISCOVERY_TIMEOUT 60)

# The tasks (each task's trial in Bullet, the pick) and the runner.
add_executable(tasks_test tasks/insertion/peg_hole_task_test.cc tasks/insertion/usb_port_test.cc
  tasks/lego/lego_block_test.cc tasks/common/pick_test.cc tasks/common/contact_profile_test.cc tasks/wiping/wiping_test.cc run/runner_test.cc
  run/param_sweep_test.cc)
target_include_directories(tasks_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tasks_test PRIVATE kpam2_experiment opencv_videoio GTest::gtest_main)
gtest_discover_tests(tasks_test DISCOVERY_TIMEOUT 60)
add_test(NAME sweep_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep_test.sh $<TARGET_FILE:kpam2> ${CMAKE_CURRENT_SOURCE_DIR}/data)
# Parameter sweeps (kpam2 sweep): kill -9 + resume and shards + merge give the same sweep.csv.
add_test(NAME param_sweep_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/param_sweep_test.sh $<TARGET_FILE:kpam2> ${CMAKE_CURRENT_SOURCE_DIR}/data)
# Physical sanity on small sweeps: open-loop failure vs clearance, closed-loop failure vs noise.
add_test(NAME sweep_sanity_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep_sanity_test.sh $<TARGET_FILE:kpam2> ${CMAKE_CURRENT_SOURCE_DIR}/data)
# Faults during a run: --isolate, the test-only KPAM2_INJECT_FAULT, diverging simulations.
add_test(NAME isolate_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/isolate_test.sh $<TARGET_FILE:kpam2> ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME schema_test COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/schema/schema_test.py $<TARGET_FILE:kpam2>)
# kpam2 compare (paired outcomes of two runs) and kpam2 replay (one recorded trial again, with its video).
add_test(NAME compare_replay_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/compare_replay_test.sh $<TARGET_FILE:kpam2> ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME bad_input_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_input_test.sh $<TARGET_FILE:kpam2> ${CMAKE_CURRENT_SOURCE_DIR}/data)

# Tests that start the kpam2 binary hundreds of times: run by .ci/run (ctest -L slow), not by
# scripts/test.sh, which keeps the quick-start test command short.
set_tests_properties(schema_test bad_input_test PROPERTIES LABELS slow)

# Registration (ICP baseline): only the small kpam2_registration library.
add_executable(registration_test perception/registration_test.cc)
target_include_directories(registration_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(registration_test PRIVATE kpam2_registration GTest::gtest_main)
gtest_discover_tests(registration_test DISCOVERY_TIMEOUT 60)

# Perception from depth views (noise model, clouds, the pose baseline): no simulator; the views of
# the pose test are rendered through kpam2_render alone.
add_executable(pose_test perception/depth_camera_test.cc perception/wrist_camera_test.cc perception/pose_estimator_test.cc)
target_link_libraries(pose_test PRIVATE kpam2_pose GTest::gtest_main)
gtest_discover_tests(pose_test DISCOVERY_TIMEOUT 60)


# The simulated depth cameras: the world rendered into perception's views (lib/viz).
add_executable(viz_test viz/depth_views_test.cc)
target_link_libraries(viz_test PRIVATE kpam2_viz GTest::gtest_main)
gtest_discover_tests(viz_test DISCOVERY_TIMEOUT 60)

# kPAM pick planning (keypoint target, grasp planner): Eigen only.
add_executable(planning_test planning/planning_test.cc)
target_link_libraries(planning_test PRIVATE kpam2_planning GTest::gtest_main)
gtest_discover_tests(planning_test DISCOVERY_TIMEOUT 60)

# A toy task added by its own file and one registry line (tests/tasks/), and the layout's rules.
add_executable(toy_task_test tasks/toy_task_test.cc)
target_link_libraries(toy_task_test PRIVATE kpam2_experiment GTest::gtest_main)
gtest_discover_tests(toy_task_test DISCOVERY_TIMEOUT 60)
add_test(NAME layout_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/arch/layout_test.sh $<TARGET_FILE:kpam2> ${CMAKE_SOURCE_DIR})

# Plug-in agents (lib/agent/kpam2_agent_abi.h): the built-in closed loop behind the ABI gives the
# built-in's records; a misbehaving plug-in is exit 2 at load, or an agent_error / crash record.
add_library(kpam2_faulty_agent MODULE data/plugins/faulty_agent.cc)
target_include_directories(kpam2_faulty_agent PRIVATE ${PROJECT_SOURCE_DIR}/lib)
add_library(kpam2_wrong_abi_agent MODULE data/plugins/faulty_agent.cc)
target_include_directories(kpam2_wrong_abi_agent PRIVATE ${PROJECT_SOURCE_DIR}/lib)
target_compile_definitions(kpam2_wrong_abi_agent PRIVATE KPAM2_TEST_ABI_VERSION=99)
add_test(NAME plugin_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/plugin_test.sh $<TARGET_FILE:kpam2>
  ${CMAKE_CURRENT_SOURCE_DIR}/data $<TARGET_FILE:kpam2_insertion_plugin> $<TARGET_FILE:kpam2_faulty_agent>
  $<TARGET_FILE:kpam2_wrong_abi_agent>)
# Process agents (the line-JSON protocol): the Python example and every misbehaving-agent case.
add_test(NAME process_agent_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/process_agent_test.sh $<TARGET_FILE:kpam2>
  ${CMAKE_CURRENT_SOURCE_DIR}/data)
