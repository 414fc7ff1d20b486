# kpam2 libraries, one per part of the paper's Fig. 5, so that a change rebuilds only its part.
#   kpam2_core   notation, errors, robot model + kinematics, sensing, control, interfaces (Eigen, urdfdom)
#   kpam2_sim    the Bullet wall: the only target that sees Bullet headers
#   kpam2_render OSMesa offscreen rendering, meshes through assimp, PNG through OpenCV

add_library(kpam2_core STATIC
  ${CMAKE_BINARY_DIR}/generated/version.cc
  common/error.cc
  robot/robot_model.cc
  robot/kinematics.cc
  sensing/wrench.cc
  sensing/ft_sensor.cc
  control/velocity_controller.cc
  control/torque_controller.cc
  perception/kinematic_tracker.cc
  agent/agent.cc
  agent/insertion_agent.cc
  agent/open_loop_agent.cc
  agent/lego_agent.cc
  agent/wiping_agent.cc
)
target_include_directories(kpam2_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kpam2_core PUBLIC Eigen3::Eigen PRIVATE urdfdom::urdfdom_model)
target_compile_definitions(kpam2_core PUBLIC KPAM2_SOURCE_DIR="${KPAM2_SOURCE_DIR}")

add_library(kpam2_sim STATIC
  sim/world.cc
  sim/bullet_convert.cc
  sim/multibody_builder.cc
  sim/robot_io.cc
)
target_include_directories(kpam2_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kpam2_sim PUBLIC kpam2_core PRIVATE PkgConfig::BULLET)

add_subdirectory(render)

# Glue between the simulator and the renderer: the world as a render scene, and the simulated depth
# cameras' views (perception/depth_view.h, a header-only struct) that perception is handed.
add_library(kpam2_viz STATIC viz/world_scene.cc viz/depth_views.cc)
target_include_directories(kpam2_viz PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kpam2_viz PUBLIC kpam2_sim kpam2_render)
add_subdirectory(objects)
add_subdirectory(experiment)

# The trial runner and the peg-hole task (needs the simulator, the objects, the tables, renders).
add_library(kpam2_experiment STATIC
  experiment/draws.cc
  experiment/peg_hole_task.cc
  experiment/lego_task.cc
  experiment/pick_task.cc
  experiment/task_common.cc
  experiment/wiping_task.cc
  experiment/runner.cc
  experiment/sweep.cc
  experiment/progress.cc
  experiment/merge.cc
  experiment/trial_log.cc
  experiment/trial.cc
)
target_include_directories(kpam2_experiment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kpam2_experiment PUBLIC kpam2_experiment_io kpam2_objects kpam2_viz kpam2_pose kpam2_planning PRIVATE opencv_videoio)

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

