// A simulated depth camera for the 6-DOF-pose baseline (paper Sec. III-B): the renderer's exact
// metric depth turned into what a structured-light / active-stereo camera delivers, and the
// object's pixels unprojected into a point cloud.
//
// Frames: C the camera (OpenCV convention: x right, y down, z along the optical axis), W world.
// The noise model, applied in this order to each pixel of the exact depth z(u, v):
//   1. dropouts at depth edges: pixels within edge_dropout_px of a jump larger than
//      edge_jump_m between neighbours read 0 (no return) — the mixed pixels a real camera drops;
//   2. dropouts at grazing angles: where the surface normal is more than grazing_dropout_rad
//      from the viewing ray, 0;
//   3. lateral noise: the value is taken from a neighbour displaced by a Gaussian offset of
//      lateral_sigma_px per axis (rounded), as block matching misplaces depth across edges;
//   4. axial noise: Gaussian with σ = axial_sigma_at_1m_m · (z / 1 m)², the z² growth of
//      triangulation error;
//   5. disparity quantisation: z = f·b / d with d rounded to multiples of disparity_step_px
//      (f the focal length in pixels, b the baseline).
// A parameter of 0 switches its effect off. Randomness only from the rng passed in.
#pragma once

#include "common/random.h"
#include <vector>

#include <opencv2/core.hpp>

#include "common/notation.h"
#include "perception/camera_params.h"
#include "render/renderer.h"

namespace kpam2 {


// The noisy depth image (CV_32FC1, 0 = no return) from the exact one.
cv::Mat AddDepthNoise(const cv::Mat& depth, const render::CameraIntrinsics& intrinsics, const DepthNoiseParams& params,
                      Rng& rng);

// The points p_CP (in C) of the pixels whose segmentation equals `id` and whose depth is valid,
// row by row; every `stride`-th such pixel in each direction.
std::vector<Vector3> UnprojectSegment(const cv::Mat& depth, const cv::Mat& segmentation, int id,
                                      const render::CameraIntrinsics& intrinsics, int stride = 1);

}  // namespace kpam2
