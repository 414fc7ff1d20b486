// SegmentCloud (lib/perception/wrist_camera.h): the pixels of one segment of synthetic depth
// views, no renderer and no world, unprojected into W; the noise drawn view after view.
#include "perception/wrist_camera.h"

#include <cmath>

#include <gtest/gtest.h>

namespace kpam2 {
namespace {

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

// A wall `z` m in front of the camera at X_WC; the pixels of rows [40, 80) × columns [60, 100)
// are segment 3, the others segment 1.
DepthView Wall(double z, const Isometry3& X_WC) {
  DepthView v;
  v.intrinsics = render::CameraIntrinsics::FromVerticalFov(160, 120, 45 * M_PI / 180);
  v.depth = cv::Mat(120, 160, CV_32FC1, cv::Scalar(z));
  v.segmentation = cv::Mat(120, 160, CV_32SC1, cv::Scalar(1));
  v.segmentation(cv::Rect(60, 40, 40, 40)).setTo(3);
  v.X_WC = X_WC;
  return v;
}

Isometry3 Pose(double yaw, const Vector3& p) {
  Isometry3 X = Isometry3::Identity();
  X.linear() = Eigen::AngleAxisd(yaw, Vector3::UnitZ()).toRotationMatrix();
  X.translation() = p;
  return X;
}

TEST(SegmentCloud, ThePixelsOfTheSegmentAreUnprojectedIntoW) {
  const std::vector<DepthView> views = {Wall(0.5, Pose(0.3, Vector3(0.1, 0.2, 0.3))),
                                        Wall(0.8, Pose(-1.0, Vector3(0.5, -0.1, 0.2)))};
  kpam2::Rng rng(1);
  const std::vector<Vector3> cloud_W = SegmentCloud(views, 3, Off(), rng);
  ASSERT_EQ(cloud_W.size(), 2u * 40 * 40);
  for (size_t i = 0; i < cloud_W.size(); ++i) {
    const DepthView& v = views[i / 1600];  // view after view
    const Vector3 p_C = v.X_WC.inverse() * cloud_W[i];
    EXPECT_NEAR(p_C.z(), v.depth.at<float>(0, 0), 1e-6);
    const int row = static_cast<int>(i % 1600) / 40 + 40, col = static_cast<int>(i % 1600) % 40 + 60;  // row by row
    const Eigen::Vector2d uv = v.intrinsics.Project(p_C);
    EXPECT_NEAR(uv.x(), col, 1e-6);
    EXPECT_NEAR(uv.y(), row, 1e-6);
  }
  EXPECT_TRUE(SegmentCloud(views, 2, Off(), rng).empty());
}

// The noise of view k is drawn after view k − 1's, from the one generator: two views at once give
// the cloud of the first followed by that of the second.
TEST(SegmentCloud, TheNoiseIsDrawnViewAfterView) {
  const std::vector<DepthView> views = {Wall(0.5, Pose(0.3, Vector3(0.1, 0.2, 0.3))),
                                        Wall(0.8, Pose(-1.0, Vector3(0.5, -0.1, 0.2)))};
  const DepthNoiseParams noise;  // the default camera
  kpam2::Rng together(7), apart(7);
  const std::vector<Vector3> both = SegmentCloud(views, 3, noise, together);
  std::vector<Vector3> one_by_one = SegmentCloud({views[0]}, 3, noise, apart);
  const std::vector<Vector3> second = SegmentCloud({views[1]}, 3, noise, apart);
  one_by_one.insert(one_by_one.end(), second.begin(), second.end());
  ASSERT_EQ(both.size(), one_by_one.size());
  for (size_t i = 0; i < both.size(); ++i) EXPECT_EQ(both[i], one_by_one[i]) << i;
  EXPECT_EQ(together.Next(), apart.Next());
  // And the noise is there: the first view's points do not all lie on its wall.
  kpam2::Rng rng(7);
  int off_wall = 0;
  for (const Vector3& p_W : SegmentCloud({views[0]}, 3, noise, rng)) {
    off_wall += std::abs((views[0].X_WC.inverse() * p_W).z() - 0.5) > 1e-6;
  }
  EXPECT_GT(off_wall, 100);
}

}  // namespace
}  // namespace kpam2
