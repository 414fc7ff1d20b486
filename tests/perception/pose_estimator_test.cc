// The pose baseline's estimator (lib/perception/pose_estimator.h) from views alone: where its
// cameras go, and the registration on views rendered straight through kpam2_render (no world, no
// simulator) of the template's own instance held at a known pose.
#include "perception/pose_estimator.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "objects/peg_hole.h"
#include "render/mesh.h"
#include "render/renderer.h"
#include "render/thread_context.h"

namespace kpam2 {
namespace {

constexpr int kObjectSegment = 7;

double Angle(const Isometry3& X) { return Eigen::AngleAxisd(X.linear()).angle(); }

struct Held {
  objects::ObjectInstance peg;
  Isometry3 X_WG = Isometry3::Identity();  // the gripper pointing down, above the table
  Isometry3 X_GO = Isometry3::Identity();  // the nominal grasp
  Isometry3 X_GK_true = Isometry3::Identity();
  Held() {
    objects::PegParams p;
    p.name = "square_20";
    const std::string dir = (std::filesystem::path(::testing::TempDir()) / "kpam2_pose_estimator_test").string();
    peg = objects::MakePeg(p, dir);
    X_WG.linear() = Eigen::AngleAxisd(M_PI, Vector3::UnitX()).toRotationMatrix();
    X_WG.translation() = Vector3(0.5, 0.1, 0.3);
    X_GO = peg.X_OG_nominal.inverse();
    X_GK_true = X_GO * peg.keypoints.at("peg_end");
  }
  // Depth views of the peg alone (segment kObjectSegment) from the estimator's cameras.
  std::vector<DepthView> Views(const PoseKeypointEstimator& e, const Isometry3& X_GK_detected) const {
    const render::TriangleMesh mesh = render::LoadMesh(peg.render_mesh_path);
    render::Scene scene;
    scene.items.push_back({&mesh, X_WG * X_GO, Eigen::Vector3f(0.8f, 0.8f, 0.8f), kObjectSegment});
    const render::CameraIntrinsics intrinsics = e.Intrinsics();
    std::vector<DepthView> views;
    for (const Isometry3& X_WC : e.CameraPoses(X_WG, X_GK_detected)) {
      const render::RenderOutput out = render::Render(render::ThreadContext(intrinsics.width, intrinsics.height), scene,
                                                      X_WC, intrinsics, {false, true, true});
      views.push_back({out.depth.clone(), out.segmentation.clone(), intrinsics, X_WC});
    }
    return views;
  }
};

TEST(PoseEstimator, EachCameraLooksAtTheMiddleOfGripperAndKeypointFromItsView) {
  const Held h;
  PoseEstimatorParams p;
  p.distance_m = 0.25;
  p.views = {CameraView{0, 25 * M_PI / 180}, CameraView{M_PI / 2, 40 * M_PI / 180}};
  const PoseKeypointEstimator e(h.peg, "peg_end", p);
  const std::vector<Isometry3> X_WC = e.CameraPoses(h.X_WG, h.X_GK_true);
  ASSERT_EQ(X_WC.size(), 2u);
  const Vector3 p_WMid = 0.5 * (h.X_WG.translation() + (h.X_WG * h.X_GK_true).translation());
  for (size_t i = 0; i < X_WC.size(); ++i) {
    const CameraView& v = p.views[i];
    const Vector3 dir(std::cos(v.elevation_rad) * std::cos(v.azimuth_rad),
                      std::cos(v.elevation_rad) * std::sin(v.azimuth_rad), std::sin(v.elevation_rad));
    EXPECT_LT((X_WC[i].translation() - (p_WMid + 0.25 * dir)).norm(), 1e-12) << i;
    EXPECT_NEAR(X_WC[i].linear().col(2).dot(-dir), 1.0, 1e-12) << i;  // optical axis at the middle
    EXPECT_LT(X_WC[i].linear().col(1).z(), 0) << i;                    // W's z up in the image
  }
  const render::CameraIntrinsics k = e.Intrinsics();
  EXPECT_EQ(k.width, p.width);
  EXPECT_EQ(k.height, p.height);
  EXPECT_NEAR(2 * std::atan(0.5 * k.height / k.fy), p.fov_y_rad, 1e-12);
}

// The template is the instance itself here, so the registration corrects the detection's error
// and lands on the true keypoint up to the camera noise (0.26 mm, 0.01° measured), given views
// from two sides: from one side alone the square peg is held along the line of sight only by its
// silhouette (1.2 mm left there).
TEST(PoseEstimator, TheTemplateRegisteredToViewsOfItselfFromTwoSidesCorrectsTheDetection) {
  const Held h;
  PoseEstimatorParams p;
  p.views = {CameraView{0, 25 * M_PI / 180}, CameraView{2 * M_PI / 3, 25 * M_PI / 180}};
  const PoseKeypointEstimator e(h.peg, "peg_end", p);
  Isometry3 error = Isometry3::Identity();  // the detection's: 2 mm and 2° off
  error.translation() = Vector3(0.0015, -0.001, 0.001);
  error.linear() = Eigen::AngleAxisd(2 * M_PI / 180, Vector3(1, 1, 0).normalized()).toRotationMatrix();
  const Isometry3 X_GK_detected = h.X_GK_true * error;
  const std::vector<DepthView> views = h.Views(e, X_GK_detected);
  const GraspedPoseEstimate est = e.Estimate(views, kObjectSegment, h.X_WG, X_GK_detected, 3);
  ASSERT_TRUE(est.ok) << est.detail;
  EXPECT_GT(est.cloud_points, PoseEstimatorParams{}.min_cloud_points);
  EXPECT_LT((est.X_GK.translation() - h.X_GK_true.translation()).norm(), 0.0005);
  EXPECT_LT(Angle(h.X_GK_true.inverse() * est.X_GK), 0.2 * M_PI / 180);
  // The same views and seed, the same estimate.
  const GraspedPoseEstimate again = e.Estimate(views, kObjectSegment, h.X_WG, X_GK_detected, 3);
  EXPECT_TRUE(again.X_GK.matrix() == est.X_GK.matrix());

  // Nothing of another segment in view: no estimate, and why.
  const GraspedPoseEstimate none = e.Estimate(views, kObjectSegment + 1, h.X_WG, X_GK_detected, 3);
  EXPECT_FALSE(none.ok);
  EXPECT_EQ(none.cloud_points, 0);
  EXPECT_NE(none.detail.find("points"), std::string::npos) << none.detail;
}

}  // namespace
}  // namespace kpam2
