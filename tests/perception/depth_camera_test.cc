// The depth camera's noise model: what each effect does to synthetic depth images.
#include "perception/depth_camera.h"

#include <cmath>

#include <gtest/gtest.h>

namespace kpam2 {
namespace {

render::CameraIntrinsics Intrinsics() { return render::CameraIntrinsics::FromVerticalFov(160, 120, 45 * M_PI / 180); }

DepthNoiseParams Off() {
  DepthNoiseParams p;
  p.edge_jump_m = 0;
  p.edge_dropout_px = 0;
  p.grazing_dropout_rad = 0;
  p.lateral_sigma_px = 0;
  p.axial_sigma_at_1m_m = 0;
  p.disparity_step_px = 0;
  return p;
}

// Mean and standard deviation of the valid pixels' error against `z`.
std::pair<double, double> ErrorStats(const cv::Mat& depth, double z) {
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      const double d = depth.at<float>(v, u);
      if (d <= 0) continue;
      sum += d - z;
      sum2 += (d - z) * (d - z);
      ++n;
    }
  }
  const double mean = sum / n;
  return {mean, std::sqrt(sum2 / n - mean * mean)};
}

TEST(DepthCamera, AxialNoiseGrowsWithDepthSquared) {
  DepthNoiseParams p = Off();
  p.axial_sigma_at_1m_m = 0.0015;
  kpam2::Rng rng(3);
  const auto near = ErrorStats(AddDepthNoise(cv::Mat(120, 160, CV_32FC1, cv::Scalar(0.5)), Intrinsics(), p, rng), 0.5);
  const auto far = ErrorStats(AddDepthNoise(cv::Mat(120, 160, CV_32FC1, cv::Scalar(1.0)), Intrinsics(), p, rng), 1.0);
  EXPECT_NEAR(near.second, 0.0015 * 0.25, 0.0015 * 0.25 * 0.05);
  EXPECT_NEAR(far.second, 0.0015, 0.0015 * 0.05);
  EXPECT_NEAR(near.first, 0.0, 1e-5);  // unbiased
}

TEST(DepthCamera, DisparityQuantisationGivesDiscreteDepths) {
  DepthNoiseParams p = Off();
  p.baseline_m = 0.05;
  p.disparity_step_px = 0.125;
  kpam2::Rng rng(1);
  const render::CameraIntrinsics k = Intrinsics();
  cv::Mat depth(120, 160, CV_32FC1);
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) depth.at<float>(v, u) = static_cast<float>(0.3 + 1e-5 * (u + 160 * v));
  const cv::Mat q = AddDepthNoise(depth, k, p, rng);
  const double fb = k.fx * p.baseline_m;
  for (int v = 0; v < q.rows; ++v) {
    for (int u = 0; u < q.cols; ++u) {
      const double z = q.at<float>(v, u), d = fb / z / p.disparity_step_px;
      ASSERT_NEAR(d, std::round(d), 1e-3) << "a disparity off the 1/8 px grid";
      const double z0 = depth.at<float>(v, u), step = z0 * z0 / fb * p.disparity_step_px;  // dz = z² / (f b) · dd
      ASSERT_LE(std::abs(z - z0), 0.5 * step * 1.01);
    }
  }
}

TEST(DepthCamera, PixelsAtDepthEdgesReadNothing) {
  DepthNoiseParams p = Off();
  p.edge_jump_m = 0.004;
  p.edge_dropout_px = 1;
  cv::Mat depth(120, 160, CV_32FC1, cv::Scalar(0.5));
  depth.colRange(80, 160).setTo(0.55);  // a 5 cm step between columns 79 and 80
  kpam2::Rng rng(1);
  const cv::Mat out = AddDepthNoise(depth, Intrinsics(), p, rng);
  for (int v = 1; v < 119; ++v) {
    EXPECT_EQ(out.at<float>(v, 79), 0.0f);
    EXPECT_EQ(out.at<float>(v, 80), 0.0f);
    EXPECT_FLOAT_EQ(out.at<float>(v, 77), 0.5f);
    EXPECT_FLOAT_EQ(out.at<float>(v, 82), 0.55f);
  }
}

// A plane through (0, 0, z0) whose normal is tilted by `tilt` from the optical axis, as depth.
cv::Mat TiltedPlane(const render::CameraIntrinsics& k, double z0, double tilt) {
  cv::Mat depth(k.height, k.width, CV_32FC1);
  const Vector3 n(std::sin(tilt), 0, -std::cos(tilt));
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Vector3 ray((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);  // z = 1
      depth.at<float>(v, u) = static_cast<float>(n.dot(Vector3(0, 0, z0)) / n.dot(ray));
    }
  }
  return depth;
}

TEST(DepthCamera, SurfacesSeenEdgeOnReadNothing) {
  DepthNoiseParams p = Off();
  p.grazing_dropout_rad = 75 * M_PI / 180;
  const render::CameraIntrinsics k = Intrinsics();
  kpam2::Rng rng(1);
  const cv::Mat steep = AddDepthNoise(TiltedPlane(k, 0.5, 84 * M_PI / 180), k, p, rng);
  const cv::Mat gentle = AddDepthNoise(TiltedPlane(k, 0.5, 30 * M_PI / 180), k, p, rng);
  EXPECT_EQ(steep.at<float>(60, 80), 0.0f);   // 84° from the ray at the image centre
  EXPECT_GT(gentle.at<float>(60, 80), 0.0f);  // 30°
  EXPECT_GT(cv::countNonZero(gentle), 0.95 * gentle.total());
}

TEST(DepthCamera, SameSeedSameImage) {
  const DepthNoiseParams p;  // everything on
  const render::CameraIntrinsics k = Intrinsics();
  const cv::Mat depth = TiltedPlane(k, 0.4, 0.3);
  kpam2::Rng a(9), b(9);
  const cv::Mat x = AddDepthNoise(depth, k, p, a), y = AddDepthNoise(depth, k, p, b);
  EXPECT_EQ(cv::norm(x, y, cv::NORM_INF), 0.0);
}

TEST(DepthCamera, UnprojectsTheSegmentsPixels) {
  const render::CameraIntrinsics k = Intrinsics();
  cv::Mat depth(k.height, k.width, CV_32FC1, cv::Scalar(0.5));
  cv::Mat seg(k.height, k.width, CV_32SC1, cv::Scalar(-1));
  seg.at<int32_t>(10, 20) = 7;
  seg.at<int32_t>(11, 20) = 7;
  depth.at<float>(11, 20) = 0;  // no return: not a point
  const auto points = UnprojectSegment(depth, seg, 7, k);
  ASSERT_EQ(points.size(), 1u);
  EXPECT_NEAR(points[0].z(), 0.5, 1e-7);
  const Eigen::Vector2d uv = k.Project(points[0]);
  EXPECT_NEAR(uv.x(), 20, 1e-5);
  EXPECT_NEAR(uv.y(), 10, 1e-5);
}

}  // namespace
}  // namespace kpam2
