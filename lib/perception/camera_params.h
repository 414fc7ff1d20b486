// Parameters of the simulated depth camera of the pose baseline (no OpenCV here, so that the
// scenario structs can hold them): the noise model (see depth_camera.h for what each does) and
// the views it takes of the grasped object.
#pragma once

#include <cmath>

namespace kpam2 {

struct DepthNoiseParams {
  double edge_jump_m = 0.004;           // a depth jump this large between neighbours is an edge (m)
  int edge_dropout_px = 1;              // pixels within this of an edge read 0
  double grazing_dropout_rad = 75.0 * M_PI / 180;  // surface seen more obliquely than this reads 0
  double lateral_sigma_px = 0.3;        // σ of the lateral displacement per axis (px)
  double axial_sigma_at_1m_m = 0.0015;  // σ of the axial noise at 1 m; grows with z² (m)
  double baseline_m = 0.05;             // stereo / projector baseline (m)
  double disparity_step_px = 0.125;     // subpixel resolution of the disparity (px)
};

// One camera view of the grasped object: the camera looks at the middle between the gripper and
// the detected keypoint from a distance, from the direction given by azimuth (about world z,
// 0 = from +x, in front of the robot) and elevation (above the horizontal).
struct CameraView {
  double azimuth_rad = 0;
  double elevation_rad = 25.0 * M_PI / 180;
};

}  // namespace kpam2
