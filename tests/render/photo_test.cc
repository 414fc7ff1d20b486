// Tests for RenderPhoto (lib/render/renderer.h): facts of the "lab photograph" — drop shadows
// darken the receiver (and only it) on the side away from the key light, supersampled edges have
// intermediate values (so do edge-smoothed ones), the backdrop is a vertical gradient — and that it leaves Render's
// measurement images alone.
#include <cmath>
#include <memory>
#include <stdexcept>

#include <gtest/gtest.h>

#include "render/mesh.h"
#include "render/renderer.h"

namespace kpam2::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Isometry3d At(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

int Brightness(const cv::Mat& bgr, int row, int col) {
  const cv::Vec3b p = bgr.at<cv::Vec3b>(row, col);
  return p[0] + p[1] + p[2];
}

class PhotoTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { context_ = std::make_unique<OsmesaContext>(160, 120); }
  static void TearDownTestSuite() { context_.reset(); }
  static std::unique_ptr<OsmesaContext> context_;
};
std::unique_ptr<OsmesaContext> PhotoTest::context_;

// A floor (segmentation id 1, its top at z = 0, the receiver) and a cube (id 2) floating above it,
// seen from −y, looking along +y and down: image right is W's +x, and the key light comes from
// the camera's left (−x), so shadows fall towards +x.
struct FloorAndCube {
  FloorAndCube() : floor(MakeBoxMesh({3, 3, 0.02})), cube(MakeBoxMesh({0.2, 0.2, 0.2})) {
    scene.items.push_back({&floor, At(0, 0, -0.01), {0.7f, 0.65f, 0.6f}, 1});
    scene.items.back().shadow_receiver = true;
    scene.items.push_back({&cube, At(0, 0, 0.3), {0.2f, 0.4f, 0.8f}, 2});
    intrinsics = CameraIntrinsics::FromVerticalFov(160, 120, 50 * kPi / 180);
    X_WC = LookAt(Eigen::Vector3d(0, -1.3, 0.9), Eigen::Vector3d(0, 0, 0.1));
  }
  TriangleMesh floor, cube;
  Scene scene;
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d X_WC;
};

TEST_F(PhotoTest, DropShadowDarkensOnlyTheReceiverAwayFromTheKeyLight) {
  const FloorAndCube f;
  PhotoStyle style;
  style.vignette = 0;
  style.shadow_z_W = 0;
  const cv::Mat with = RenderPhoto(*context_, f.scene, f.X_WC, f.intrinsics, style);
  style.shadows = false;
  const cv::Mat without = RenderPhoto(*context_, f.scene, f.X_WC, f.intrinsics, style);
  const RenderOutput truth = Render(*context_, f.scene, f.X_WC, f.intrinsics, {false, false, true});
  ASSERT_EQ(with.type(), CV_8UC3);
  ASSERT_EQ(with.size(), cv::Size(160, 120));

  int darkened = 0, darkened_on_floor = 0;
  double min_ratio = 1, shadow_col = 0, cube_col = 0;
  int cube_pixels = 0;
  for (int r = 0; r < with.rows; ++r) {
    for (int c = 0; c < with.cols; ++c) {
      const int id = truth.segmentation.at<int32_t>(r, c);
      if (id == 2) {
        cube_col += c;
        ++cube_pixels;
      }
      const double ratio = (Brightness(with, r, c) + 1.0) / (Brightness(without, r, c) + 1.0);
      min_ratio = std::min(min_ratio, ratio);
      if (ratio < 0.9) {
        ++darkened;
        darkened_on_floor += id == 1;
        shadow_col += c;
      }
    }
  }
  ASSERT_GT(darkened, 100);
  ASSERT_GT(cube_pixels, 100);
  EXPECT_GE(darkened_on_floor, 0.97 * darkened);  // the cube itself is not darkened (but its rim pixels mix)
  // Full shadow keeps 1 − strength of the colour.
  EXPECT_NEAR(min_ratio, 1.0 - style.shadow_strength, 0.04);
  // The shadow lies on the side away from the key light (image right).
  EXPECT_GT(shadow_col / darkened, cube_col / cube_pixels + 5);
  // The cube's middle is the same with and without shadows.
  const Eigen::Vector2d centre = f.intrinsics.Project(f.X_WC.inverse() * Eigen::Vector3d(0, -0.1, 0.3));
  const int row = static_cast<int>(std::lround(centre.y())), col = static_cast<int>(std::lround(centre.x()));
  ASSERT_EQ(truth.segmentation.at<int32_t>(row, col), 2);
  EXPECT_LE(std::abs(Brightness(with, row, col) - Brightness(without, row, col)), 3);
}

// A flat-lit face on a black backdrop, its edges slanted: rendered at 1× every pixel is either
// backdrop or face; supersampled or edge-smoothed, the edge pixels take values in between.
TEST_F(PhotoTest, SupersamplingAntiAliasesEdges) {
  const TriangleMesh plate = MakeBoxMesh({0.5, 0.5, 0.01});
  Scene scene;
  Eigen::Isometry3d X_WP = At(0, 0, 1.5);
  X_WP.rotate(Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitZ()));
  scene.items.push_back({&plate, X_WP, {0.9f, 0.9f, 0.9f}, 0});
  scene.items.back().specular = 0;
  PhotoStyle style;
  style.backdrop_top = style.backdrop_bottom = Eigen::Vector3f::Zero();
  style.vignette = 0;
  style.shadows = false;
  const CameraIntrinsics k = CameraIntrinsics::FromVerticalFov(160, 120, 40 * kPi / 180);
  // Camera at W's origin looking along W's z (OpenCV convention: C = W), straight up: the lights
  // take their bearings from the image's up instead of the horizontal view direction.
  const auto intermediate = [&](double supersample, bool edge_smoothing) {
    style.supersample = supersample;
    style.edge_smoothing = edge_smoothing;
    const cv::Mat rgb = RenderPhoto(*context_, scene, Eigen::Isometry3d::Identity(), k, style);
    const int face = Brightness(rgb, 60, 80);
    EXPECT_GT(face, 100);  // lit by the fill and ambient light (the key is behind it)
    int count = 0;
    for (int r = 0; r < rgb.rows; ++r) {
      for (int c = 0; c < rgb.cols; ++c) {
        const int b = Brightness(rgb, r, c);
        count += b > 30 && b < face - 30;
      }
    }
    return count;
  };
  EXPECT_LE(intermediate(1, false), 4);
  EXPECT_GT(intermediate(2, false), 100);  // over half of the ~4 × 55 edge pixels
  // Edge smoothing at one sample per pixel blends the same edges, and leaves the face's flat
  // middle as it is.
  EXPECT_GT(intermediate(1, true), 100);
  style.edge_smoothing = false;
  const cv::Mat sharp = RenderPhoto(*context_, scene, Eigen::Isometry3d::Identity(), k, style);
  style.edge_smoothing = true;
  const cv::Mat smoothed = RenderPhoto(*context_, scene, Eigen::Isometry3d::Identity(), k, style);
  EXPECT_EQ(sharp.at<cv::Vec3b>(60, 80), smoothed.at<cv::Vec3b>(60, 80));
}

TEST_F(PhotoTest, BackdropIsAVerticalGradient) {
  PhotoStyle style;
  style.vignette = 0;
  const CameraIntrinsics k = CameraIntrinsics::FromVerticalFov(160, 120, 40 * kPi / 180);
  const cv::Mat rgb = RenderPhoto(*context_, Scene{}, Eigen::Isometry3d::Identity(), k, style);
  const auto expect_colour = [&](int row, const Eigen::Vector3f& rgb_expected, int tolerance) {
    const cv::Vec3b p = rgb.at<cv::Vec3b>(row, 80);
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(p[2 - ch], 255 * rgb_expected[ch], tolerance) << "row " << row;
  };
  expect_colour(0, style.backdrop_top, 3);
  expect_colour(119, style.backdrop_bottom, 3);
  expect_colour(60, 0.5f * (style.backdrop_top + style.backdrop_bottom), 4);
  EXPECT_EQ(rgb.at<cv::Vec3b>(30, 0), rgb.at<cv::Vec3b>(30, 159));  // constant along a row
}

// RenderPhoto draws into a framebuffer of its own: Render's images (the measurements) are the
// same before and after it, on the same context.
TEST_F(PhotoTest, LeavesRenderImagesUnchanged) {
  const FloorAndCube f;
  const RenderOutput a = Render(*context_, f.scene, f.X_WC, f.intrinsics);
  const RenderOutput a_copy{a.rgb.clone(), a.depth.clone(), a.segmentation.clone()};
  (void)RenderPhoto(*context_, f.scene, f.X_WC, f.intrinsics);
  const RenderOutput b = Render(*context_, f.scene, f.X_WC, f.intrinsics);
  EXPECT_EQ(cv::norm(a_copy.rgb, b.rgb, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a_copy.depth, b.depth, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a_copy.segmentation, b.segmentation, cv::NORM_INF), 0.0);
  EXPECT_EQ(context_->width(), 160);
  // And the other way round: a Render in between (its flat-shaded segmentation pass last) does
  // not change the photo.
  const cv::Mat photo = RenderPhoto(*context_, f.scene, f.X_WC, f.intrinsics).clone();
  (void)Render(*context_, f.scene, f.X_WC, f.intrinsics);
  EXPECT_EQ(cv::norm(photo, RenderPhoto(*context_, f.scene, f.X_WC, f.intrinsics), cv::NORM_INF), 0.0);
}

TEST_F(PhotoTest, RejectsBadStyle) {
  const FloorAndCube f;
  PhotoStyle style;
  style.supersample = 0.5;
  EXPECT_THROW(RenderPhoto(*context_, f.scene, f.X_WC, f.intrinsics, style), std::invalid_argument);
  style.supersample = 5;
  EXPECT_THROW(RenderPhoto(*context_, f.scene, f.X_WC, f.intrinsics, style), std::invalid_argument);
}

}  // namespace
}  // namespace kpam2::render
