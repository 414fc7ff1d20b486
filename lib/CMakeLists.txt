# kpam2 libraries, one per part of the paper's Fig. 5, so that a change rebuilds only its part.
#   kpam2_core   notation, errors, robot model + kinematics, sensing, control, interfaces (Eigen, urdfdom)
#   kpam2_sim    the Bullet wall: the only target that sees Bullet headers
#   kpam2_render OSMesa offscreen rendering, meshes through assimp, PNG through OpenCV

add_library(kpam2_core STATIC
  ${CMAKE_BINARY_DIR}/generated/version.cc
  common/child_process.cc
  common/error.cc
  common/json_strict.cc
  common/profile.cc
  common/random.cc
  robot/robot_model.cc
  robot/urdf_transmissions.cc
  robot/kinematics.cc
  robot/ik_branches.cc
  sensing/wrench.cc
  sensing/ft_sensor.cc
  sensing/joint_torque_wrench.cc
  control/velocity_controller.cc
  control/torque_controller.cc
  control/gripper.cc
  perception/kinematic_tracker.cc
  agent/agent.cc
  agent/agent_params.cc
  agent/insertion_agent.cc
  agent/open_loop_agent.cc
  agent/lego_agent.cc
  agent/wiping_agent.cc
  agent/plugin_agent.cc
  agent/process_agent.cc
)
target_include_directories(kpam2_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kpam2_core PUBLIC Eigen3::Eigen ${CMAKE_DL_LIBS}
  PRIVATE urdfdom::urdfdom_model ${TINYXML_LIBRARY} nlohmann_json::nlohmann_json)
target_compile_definitions(kpam2_core PUBLIC KPAM2_SOURCE_DIR="${KPAM2_SOURCE_DIR}")

add_library(kpam2_sim STATIC
  sim/world.cc
  sim/bullet_world.cc
  sim/bullet_profile.cc
  sim/bullet_convert.cc
  sim/multibody_builder.cc
  sim/robot_io.cc
)
target_include_directories(kpam2_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kpam2_sim PUBLIC kpam2_core PRIVATE PkgConfig::BULLET)
# The second engine (issue 21): Debian's libmujoco-dev (scripts/setup.sh installs it). Found by
# header and library: its CMake package names an include directory Debian does not ship.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(MUJOCO_LIBRARY mujoco)
if(MUJOCO_INCLUDE_DIR AND MUJOCO_LIBRARY)
  target_sources(kpam2_sim PRIVATE sim/mujoco_world.cc)
  target_include_directories(kpam2_sim PRIVATE ${MUJOCO_INCLUDE_DIR})
  target_link_libraries(kpam2_sim PRIVATE ${MUJOCO_LIBRARY})
  target_compile_definitions(kpam2_sim PUBLIC KPAM2_HAVE_MUJOCO=1)
  message(STATUS "kpam2: MuJoCo engine with ${MUJOCO_LIBRARY}")
else()
  target_sources(kpam2_sim PRIVATE sim/mujoco_absent.cc)
  message(STATUS "kpam2: no MuJoCo (libmujoco-dev): the MuJoCo engine is not built")
endif()

add_subdirectory(render)

# Glue between the simulator and the renderer: the world as a render scene, and the simulated depth
# cameras' views (perception/depth_view.h, a header-only struct) that perception is handed.
add_library(kpam2_viz STATIC viz/world_scene.cc viz/depth_views.cc)
target_include_directories(kpam2_viz PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kpam2_viz PUBLIC kpam2_sim kpam2_render)
add_subdirectory(objects)

# The experiment, in layers (lib/README.md): the scenario format, the trial records, the tasks
# (tasks/registry.h; one folder each) with the generic trial, the tables, the runner.
#   kpam2_scenario  scenario format: typed structs, strict reading, resolved files, the draws
add_library(kpam2_scenario STATIC
  scenario/json_fields.cc
  scenario/scenario.cc
  scenario/scenario_resolved.cc
  scenario/scenario_start.cc
  scenario/keep_methods.cc
  scenario/scenario_hardware.cc
  scenario/draws.cc
)
target_include_directories(kpam2_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
if(MUJOCO_INCLUDE_DIR AND MUJOCO_LIBRARY)  # sim.engine "mujoco" is accepted only when it is built
  target_compile_definitions(kpam2_scenario PRIVATE KPAM2_HAVE_MUJOCO=1)
endif()
target_link_libraries(kpam2_scenario PUBLIC kpam2_core kpam2_objects nlohmann_json::nlohmann_json)

#   kpam2_results   trials.jsonl records: the failure taxonomy, writing and reading lines
add_library(kpam2_results STATIC results/trial_record.cc results/read_trials.cc)
target_include_directories(kpam2_results PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kpam2_results PUBLIC kpam2_scenario)

#   kpam2_tasks     the Task interface, the registry, the generic trial and every task's folder
add_library(kpam2_tasks STATIC
  tasks/registry.cc
  tasks/trial.cc
  tasks/common/task_common.cc
  tasks/common/pick.cc
  tasks/common/pick_detection.cc
  tasks/common/pick_scene.cc
  tasks/common/trial_log.cc
  tasks/common/contact_profile.cc
  tasks/insertion/insertion_task.cc
  tasks/insertion/task_def.cc
  tasks/lego/lego_task.cc
  tasks/lego/task_def.cc
  tasks/wiping/wiping_task.cc
  tasks/wiping/task_def.cc
)
target_include_directories(kpam2_tasks PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kpam2_tasks PUBLIC kpam2_scenario kpam2_results kpam2_objects kpam2_viz kpam2_pose kpam2_planning
  PRIVATE opencv_videoio)

#   kpam2_report    Tables I and II (Markdown, CSV, LaTeX) from records, the paired comparison of two runs;
#                   task titles from the registry
add_library(kpam2_report STATIC report/tables.cc report/compare.cc report/wrench_spread.cc)
target_include_directories(kpam2_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kpam2_report PUBLIC kpam2_results kpam2_tasks)

#   kpam2_run       the runner: one job (job.h), threads or processes, shards, resume, merge, progress,
#                   replay of one recorded trial, parameter sweeps
add_library(kpam2_run STATIC run/job.cc run/runner.cc run/sweep.cc run/progress.cc run/merge.cc run/replay.cc
  run/param_sweep.cc run/sweep_summary.cc run/output_path.cc)
target_include_directories(kpam2_run PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kpam2_run PUBLIC kpam2_tasks kpam2_report)

# Everything above, for the CLI, the tests and the benches.
add_library(kpam2_experiment INTERFACE)
target_link_libraries(kpam2_experiment INTERFACE kpam2_run)

# Rigid registration for the 6-DOF-pose baseline (Kabsch, mesh sampling, point-to-plane ICP).
# Deliberately not on kpam2_core: Eigen and the header-only nanoflann only, so it builds in seconds.
find_package(nanoflann REQUIRED)
add_library(kpam2_registration STATIC perception/registration.cc)
target_include_directories(kpam2_registration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kpam2_registration PUBLIC Eigen3::Eigen PRIVATE nanoflann::nanoflann)

# kPAM's pick planning (Sec. III-A, ref. [11]): the keypoint target of the held object and the
# top-down grasp from a point cloud. Eigen only.
add_library(kpam2_planning STATIC planning/kpam_target.cc planning/grasp_planner.cc)
target_include_directories(kpam2_planning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kpam2_planning PUBLIC Eigen3::Eigen)

# The 6-DOF-pose baseline's and the pick's perception: the depth camera's noise model and point
# clouds from depth views, and the template registered to them. Takes views, not the world: no
# simulator here (kpam2_experiment renders the views through kpam2_viz). kpam2_render for the
# image and intrinsics types of the views and for the template's mesh (render::LoadMesh).
add_library(kpam2_pose STATIC perception/depth_camera.cc perception/pose_estimator.cc perception/wrist_camera.cc
  perception/keypoint_detector.cc)
target_include_directories(kpam2_pose PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kpam2_pose PUBLIC kpam2_render kpam2_objects kpam2_registration)

