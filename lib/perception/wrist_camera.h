// The wrist camera of the pick phase (paper Sec. III-A): depth + segmentation views of the world
// from camera poses the arm's kinematics gives, with the depth camera's noise model, turned into
// the points of one object in W. Sees the world as rendered, never an object's pose.
#pragma once

#include <random>
#include <vector>

#include "common/notation.h"
#include "perception/camera_params.h"
#include "sim/world.h"

namespace kpam2 {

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

// The points of free body `body` seen from each camera pose X_WC (OpenCV convention), in W.
std::vector<Vector3> CaptureBodyCloud(const sim::World& world, int body, const std::vector<Isometry3>& X_WC,
                                      const WristCameraParams& params, std::mt19937_64& rng);

}  // namespace kpam2
