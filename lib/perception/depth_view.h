// One depth camera's observation, as perception receives it: the images and where the camera was.
// Whoever simulates the cameras (lib/viz, RenderDepthViews) makes them; perception never sees the
// world that was rendered.
//
// Frames: C the camera (OpenCV convention: x right, y down, z along the optical axis), W world.
#pragma once

#include <opencv2/core.hpp>

#include "common/notation.h"
#include "render/renderer.h"

namespace kpam2 {

struct DepthView {
  // CV_32FC1, intrinsics.height × width: z of the surface point in C (m, along the optical axis,
  // not the ray length), exact (no camera noise yet); 0 where nothing is seen.
  cv::Mat depth;
  // CV_32SC1, the same size: the segment id seen at each pixel, -1 for background. What an id
  // stands for is the producer's (lib/viz: viz::BodySegmentId, viz::RobotLinkSegmentId).
  cv::Mat segmentation;
  // Pinhole intrinsics of both images (px) and their depth range (m).
  render::CameraIntrinsics intrinsics;
  // The camera's pose in W at the time of the images.
  Isometry3 X_WC = Isometry3::Identity();
};

}  // namespace kpam2
