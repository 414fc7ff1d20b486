// The wrist camera of the pick phase (paper Sec. III-A): depth + segmentation views of the scene
// from camera poses the arm's kinematics gives, with the depth camera's noise model, turned into
// the points of one object in W. Sees only the views (perception/depth_view.h), never an
// object's pose.
#pragma once

#include "common/random.h"
#include <vector>

#include "common/notation.h"
#include "perception/camera_params.h"
#include "perception/depth_view.h"

namespace kpam2 {

// The camera on the gripper and its images. The views are rendered with these (the simulation's
// side: width × height px, vertical field of view fov_y_rad, mounted at X_GC); `noise` is what
// SegmentCloud adds.
struct WristCameraParams {
  int width = 640, height = 480;
  double fov_y_rad = 50.0 * M_PI / 180;
  DepthNoiseParams noise;
  // The camera on the gripper: X_GC, looking along G's z from beside the fingers.
  Isometry3 X_GC = DefaultMount();
  static Isometry3 DefaultMount() {
    Isometry3 X = Isometry3::Identity();
    X.translation() = Vector3(0, 0.045, -0.060);  // beside the gripper body, behind the tool point
    return X;
  }
};

// The points p_WP (in W) of the pixels of segment `segment_id` in each of `views`, in view order
// and row by row within a view, after the depth camera's noise `noise` (perception/depth_camera.h)
// is added to each view's exact depth. The noise is drawn from `rng`, view after view.
std::vector<Vector3> SegmentCloud(const std::vector<DepthView>& views, int segment_id, const DepthNoiseParams& noise,
                                  Rng& rng);

}  // namespace kpam2
