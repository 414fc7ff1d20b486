// Tests for lib/render: physical facts of the rendered images (pinhole geometry, metric depth,
// exact segmentation, lighting and channel order) and mesh generation / IO.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "render/mesh.h"
#include "render/renderer.h"

namespace kpam2::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Isometry3d Translation(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

// Asymmetric intrinsics (fx ≠ fy, principal point off centre) so that mistakes in the projection
// matrix show up.
CameraIntrinsics TestIntrinsics() {
  CameraIntrinsics k;
  k.width = 320;
  k.height = 240;
  k.fx = 300.0;
  k.fy = 280.0;
  k.cx = 150.3;
  k.cy = 130.6;
  k.near_m = 0.05;
  k.far_m = 10.0;
  return k;
}

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "kpam2_render_test_" + name;
}

// Bounding rectangle (inclusive pixel indices) of the pixels with segmentation id `id`, and their
// number.
struct Mask {
  int min_col = 1 << 30, max_col = -1, min_row = 1 << 30, max_row = -1;
  int count = 0;
  double mean_col = 0, mean_row = 0;
};
Mask MaskOf(const cv::Mat& segmentation, int id) {
  Mask m;
  for (int r = 0; r < segmentation.rows; ++r) {
    for (int c = 0; c < segmentation.cols; ++c) {
      if (segmentation.at<int32_t>(r, c) != id) continue;
      m.min_col = std::min(m.min_col, c);
      m.max_col = std::max(m.max_col, c);
      m.min_row = std::min(m.min_row, r);
      m.max_row = std::max(m.max_row, r);
      m.mean_col += c;
      m.mean_row += r;
      ++m.count;
    }
  }
  if (m.count > 0) {
    m.mean_col /= m.count;
    m.mean_row /= m.count;
  }
  return m;
}

int Brightness(const cv::Mat& bgr, int row, int col) {
  const cv::Vec3b p = bgr.at<cv::Vec3b>(row, col);
  return p[0] + p[1] + p[2];
}

class RenderTest : public ::testing::Test {
 protected:
  // One context for the suite: creating one costs tens of milliseconds.
  static void SetUpTestSuite() { context_ = std::make_unique<OsmesaContext>(320, 240); }
  static void TearDownTestSuite() { context_.reset(); }
  static std::unique_ptr<OsmesaContext> context_;
};
std::unique_ptr<OsmesaContext> RenderTest::context_;

TEST(CameraIntrinsicsTest, FromVerticalFovAndProject) {
  const CameraIntrinsics k = CameraIntrinsics::FromVerticalFov(640, 480, kPi / 2);
  EXPECT_DOUBLE_EQ(k.fy, 240.0);  // half height / tan(45°)
  EXPECT_DOUBLE_EQ(k.fx, 240.0);
  EXPECT_DOUBLE_EQ(k.cx, 319.5);
  EXPECT_DOUBLE_EQ(k.cy, 239.5);
  // The top edge of the image (v = -0.5) is 45° above the optical axis.
  const Eigen::Vector2d uv = k.Project(Eigen::Vector3d(0, -1, 1));
  EXPECT_NEAR(uv.y(), -0.5, 1e-12);
  EXPECT_NEAR(uv.x(), 319.5, 1e-12);
  EXPECT_TRUE(k.K().isApprox((Eigen::Matrix3d() << 240, 0, 319.5, 0, 240, 239.5, 0, 0, 1)
                                 .finished()));
}

// A box whose front face is parallel to the image plane at a known distance: metric depth over
// the face within 1 mm, and its silhouette is the pixel rectangle predicted by the pinhole model.
// The face edges are placed 0.3 px from pixel centres (left/top at .3, right/bottom at .7), so an
// error of a third of a pixel either way in the projection or the pixel-centre convention would
// move an edge by a whole pixel; the rectangle is therefore asserted exactly, which implies the
// required one-pixel tolerance.
TEST_F(RenderTest, BoxDepthAndSilhouetteMatchPinholeModel) {
  const CameraIntrinsics k = TestIntrinsics();
  const double z_front = 0.8, thickness = 0.2;
  const double u_left = 100.3, u_right = 200.7, v_top = 80.3, v_bottom = 170.7;
  const double x_left = (u_left - k.cx) * z_front / k.fx;
  const double x_right = (u_right - k.cx) * z_front / k.fx;
  const double y_top = (v_top - k.cy) * z_front / k.fy;
  const double y_bottom = (v_bottom - k.cy) * z_front / k.fy;
  const TriangleMesh box = MakeBoxMesh({x_right - x_left, y_bottom - y_top, thickness});
  Scene scene;
  scene.items.push_back({&box,
                         Translation(0.5 * (x_left + x_right), 0.5 * (y_top + y_bottom),
                                     z_front + 0.5 * thickness),
                         {0.8f, 0.8f, 0.8f},
                         5});
  // World = camera frame.
  const RenderOutput out = Render(*context_, scene, Eigen::Isometry3d::Identity(), k);
  ASSERT_EQ(out.rgb.type(), CV_8UC3);
  ASSERT_EQ(out.depth.type(), CV_32FC1);
  ASSERT_EQ(out.segmentation.type(), CV_32SC1);
  ASSERT_EQ(out.depth.rows, 240);
  ASSERT_EQ(out.depth.cols, 320);

  const int first_col = static_cast<int>(std::ceil(u_left));    // 101
  const int last_col = static_cast<int>(std::floor(u_right));   // 200
  const int first_row = static_cast<int>(std::ceil(v_top));     // 81
  const int last_row = static_cast<int>(std::floor(v_bottom));  // 170
  const Mask mask = MaskOf(out.segmentation, 5);
  EXPECT_LE(std::abs(mask.min_col - first_col), 1);
  EXPECT_LE(std::abs(mask.max_col - last_col), 1);
  EXPECT_LE(std::abs(mask.min_row - first_row), 1);
  EXPECT_LE(std::abs(mask.max_row - last_row), 1);
  EXPECT_EQ(mask.min_col, first_col);
  EXPECT_EQ(mask.max_col, last_col);
  EXPECT_EQ(mask.min_row, first_row);
  EXPECT_EQ(mask.max_row, last_row);
  EXPECT_EQ(mask.count, (last_col - first_col + 1) * (last_row - first_row + 1));  // solid

  // Depth: the centre pixel, and the worst pixel over the face.
  const Eigen::Vector2d centre = k.Project(Eigen::Vector3d(0.5 * (x_left + x_right),
                                                           0.5 * (y_top + y_bottom), z_front));
  const int centre_col = static_cast<int>(std::lround(centre.x())), centre_row = static_cast<int>(std::lround(centre.y()));
  EXPECT_NEAR(out.depth.at<float>(centre_row, centre_col), z_front, 1e-3);
  EXPECT_EQ(out.segmentation.at<int32_t>(centre_row, centre_col), 5);
  double worst = 0;
  for (int r = first_row; r <= last_row; ++r) {
    for (int c = first_col; c <= last_col; ++c) {
      worst = std::max(worst, std::abs(out.depth.at<float>(r, c) - z_front));
    }
  }
  EXPECT_LT(worst, 1e-3);

  // Outside the silhouette: background, no depth, background colour.
  for (const auto& [r, c] : {std::pair{5, 5}, std::pair{first_row - 1, centre_col},
                             std::pair{last_row + 1, centre_col}, std::pair{centre_row, first_col - 1},
                             std::pair{centre_row, last_col + 1}}) {
    EXPECT_EQ(out.segmentation.at<int32_t>(r, c), -1) << r << "," << c;
    EXPECT_EQ(out.depth.at<float>(r, c), 0.0f) << r << "," << c;
  }
  const cv::Vec3b bg = out.rgb.at<cv::Vec3b>(5, 5);
  EXPECT_EQ(bg[2], std::lround(scene.background.x() * 255));  // R is channel 2 (BGR)
  EXPECT_EQ(bg[1], std::lround(scene.background.y() * 255));
  EXPECT_EQ(bg[0], std::lround(scene.background.z() * 255));
}

TEST_F(RenderTest, MetricDepthAtSeveralDistances) {
  const CameraIntrinsics k = TestIntrinsics();
  const TriangleMesh slab = MakeBoxMesh({30.0, 30.0, 0.01});
  for (double z : {0.1, 0.5, 1.5, 4.0, 9.0}) {
    Scene scene;
    scene.items.push_back({&slab, Translation(0, 0, z + 0.005), {0.5f, 0.5f, 0.5f}, 0});
    const RenderOutput out =
        Render(*context_, scene, Eigen::Isometry3d::Identity(), k, {false, true, false});
    EXPECT_TRUE(out.rgb.empty());
    EXPECT_TRUE(out.segmentation.empty());
    for (const auto& [r, c] : {std::pair{0, 0}, std::pair{131, 150}, std::pair{239, 319}}) {
      EXPECT_NEAR(out.depth.at<float>(r, c), z, 1e-3) << "z " << z << " at " << r << "," << c;
    }
  }
  // Beyond the far plane: clipped, so no depth.
  Scene far_scene;
  far_scene.items.push_back({&slab, Translation(0, 0, 12.0), {0.5f, 0.5f, 0.5f}, 0});
  const RenderOutput out = Render(*context_, far_scene, Eigen::Isometry3d::Identity(), k);
  EXPECT_EQ(out.depth.at<float>(131, 150), 0.0f);
  EXPECT_EQ(out.segmentation.at<int32_t>(131, 150), -1);
}

// Depth is z in C (not the ray length) and perspective-correct across a slanted face: compare
// with the exact ray–plane intersection at a grid of pixels.
TEST_F(RenderTest, SlantedPlaneDepthIsExactRayIntersection) {
  const CameraIntrinsics k = TestIntrinsics();
  const TriangleMesh slab = MakeBoxMesh({10.0, 10.0, 0.02});
  Eigen::Isometry3d X_CM = Translation(0.1, -0.05, 3.0);
  X_CM.rotate(Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitY()));
  X_CM.rotate(Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitX()));
  Scene scene;
  scene.items.push_back({&slab, X_CM, {0.5f, 0.5f, 0.5f}, 1});
  const RenderOutput out = Render(*context_, scene, Eigen::Isometry3d::Identity(), k);
  // The face towards the camera is the slab's −z face; its plane passes through X_CM * (0,0,-0.01).
  const Eigen::Vector3d normal_C = X_CM.linear() * Eigen::Vector3d(0, 0, -1);
  const Eigen::Vector3d point_C = X_CM * Eigen::Vector3d(0, 0, -0.01);
  int checked = 0;
  for (int r = 10; r < k.height; r += 20) {
    for (int c = 10; c < k.width; c += 20) {
      const Eigen::Vector3d ray((c - k.cx) / k.fx, (r - k.cy) / k.fy, 1.0);
      const double z = normal_C.dot(point_C) / normal_C.dot(ray);
      ASSERT_EQ(out.segmentation.at<int32_t>(r, c), 1) << r << "," << c;
      EXPECT_NEAR(out.depth.at<float>(r, c), z, 1e-3) << r << "," << c;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 16 * 12);
}

TEST_F(RenderTest, NearerItemOccludesFartherOne) {
  const CameraIntrinsics k = TestIntrinsics();
  const TriangleMesh big = MakeBoxMesh({1.0, 1.0, 0.1});
  const TriangleMesh small = MakeBoxMesh({0.1, 0.1, 0.1});
  Scene scene;
  // Drawn near-first, so the result cannot come from draw order.
  scene.items.push_back({&small, Translation(0, 0, 1.05), {0.2f, 0.8f, 0.2f}, 7});
  scene.items.push_back({&big, Translation(0, 0, 2.05), {0.8f, 0.2f, 0.2f}, 3});
  const RenderOutput out = Render(*context_, scene, Eigen::Isometry3d::Identity(), k);
  const Eigen::Vector2d centre = k.Project(Eigen::Vector3d(0, 0, 1));
  const int centre_col = static_cast<int>(std::lround(centre.x())), centre_row = static_cast<int>(std::lround(centre.y()));
  EXPECT_EQ(out.segmentation.at<int32_t>(centre_row, centre_col), 7);
  EXPECT_NEAR(out.depth.at<float>(centre_row, centre_col), 1.0, 1e-3);
  // 0.2 m off axis at 2 m: beside the small box, on the big one.
  const int side_u = static_cast<int>(std::lround(k.Project(Eigen::Vector3d(0.2, 0, 2)).x()));
  EXPECT_EQ(out.segmentation.at<int32_t>(centre_row, side_u), 3);
  EXPECT_NEAR(out.depth.at<float>(centre_row, side_u), 2.0, 1e-3);
  // The green box reads green and the red one red: BGR order, G dominant vs R dominant.
  const cv::Vec3b near_px = out.rgb.at<cv::Vec3b>(centre_row, centre_col);
  const cv::Vec3b far_px = out.rgb.at<cv::Vec3b>(centre_row, side_u);
  EXPECT_GT(near_px[1], near_px[2] + 50);
  EXPECT_GT(far_px[2], far_px[1] + 50);
}

TEST_F(RenderTest, LightingShadesFacesAndChannelOrderIsBgr) {
  const CameraIntrinsics k = TestIntrinsics();
  const TriangleMesh box = MakeBoxMesh({0.3, 0.3, 0.3});
  Scene scene;
  scene.items.push_back({&box, Translation(0, 0, 1.15), {0.9f, 0.1f, 0.1f}, 0});
  const int centre_col = static_cast<int>(std::lround(k.cx)), centre_row = static_cast<int>(std::lround(k.cy));

  // Key light travelling along +z_C hits the face that looks at the camera head-on.
  scene.light_direction_W = Eigen::Vector3d(0, 0, 1);
  const RenderOutput lit = Render(*context_, scene, Eigen::Isometry3d::Identity(), k);
  // Key light from behind the box: the front face gets only headlight + ambient.
  scene.light_direction_W = Eigen::Vector3d(0, 0, -1);
  const RenderOutput unlit = Render(*context_, scene, Eigen::Isometry3d::Identity(), k);

  const cv::Vec3b p = lit.rgb.at<cv::Vec3b>(centre_row, centre_col);
  EXPECT_GT(p[2], 200);  // red channel, last in BGR
  EXPECT_LT(p[1], 120);
  EXPECT_LT(p[0], 120);
  EXPECT_GT(Brightness(lit.rgb, centre_row, centre_col), Brightness(unlit.rgb, centre_row, centre_col) + 60);
  EXPECT_GT(Brightness(unlit.rgb, centre_row, centre_col), 0);  // never black: ambient + headlight
  EXPECT_NE(Brightness(lit.rgb, centre_row, centre_col), Brightness(lit.rgb, 5, 5));  // differs from background

  // Smooth shading: under the headlight alone, a sphere is brightest where its surface faces the
  // camera and darkens towards the limb.
  const TriangleMesh sphere = MakeSphereMesh(0.3, 48);
  Scene ball;
  ball.items.push_back({&sphere, Translation(0, 0, 1.5), {0.8f, 0.8f, 0.8f}, 0});
  ball.light_intensity = 0;
  ball.headlight_intensity = 0.7f;
  ball.ambient = 0.1f;
  const RenderOutput shaded = Render(*context_, ball, Eigen::Isometry3d::Identity(), k);
  const Eigen::Vector2d centre = k.Project(Eigen::Vector3d(0, 0, 1.5));
  const double limb_x = 0.27;  // 90% of the radius, off to the side
  const Eigen::Vector2d limb = k.Project(Eigen::Vector3d(limb_x, 0, 1.5 - std::sqrt(0.09 - limb_x * limb_x)));
  const int centre_b = Brightness(shaded.rgb, std::lround(centre.y()), std::lround(centre.x()));
  const int limb_b = Brightness(shaded.rgb, std::lround(limb.y()), std::lround(limb.x()));
  EXPECT_EQ(shaded.segmentation.at<int32_t>(std::lround(limb.y()), std::lround(limb.x())), 0);
  EXPECT_GT(centre_b, limb_b + 100);
}

// A camera looking horizontally along world +x: world z must appear up in the image and world +y
// on the left; depth is the distance along x.
TEST_F(RenderTest, WorldUpAppearsUpForHorizontalCamera) {
  const CameraIntrinsics k = CameraIntrinsics::FromVerticalFov(320, 240, 60 * kPi / 180);
  const Eigen::Isometry3d X_WC = LookAt({0, 0, 1}, {5, 0, 1});
  EXPECT_TRUE(X_WC.linear().col(2).isApprox(Eigen::Vector3d::UnitX()));   // z_C forward = +x_W
  EXPECT_TRUE(X_WC.linear().col(1).isApprox(-Eigen::Vector3d::UnitZ()));  // y_C down = −z_W
  EXPECT_TRUE(X_WC.linear().col(0).isApprox(-Eigen::Vector3d::UnitY()));  // x_C right = −y_W

  const TriangleMesh cube = MakeBoxMesh({0.1, 0.1, 0.1});
  Scene scene;
  scene.items.push_back({&cube, Translation(2.05, 0, 1.5), {0.5f, 0.5f, 0.9f}, 1});   // above
  scene.items.push_back({&cube, Translation(2.05, 0.5, 1.0), {0.9f, 0.5f, 0.5f}, 2}); // left
  const RenderOutput out = Render(*context_, scene, X_WC, k);
  const Mask above = MaskOf(out.segmentation, 1);
  const Mask left = MaskOf(out.segmentation, 2);
  ASSERT_GT(above.count, 0);
  ASSERT_GT(left.count, 0);
  EXPECT_LT(above.max_row, k.cy);            // upper half
  EXPECT_NEAR(above.mean_col, k.cx, 1.0);
  EXPECT_LT(left.max_col, k.cx);             // left half
  EXPECT_NEAR(left.mean_row, k.cy, 1.0);
  // Silhouette centroids match the projected centres of the front faces.
  const Eigen::Vector2d above_uv = k.Project(X_WC.inverse() * Eigen::Vector3d(2.0, 0, 1.5));
  EXPECT_NEAR(above.mean_row, above_uv.y(), 1.0);
  EXPECT_NEAR(out.depth.at<float>(std::lround(above_uv.y()), std::lround(above_uv.x())), 2.0, 1e-3);
}

TEST_F(RenderTest, SegmentationIdsAreExact) {
  const CameraIntrinsics k = TestIntrinsics();
  const int ids[] = {0, 1, 254, 255, 256, 65535, 65536, 1 << 23, kMaxSegmentationId};
  const TriangleMesh cube = MakeBoxMesh({0.05, 0.05, 0.05});
  const TriangleMesh wall = MakeBoxMesh({3.0, 3.0, 0.05});
  Scene scene;
  const int n = sizeof(ids) / sizeof(ids[0]);
  for (int i = 0; i < n; ++i) {
    scene.items.push_back({&cube, Translation(-0.4 + 0.1 * i, -0.1, 1.025), {0.5f, 0.5f, 0.5f}, ids[i]});
  }
  // An occluder that reads as background: pixels -1, yet it hides the wall and has depth.
  scene.items.push_back({&cube, Translation(0, 0.15, 1.025), {0.5f, 0.5f, 0.5f}, -1});
  scene.items.push_back({&wall, Translation(0, 0, 2.025), {0.5f, 0.5f, 0.5f}, 42});
  const RenderOutput out = Render(*context_, scene, Eigen::Isometry3d::Identity(), k);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d uv = k.Project(Eigen::Vector3d(-0.4 + 0.1 * i, -0.1, 1.0));
    EXPECT_EQ(out.segmentation.at<int32_t>(std::lround(uv.y()), std::lround(uv.x())), ids[i]);
  }
  const Eigen::Vector2d hidden = k.Project(Eigen::Vector3d(0, 0.15, 1.0));
  EXPECT_EQ(out.segmentation.at<int32_t>(std::lround(hidden.y()), std::lround(hidden.x())), -1);
  EXPECT_NEAR(out.depth.at<float>(std::lround(hidden.y()), std::lround(hidden.x())), 1.0, 1e-3);
  EXPECT_EQ(out.segmentation.at<int32_t>(5, 5), 42);

  Scene bad;
  bad.items.push_back({&cube, Eigen::Isometry3d::Identity(), {1, 1, 1}, -2});
  EXPECT_THROW(Render(*context_, bad, Eigen::Isometry3d::Identity(), k), std::invalid_argument);
  bad.items[0] = {nullptr, Eigen::Isometry3d::Identity(), {1, 1, 1}, 0};
  EXPECT_THROW(Render(*context_, bad, Eigen::Isometry3d::Identity(), k), std::invalid_argument);
}

TEST_F(RenderTest, RequestSubsetsAndResize) {
  CameraIntrinsics k = TestIntrinsics();
  k.width = 64;
  k.height = 48;
  k.cx = 31.5;
  k.cy = 23.5;
  const TriangleMesh cube = MakeBoxMesh({0.2, 0.2, 0.2});
  Scene scene;
  scene.items.push_back({&cube, Translation(0, 0, 1.1), {0.5f, 0.5f, 0.5f}, 9});
  RenderOutput out;
  RenderInto(*context_, scene, Eigen::Isometry3d::Identity(), k, {false, false, true}, &out);
  EXPECT_EQ(context_->width(), 64);
  EXPECT_EQ(context_->height(), 48);
  EXPECT_TRUE(out.rgb.empty());
  EXPECT_TRUE(out.depth.empty());
  ASSERT_EQ(out.segmentation.rows, 48);
  EXPECT_EQ(out.segmentation.at<int32_t>(24, 32), 9);
  RenderInto(*context_, scene, Eigen::Isometry3d::Identity(), k, {true, false, false}, &out);
  EXPECT_TRUE(out.segmentation.empty());
  ASSERT_EQ(out.rgb.cols, 64);
  k.fx = -1;
  EXPECT_THROW(Render(*context_, scene, Eigen::Isometry3d::Identity(), k), std::invalid_argument);
}

// Render recycles buffers of earlier frames only once nobody holds them: images a caller keeps
// must never change under it.
TEST_F(RenderTest, HeldImagesAreNotOverwrittenByLaterFrames) {
  const CameraIntrinsics k = TestIntrinsics();
  const TriangleMesh slab = MakeBoxMesh({10.0, 10.0, 0.01});
  auto render_at = [&](double z, int id) {
    Scene scene;
    scene.items.push_back({&slab, Translation(0, 0, z + 0.005), {0.5f, 0.5f, 0.5f}, id});
    return Render(*context_, scene, Eigen::Isometry3d::Identity(), k);
  };
  auto expect_frame = [](const RenderOutput& out, double z, int id) {
    EXPECT_NEAR(out.depth.at<float>(100, 100), z, 1e-3);
    EXPECT_EQ(out.segmentation.at<int32_t>(100, 100), id);
  };
  RenderOutput a = render_at(0.5, 1);
  cv::Mat a_depth_view = a.depth;  // a second reference to a's depth buffer
  RenderOutput b = render_at(1.5, 2);
  RenderOutput c = render_at(2.5, 3);
  expect_frame(a, 0.5, 1);
  expect_frame(b, 1.5, 2);
  expect_frame(c, 2.5, 3);
  a = RenderOutput();  // a's buffers are still referenced through a_depth_view
  b = RenderOutput();
  RenderOutput d = render_at(3.5, 4);
  RenderOutput e = render_at(4.5, 5);
  EXPECT_NEAR(a_depth_view.at<float>(100, 100), 0.5, 1e-3);
  expect_frame(c, 2.5, 3);
  expect_frame(d, 3.5, 4);
  expect_frame(e, 4.5, 5);
}

// Every thread has its own context, of the same size (OSMesa shares window-system buffers of equal
// size between contexts; each context's own framebuffer must keep them apart).
TEST(RenderThreadsTest, ContextsOnTwoThreadsDoNotInterfere) {
  const CameraIntrinsics k = TestIntrinsics();
  const TriangleMesh slab = MakeBoxMesh({10.0, 10.0, 0.01});
  auto worker = [&](double z, int id, int* failures) {
    OsmesaContext context(320, 240);
    Scene scene;
    scene.items.push_back({&slab, Translation(0, 0, z + 0.005), {0.5f, 0.5f, 0.5f}, id});
    for (int i = 0; i < 20; ++i) {
      const RenderOutput out = Render(context, scene, Eigen::Isometry3d::Identity(), k);
      if (std::abs(out.depth.at<float>(100, 100) - z) > 1e-3 ||
          out.segmentation.at<int32_t>(100, 100) != id) {
        ++*failures;
      }
    }
  };
  int failures_a = 0, failures_b = 0;
  std::thread a(worker, 0.7, 1, &failures_a);
  std::thread b(worker, 2.3, 2, &failures_b);
  a.join();
  b.join();
  EXPECT_EQ(failures_a, 0);
  EXPECT_EQ(failures_b, 0);
}

TEST(OsmesaContextTest, RejectsBadSize) {
  EXPECT_THROW(OsmesaContext(0, 10), std::invalid_argument);
}

// ------------------------------------------------------------------------------------------------
// Meshes

// Every triangle winds counter-clockwise seen from outside, agreeing with its vertex normals.
void ExpectOutwardAndConsistent(const TriangleMesh& mesh) {
  ASSERT_EQ(mesh.normals.size(), mesh.vertices.size());
  ASSERT_EQ(mesh.indices.size() % 3, 0u);
  for (const Eigen::Vector3f& n : mesh.normals) EXPECT_NEAR(n.norm(), 1.0f, 1e-5f);
  for (size_t t = 0; t < mesh.indices.size(); t += 3) {
    const Eigen::Vector3f& a = mesh.vertices[mesh.indices[t]];
    const Eigen::Vector3f& b = mesh.vertices[mesh.indices[t + 1]];
    const Eigen::Vector3f& c = mesh.vertices[mesh.indices[t + 2]];
    const Eigen::Vector3f face = (b - a).cross(c - a);
    ASSERT_GT(face.norm(), 0) << "degenerate triangle " << t / 3;
    const Eigen::Vector3f centroid = (a + b + c) / 3;
    EXPECT_GT(face.dot(centroid), 0) << "triangle " << t / 3 << " winds inwards";
    EXPECT_GT(face.dot(mesh.normals[mesh.indices[t]]), 0) << "triangle " << t / 3;
  }
}

TEST(MeshTest, Box) {
  const TriangleMesh box = MakeBoxMesh({0.2, 0.4, 0.6});
  EXPECT_EQ(box.vertices.size(), 24u);
  EXPECT_EQ(box.num_triangles(), 12u);
  ExpectOutwardAndConsistent(box);
  const Eigen::AlignedBox3f bb = BoundingBox(box);
  EXPECT_TRUE(bb.min().isApprox(Eigen::Vector3f(-0.1f, -0.2f, -0.3f)));
  EXPECT_TRUE(bb.max().isApprox(Eigen::Vector3f(0.1f, 0.2f, 0.3f)));
  EXPECT_THROW(MakeBoxMesh({0.1, 0.0, 0.1}), std::invalid_argument);
}

TEST(MeshTest, CylinderAndSphere) {
  const TriangleMesh cylinder = MakeCylinderMesh(0.05, 0.3, 24);
  ExpectOutwardAndConsistent(cylinder);
  EXPECT_EQ(cylinder.num_triangles(), 4u * 24);
  const Eigen::AlignedBox3f bb = BoundingBox(cylinder);
  EXPECT_NEAR(bb.min().z(), -0.15f, 1e-6f);
  EXPECT_NEAR(bb.max().z(), 0.15f, 1e-6f);
  EXPECT_NEAR(bb.max().x(), 0.05f, 1e-6f);
  for (const Eigen::Vector3f& p : cylinder.vertices) {
    EXPECT_LE(p.head<2>().norm(), 0.05f + 1e-6f);
  }

  const TriangleMesh sphere = MakeSphereMesh(0.1, 16);
  ExpectOutwardAndConsistent(sphere);
  for (const Eigen::Vector3f& p : sphere.vertices) EXPECT_NEAR(p.norm(), 0.1f, 1e-6f);
  EXPECT_THROW(MakeSphereMesh(0.1, 2), std::invalid_argument);
}

TEST(MeshTest, WriteObjRoundTripsThroughLoadMesh) {
  const TriangleMesh box = MakeBoxMesh({0.12, 0.34, 0.56});
  const std::string path = TempPath("box.obj");
  WriteObj(box, path);
  const TriangleMesh loaded = LoadMesh(path);
  EXPECT_EQ(loaded.vertices.size(), 24u);  // identical v/vn pairs joined back to 24
  EXPECT_EQ(loaded.num_triangles(), 12u);
  const Eigen::AlignedBox3f a = BoundingBox(box), b = BoundingBox(loaded);
  EXPECT_TRUE(a.min().isApprox(b.min(), 1e-6f));
  EXPECT_TRUE(a.max().isApprox(b.max(), 1e-6f));
  ExpectOutwardAndConsistent(loaded);  // normals and winding survive the round trip

  const TriangleMesh millimetres = LoadMesh(path, 0.001);
  EXPECT_NEAR(BoundingBox(millimetres).max().z(), 0.28e-3f, 1e-9f);

  const TriangleMesh cylinder = MakeCylinderMesh(0.05, 0.3, 20);
  WriteObj(cylinder, path);
  EXPECT_EQ(LoadMesh(path).num_triangles(), cylinder.num_triangles());
  std::remove(path.c_str());
}

TEST(MeshTest, LoadMeshGeneratesNormalsForStl) {
  // An ASCII STL tetrahedron with zero facet normals: normals must come out unit length.
  const std::string path = TempPath("tetra.stl");
  {
    std::ofstream f(path);
    const char* tris[4][3] = {{"0 0 0", "0 1 0", "1 0 0"},
                              {"0 0 0", "1 0 0", "0 0 1"},
                              {"0 0 0", "0 0 1", "0 1 0"},
                              {"1 0 0", "0 1 0", "0 0 1"}};
    f << "solid t\n";
    for (auto& t : tris) {
      f << "facet normal 0 0 0\nouter loop\n";
      for (auto* v : t) f << "vertex " << v << "\n";
      f << "endloop\nendfacet\n";
    }
    f << "endsolid t\n";
  }
  const TriangleMesh mesh = LoadMesh(path);
  EXPECT_EQ(mesh.num_triangles(), 4u);
  for (const Eigen::Vector3f& n : mesh.normals) EXPECT_NEAR(n.norm(), 1.0f, 1e-5f);
  std::remove(path.c_str());
}

TEST(MeshTest, LoadMeshErrorsNameTheFile) {
  const std::string missing = TempPath("does_not_exist.obj");
  try {
    LoadMesh(missing);
    FAIL() << "LoadMesh of a missing file did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const std::string empty = TempPath("empty.obj");
  {
    std::ofstream f(empty);
    f << "# no faces\nv 0 0 0\nv 1 0 0\n";
  }
  try {
    LoadMesh(empty);
    FAIL() << "LoadMesh of a mesh without triangles did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(empty), std::string::npos) << e.what();
  }
  std::remove(empty.c_str());
}

// ------------------------------------------------------------------------------------------------
// Image writing

TEST_F(RenderTest, PngFilesRoundTrip) {
  const CameraIntrinsics k = TestIntrinsics();
  const TriangleMesh cube = MakeBoxMesh({0.3, 0.3, 0.3});
  Scene scene;
  scene.items.push_back({&cube, Translation(0, 0, 1.234 + 0.15), {0.2f, 0.6f, 0.9f}, 4});
  const RenderOutput out = Render(*context_, scene, Eigen::Isometry3d::Identity(), k);

  const std::string rgb_path = TempPath("rgb.png");
  WritePng(out.rgb, rgb_path);
  const cv::Mat rgb = cv::imread(rgb_path, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(rgb.type(), CV_8UC3);
  EXPECT_EQ(cv::norm(rgb, out.rgb, cv::NORM_INF), 0.0);

  const std::string depth_path = TempPath("depth.png");
  WriteDepthPng(out.depth, depth_path);
  const cv::Mat mm = cv::imread(depth_path, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mm.type(), CV_16UC1);
  const int centre_col = static_cast<int>(std::lround(k.cx)), centre_row = static_cast<int>(std::lround(k.cy));
  EXPECT_NEAR(mm.at<uint16_t>(centre_row, centre_col), 1234, 1);
  EXPECT_EQ(mm.at<uint16_t>(5, 5), 0);  // no geometry → 0

  const cv::Mat colours = ColorizeSegmentation(out.segmentation);
  ASSERT_EQ(colours.type(), CV_8UC3);
  EXPECT_EQ(colours.at<cv::Vec3b>(5, 5), cv::Vec3b(0, 0, 0));
  EXPECT_NE(colours.at<cv::Vec3b>(centre_row, centre_col), cv::Vec3b(0, 0, 0));
  cv::Mat two_ids(1, 2, CV_32SC1);
  two_ids.at<int32_t>(0, 0) = 1;
  two_ids.at<int32_t>(0, 1) = 2;
  const cv::Mat two = ColorizeSegmentation(two_ids);
  EXPECT_NE(two.at<cv::Vec3b>(0, 0), two.at<cv::Vec3b>(0, 1));

  const std::string bad_path = "/nonexistent_kpam2_dir/out.png";
  try {
    WritePng(out.rgb, bad_path);
    FAIL() << "WritePng to a missing directory did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(bad_path), std::string::npos) << e.what();
  }
  std::remove(rgb_path.c_str());
  std::remove(depth_path.c_str());
}

}  // namespace
}  // namespace kpam2::render
