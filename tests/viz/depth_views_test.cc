// The simulated depth cameras (lib/viz/depth_views.h): the world rendered into the views
// perception is handed, with metric depth and the segmentation ids of viz/world_scene.h.
#include "viz/depth_views.h"

#include <gtest/gtest.h>

#include "robot/robot_model.h"
#include "viz/world_scene.h"

namespace kpam2::viz {
namespace {

TEST(DepthViews, ABoxSeenFromAboveReadsItsBodyIdAtTheDistanceOfItsTop) {
  const RobotModel robot = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  sim::World world(robot, Isometry3::Identity(), sim::WorldParams{});
  world.SetRobotState(VectorX::Zero(robot.num_positions()), VectorX::Zero(robot.num_positions()));
  sim::BodySpec box;  // static (mass 0), 0.1 m cube, its top at z = 0.1 m
  box.name = "box";
  Geometry g;
  g.shape = Geometry::Shape::kBox;
  g.size = Vector3(0.1, 0.1, 0.1);
  box.collision = {g};
  box.X_WO.translation() = Vector3(0.6, 0, 0.05);
  const int body = world.AddBody(box);

  const std::vector<Isometry3> X_WC = {
      render::LookAt(Vector3(0.6, 0, 0.6), Vector3(0.6, 0, 0.05), Vector3::UnitX()),  // down at the box
      render::LookAt(Vector3(1.6, 0, 0.6), Vector3(0, 0, 0.5)),                         // at the arm
  };
  const auto intrinsics = render::CameraIntrinsics::FromVerticalFov(160, 120, 45 * M_PI / 180);
  const std::vector<DepthView> views = RenderDepthViews(world, X_WC, intrinsics);
  ASSERT_EQ(views.size(), 2u);
  for (size_t i = 0; i < views.size(); ++i) {
    EXPECT_TRUE(views[i].X_WC.matrix() == X_WC[i].matrix());
    EXPECT_EQ(views[i].intrinsics.width, 160);
    EXPECT_EQ(views[i].intrinsics.fy, intrinsics.fy);
    ASSERT_EQ(views[i].depth.type(), CV_32FC1);
    ASSERT_EQ(views[i].segmentation.type(), CV_32SC1);
    EXPECT_EQ(views[i].depth.size(), cv::Size(160, 120));
  }
  const DepthView& top = views[0];
  EXPECT_EQ(top.segmentation.at<int32_t>(60, 80), BodySegmentId(body));
  EXPECT_NEAR(top.depth.at<float>(60, 80), 0.5, 1e-4);  // camera at 0.6 m, the top at 0.1 m

  // Every id the arm's view reads is the background, the box or one of the arm's links.
  int link_pixels = 0;
  const DepthView& arm = views[1];
  for (int v = 0; v < arm.segmentation.rows; ++v) {
    for (int u = 0; u < arm.segmentation.cols; ++u) {
      const int id = arm.segmentation.at<int32_t>(v, u);
      if (id == -1 || id == BodySegmentId(body)) continue;
      const int link = id - RobotLinkSegmentId(0);
      ASSERT_GE(link, 0) << id;
      ASSERT_LT(link, static_cast<int>(robot.links().size())) << id;
      EXPECT_GT(arm.depth.at<float>(v, u), 0.0f);
      ++link_pixels;
    }
  }
  EXPECT_GT(link_pixels, 100);
}

}  // namespace
}  // namespace kpam2::viz
