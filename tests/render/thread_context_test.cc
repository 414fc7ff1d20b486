// Tests for render::ThreadContext (lib/render/thread_context.h): one context per thread, resized
// to the size asked, and rendering in it the same bytes as in a context made for that size.
#include <cmath>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

#include "render/mesh.h"
#include "render/renderer.h"
#include "render/thread_context.h"

namespace kpam2::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Isometry3d At(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

TEST(ThreadContextTest, OneContextPerThreadResizedToTheSizeAsked) {
  OsmesaContext& a = ThreadContext(64, 48);
  EXPECT_EQ(a.width(), 64);
  EXPECT_EQ(a.height(), 48);
  OsmesaContext& b = ThreadContext(80, 60);
  EXPECT_EQ(&a, &b);
  EXPECT_EQ(b.width(), 80);
  EXPECT_EQ(b.height(), 60);
  const OsmesaContext* other = nullptr;
  std::thread t([&other] { other = &ThreadContext(64, 48); });
  t.join();
  EXPECT_NE(other, &a);
  EXPECT_THROW(ThreadContext(0, 48), std::invalid_argument);
}

// The thread's context is shared by every renderer on the thread (depth views of one size,
// keyframe photos of another): what it renders after other sizes and photos must be what a
// context made for the size renders, byte for byte.
TEST(ThreadContextTest, AfterOtherSizesAndPhotosItRendersWhatAFreshContextDoes) {
  const TriangleMesh floor = MakeBoxMesh({3, 3, 0.02}), cube = MakeBoxMesh({0.2, 0.2, 0.2});
  Scene scene;
  scene.items.push_back({&floor, At(0, 0, -0.01), {0.7f, 0.65f, 0.6f}, 1});
  scene.items.back().shadow_receiver = true;
  scene.items.push_back({&cube, At(0, 0, 0.3), {0.2f, 0.4f, 0.8f}, 2});
  const Eigen::Isometry3d X_WC = LookAt(Eigen::Vector3d(0, -1.3, 0.9), Eigen::Vector3d(0, 0, 0.1));
  const CameraIntrinsics small = CameraIntrinsics::FromVerticalFov(160, 120, 50 * kPi / 180);
  const CameraIntrinsics large = CameraIntrinsics::FromVerticalFov(320, 240, 40 * kPi / 180);
  const RenderRequest depth_only{false, true, true};

  RenderOutput fresh, fresh_depth;
  cv::Mat fresh_photo;
  {
    OsmesaContext context(small.width, small.height);
    const RenderOutput out = Render(context, scene, X_WC, small);
    fresh = {out.rgb.clone(), out.depth.clone(), out.segmentation.clone()};
    const RenderOutput d = Render(context, scene, X_WC, small, depth_only);
    fresh_depth = {cv::Mat(), d.depth.clone(), d.segmentation.clone()};
    fresh_photo = RenderPhoto(context, scene, X_WC, small).clone();
  }

  std::thread t([&] {
    (void)Render(ThreadContext(large.width, large.height), scene, X_WC, large);
    (void)RenderPhoto(ThreadContext(large.width, large.height), scene, X_WC, large);
    OsmesaContext& context = ThreadContext(small.width, small.height);
    const RenderOutput out = Render(context, scene, X_WC, small);
    EXPECT_EQ(cv::norm(fresh.rgb, out.rgb, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(fresh.depth, out.depth, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(fresh.segmentation, out.segmentation, cv::NORM_INF), 0.0);
    (void)RenderPhoto(ThreadContext(large.width, large.height), scene, X_WC, large);
    const RenderOutput d = Render(ThreadContext(small.width, small.height), scene, X_WC, small, depth_only);
    EXPECT_EQ(cv::norm(fresh_depth.depth, d.depth, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(fresh_depth.segmentation, d.segmentation, cv::NORM_INF), 0.0);
    (void)Render(ThreadContext(large.width, large.height), scene, X_WC, large, depth_only);
    EXPECT_EQ(cv::norm(fresh_photo, RenderPhoto(ThreadContext(small.width, small.height), scene, X_WC, small),
                       cv::NORM_INF),
              0.0);
  });
  t.join();
}

}  // namespace
}  // namespace kpam2::render
