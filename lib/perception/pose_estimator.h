// The 6-DOF-pose baseline's perception (paper Sec. III-B, Table II; kPAM's pose baseline): the
// grasped object is represented by the pose of the category's geometric template. One or more
// depth views of the object in the hand are taken, its pixels unprojected into the gripper frame
// G; the template is placed on the detected keypoint (the same detection the keypoint methods
// use) and refined by point-to-plane ICP against the cloud. The template's own keypoint, carried
// by the estimated pose, is what the policy then uses: shape differences between the instance and
// the template become keypoint error, which is the point of the comparison.
//
// The estimator takes observations, not the world: CameraPoses says where its cameras go, the
// caller renders those views (lib/viz, RenderDepthViews) and hands them to Estimate.
//
// Frames: G gripper (tool) frame, K peg_end, T the template's object frame, C camera, W world.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "objects/object_instance.h"
#include "perception/camera_params.h"
#include "perception/depth_view.h"
#include "perception/registration.h"
#include "render/renderer.h"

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

// The cameras that look at an object in the hand: one pose X_WC (OpenCV convention, up in the
// image is W's z) per view, in the order of `views`, each looking from `distance_m` at the middle
// between the gripper (X_WG, from the robot's kinematics) and the detected keypoint
// (X_GK_detected) from the view's azimuth and elevation. The pose baseline's (below) and the
// keypoint methods' in-hand look (start.in_hand_look) are these.
std::vector<Isometry3> HeldObjectCameraPoses(const std::vector<CameraView>& views, double distance_m,
                                             const Isometry3& X_WG, const Isometry3& X_GK_detected);

class PoseKeypointEstimator {
 public:
  // `template_instance`: the category's template with its render mesh and `keypoint`.
  PoseKeypointEstimator(const objects::ObjectInstance& template_instance, const std::string& keypoint,
                        PoseEstimatorParams params);
  ~PoseKeypointEstimator();

  // Where the cameras go: HeldObjectCameraPoses of params.views and distance_m.
  std::vector<Isometry3> CameraPoses(const Isometry3& X_WG, const Isometry3& X_GK_detected) const;
  // The intrinsics the views are to be rendered with: width × height px, vertical field of view
  // fov_y_rad.
  render::CameraIntrinsics Intrinsics() const;

  // Adds the camera noise drawn from `seed` to the depth of `views` (those of CameraPoses(X_WG,
  // X_GK_detected), in that order, rendered with Intrinsics()), turns the pixels of the held
  // object (segment `segment_id`) into a cloud in G and registers the template to it, initialised
  // on the keypoint detection X_GK_detected. Sees only the views, never the object's true pose.
  GraspedPoseEstimate Estimate(const std::vector<DepthView>& views, int segment_id, const Isometry3& X_WG,
                               const Isometry3& X_GK_detected, std::uint64_t seed) const;

  const std::string& template_name() const { return template_name_; }

 private:
  std::string template_name_;
  Isometry3 X_TK_ = Isometry3::Identity();  // the template's keypoint in its frame
  PoseEstimatorParams p_;
  std::unique_ptr<IcpTarget> target_;
};

}  // namespace kpam2
