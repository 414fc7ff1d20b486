// From a placement on the table to the start of the closed-loop phase (paper Fig. 5, Sec. II-B,
// III-A; kPAM [11]): the wrist camera looks at the object, a detector finds its keypoint in W, a
// top-down grasp is planned from the cloud and executed in Bullet (the fingers close on the free
// object and the contact decides where it sits in the hand; once it has come up with the
// gripper, the tight-grasp assumption fixes it there), X_GK is computed from the detection and
// the gripper pose from kinematics, and the kPAM target (planning/kpam_target.h) moves the
// keypoint to the closed-loop start above the perceived fixture along a collision-checked
// joint-space path (lift, transfer, descend). Ground truth only builds the world and is read by
// the oracle detector (its documented role) and for nothing the methods act on: every collision
// check (the views, the approach, the transfer) is against a planning scene built from what the
// method perceives — the table, the fixture's model at its perceived pose, and the object as the
// camera saw it (its cloud, voxelised into small spheres; once held, also the box around the
// cloud and its shadow on the table), carried in the hand as the grasp left it, by kinematics.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "scenario/draws.h"
#include "scenario/scenario.h"
#include "results/trial_record.h"
#include "objects/object_instance.h"
#include "perception/camera_params.h"
#include "perception/keypoint_detector.h"
#include "perception/wrist_camera.h"
#include "planning/grasp_planner.h"
#include "robot/robot_model.h"
#include "sim/world.h"

namespace kpam2::experiment {

struct InstanceObjects;

struct PickSetup {
  const objects::ObjectInstance* object = nullptr;
  const objects::ObjectInstance* fixture = nullptr;
  std::string held_keypoint = "peg_end";
  Isometry3 X_WO_table = Isometry3::Identity();  // where the object is put (it settles from there)
  double settle_s = 0.4;                         // how long it is left to settle before the camera looks
  Isometry3 X_WH = Isometry3::Identity();        // the fixture body, true (the world)
  Isometry3 X_WH_est = Isometry3::Identity();    // the fixture body as perceived (the planning scene)
  // The closed-loop start as the method perceives it: where the held keypoint is to be
  // (PegStartPose, WipingStartPose of the perceived fixture). The kPAM target meets its
  // position, its z axis and its x axis.
  Isometry3 X_WK_start_est = Isometry3::Identity();
  int symmetry_order = 1;                        // the task is the same with the object turned by
                                                 // 360°/n about K's z (the target may relabel K so)
  Vector3 look_at_W = Vector3(0.45, -0.25, 0.03);  // the pick region's centre: where the camera looks
  std::vector<CameraView> views;                 // around look_at_W (azimuth about z, elevation)
  double view_distance_m = 0.30;
  WristCameraParams camera;
  const KeypointDetector* detector = nullptr;
  planning::GripperGeometry gripper;
  double grip_force_N = 20;                      // each finger's closing force (a force-controlled gripper)
  // After the lift: held by the fingers with grip_force_N through the transfer (friction decides
  // whether it stays), or welded to the gripper where it came up (gripper.hold "weld").
  bool held_by_fingers = false;
  // A lying object (as detected) is first stood up on the table and let go, then picked standing
  // (only when held by the fingers: a welded one cannot be let go); otherwise it is held at its end.
  bool regrasp_lying = false;
  sim::WorldParams sim;
  std::uint64_t seed = 0;                        // camera noise and the detector's draws
};

struct PickOutcome {
  bool ok = false;
  Failure failure = Failure::kNone;       // kGraspFailed, kObjectDropped, kIkFailed, kCollisionInTransit, …
  std::string detail;
  Isometry3 X_GO = Isometry3::Identity();      // the achieved grasp at the start (true; builds the next world)
  Isometry3 X_GK_est = Isometry3::Identity();  // what the methods use: detection × kinematics
  double keypoint_turn_rad = 0;           // X_GK_est is the detection's keypoint turned by this about its
                                          // z (a symmetric fit's relabelling; the truth to compare with likewise)
  std::optional<Isometry3> X_WK_detected;        // the detection (none: the detector found nothing)
  Isometry3 X_WK_true = Isometry3::Identity();    // the truth at detection
  double detection_error_rad = 0;         // their angle, up to the fit's symmetry (symmetry_order)
  int cloud_points = 0;
  double finger_q = 0;                    // each finger's joint position at the start
  bool regrasped = false;                 // the object was found lying and stood up first (regrasp_lying)
  VectorX q_end;                          // the arm at the closed-loop start
  double sim_time_s = 0;                  // simulated from home to the end (or to the failure)
};

PickOutcome RunPickAndPlace(const RobotModel& robot, const PickSetup& setup);

// The turns about its axis (rad, in [0, 2π)) a lying object stood up on the table (start.lying_pick
// "regrasp") is tried at, in order: the smallest first.
std::vector<double> StandUpTurnOrder();


// The pick of a scenario's trial that starts on the table (start.mode on_table): the object
// (inst.held: peg, drive, brick or eraser; `symmetry_order` its fit's, Task::SymmetryOrder) at a pose drawn from the start region on its own stream
// of the trial seed (the grasped-start draws stay as they were), its `held_keypoint` found by the
// scenario's detector, the fixture body (inst.fixture) at X_WH (perceived at X_WH_est), the
// closed-loop start X_WK_start_est from the perceived fixture; then RunPickAndPlace.
PickOutcome RunScenarioPick(const Scenario& s, const InstanceObjects& inst, const RobotModel& robot,
                            const std::string& held_keypoint, int symmetry_order, const Isometry3& X_WH,
                            const Isometry3& X_WH_est, const Isometry3& X_WK_start_est, const TrialDraws& d);

}  // namespace kpam2::experiment
