// The pick's keypoint detection (tasks/common/pick.h): the scenario's detector, and the keypoint
// methods' second look, at the object in the hand at the closed-loop start.
#pragma once

#include <cstdint>
#include <memory>

#include "perception/keypoint_detector.h"
#include "scenario/scenario.h"
#include "tasks/common/trial_setup.h"

namespace kpam2::experiment {

// The segment id of a held object's pixels: a welded one renders as a robot link, one held by the
// fingers as itself (the pose baseline's look and the in-hand look).
int HeldObjectSegmentId(const sim::World& world, int body);

// The scenario's keypoint detector (start.detector, start.oracle_noise).
std::unique_ptr<KeypointDetector> MakeStartDetector(const StartSpec& start);

// The keypoint methods' look at the object in the hand at the closed-loop start
// (start.in_hand_look), as a GraspedEstimator: the views of the pose baseline's cameras
// (HeldObjectCameraPoses of `cameras`' views and distance, its image size and depth noise), the
// object's points in W, the scenario's keypoint detector (MakeStartDetector(start)) on them —
// the oracle reads the true keypoint X_WO·X_OK_held, its documented role — and X_GK from the
// detection and the gripper pose. Of the detection's relabellings by k·360°/symmetry_order about
// its z the one nearest the pick's estimate is taken, so that the start the pick planned keeps
// its label. Fewer than 200 points of the object in view, or no detection: the pick's estimate
// stays (the detail says so). Noise from `seed`.
GraspedEstimator InHandLook(const PoseBaselineSpec& cameras, const StartSpec& start, const Isometry3& X_OK_held,
                            int symmetry_order, std::uint64_t seed);

}  // namespace kpam2::experiment
