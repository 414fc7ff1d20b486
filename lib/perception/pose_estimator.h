// The 6-DOF-pose baseline's perception (paper Sec. III-B, Table II; kPAM's pose baseline): the
// grasped object is represented by the pose of the category's geometric template. One or more
// depth views of the object in the hand are taken, its pixels unprojected into the gripper frame
// G; the template is placed on the detected keypoint (the same detection the keypoint methods
// use) and refined by point-to-plane ICP against the cloud. The template's own keypoint, carried
// by the estimated pose, is what the policy then uses: shape differences between the instance and
// the template become keypoint error, which is the point of the comparison.
//
// Frames: G gripper (tool) frame, K peg_end, T the template's object frame, C camera, W world.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "objects/object_instance.h"
#include "perception/depth_camera.h"
#include "perception/registration.h"
#include "sim/world.h"

namespace kpam2 {


struct PoseEstimatorParams {
  int width = 640, height = 480;         // image size (px)
  double fov_y_rad = 45.0 * M_PI / 180;  // vertical field of view
  double distance_m = 0.30;              // camera to the object (m)
  std::vector<CameraView> views{CameraView{}};
  DepthNoiseParams noise;
  int template_points = 10000;           // points sampled on the template's surface
  int max_cloud_points = 5000;           // the observed cloud is thinned to at most this many
  int min_cloud_points = 200;            // fewer observed points: no estimate
  // The template differs from the instance by design, so a fit is accepted when ICP settled
  // without running away even if it explains only part of the cloud (fitness ≥ 0.25, RMSE ≤ 3 mm):
  // a pose pipeline acts on its best fit, and what the mismatch costs shows in the trial.
  IcpParams icp = BaselineIcpParams();
  static IcpParams BaselineIcpParams() {
    IcpParams p;
    p.max_iterations_per_stage = 60;
    p.min_fitness = 0.25;
    p.max_rmse_m = 0.003;
    // A round instance may turn freely about its axis against the template: no bound on the
    // rotation ICP makes from the keypoint start, only on the translation.
    p.max_correction_rad = M_PI;
    p.max_correction_m = 0.03;
    return p;
  }
};

struct GraspedPoseEstimate {
  bool ok = false;                // the registration converged; X_GK is meaningful
  std::string detail;             // why not, when not
  Isometry3 X_GK = Isometry3::Identity();  // the template's keypoint carried by the estimated pose
  int cloud_points = 0;           // observed points used
  int iterations = 0;
  double fitness = 0;             // fraction of observed points with a template correspondence
  double rmse_m = 0;
};

class PoseKeypointEstimator {
 public:
  // `template_instance`: the category's template with its render mesh and `keypoint`.
  PoseKeypointEstimator(const objects::ObjectInstance& template_instance, const std::string& keypoint,
                        PoseEstimatorParams params);
  ~PoseKeypointEstimator();

  // Renders the views of `world` as it is (the object attached to the arm as robot link
  // `object_link`), adds the camera noise drawn from `seed`, and registers the template. X_WG is
  // the gripper pose from the robot's kinematics, X_GK_detected the keypoint detection used as the
  // initial alignment. Never reads the object's true pose.
  GraspedPoseEstimate Estimate(const sim::World& world, int object_link, const Isometry3& X_WG,
                               const Isometry3& X_GK_detected, std::uint64_t seed) const;

  const std::string& template_name() const { return template_name_; }

 private:
  std::string template_name_;
  Isometry3 X_TK_ = Isometry3::Identity();  // the template's keypoint in its frame
  PoseEstimatorParams p_;
  std::unique_ptr<IcpTarget> target_;
};

}  // namespace kpam2
