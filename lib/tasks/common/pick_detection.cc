#include "tasks/common/pick_detection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "common/profile.h"
#include "perception/pose_estimator.h"
#include "perception/wrist_camera.h"
#include "render/renderer.h"
#include "viz/depth_views.h"
#include "viz/world_scene.h"

namespace kpam2::experiment {
namespace {

constexpr int kMinInHandPoints = 200;  // the in-hand look's, as the pose baseline's registration needs

}  // namespace

int HeldObjectSegmentId(const sim::World& world, int body) {
  return world.IsAttached(body) ? viz::RobotLinkSegmentId(world.robot().LinkIndex(world.BodyName(body)))
                                : viz::BodySegmentId(body);
}

std::unique_ptr<KeypointDetector> MakeStartDetector(const StartSpec& start) {
  if (start.detector == "geometric") return std::make_unique<GeometricPegDetector>();
  OracleNoise n;
  n.position_sigma_m = start.oracle_position_sigma_m;
  n.orientation_sigma_rad = start.oracle_orientation_sigma_rad;
  n.outlier_probability = start.oracle_outlier_probability;
  n.outlier_m = start.oracle_outlier_m;
  return std::make_unique<OracleKeypointDetector>(n);
}

GraspedEstimator InHandLook(const PoseBaselineSpec& cam, const StartSpec& start, const Isometry3& X_OK_held,
                            int symmetry_order, std::uint64_t seed) {
  const int n_sym = std::max(1, symmetry_order);
  return [X_OK_held, n_sym, seed, cam, start](const sim::World& world, int body, const Isometry3& X_WG,
                                              const Isometry3& X_GK_pick) {
    std::optional<ScopedPart> timed(std::in_place, ProfilePart::kRendering);
    const std::vector<DepthView> views =
        viz::RenderDepthViews(world, HeldObjectCameraPoses(cam.views, cam.distance_m, X_WG, X_GK_pick),
                              render::CameraIntrinsics::FromVerticalFov(cam.width_px, cam.height_px, cam.fov_y_rad));
    timed.emplace(ProfilePart::kPerception);
    const int segment = HeldObjectSegmentId(world, body);
    Rng rng(seed);
    DetectionInput in;
    in.cloud_W = SegmentCloud(views, segment, cam.noise, rng);
    in.X_WK_true = world.BodyPose(body) * X_OK_held;
    GraspedEstimate e;
    e.ok = true;
    e.X_GK = X_GK_pick;
    e.points = static_cast<int>(in.cloud_W.size());
    e.fitness = e.rmse_m = std::numeric_limits<double>::quiet_NaN();  // (no registration)
    if (e.points < kMinInHandPoints) {
      e.detail = "in-hand look: only " + std::to_string(e.points) + " points of the object in view; the pick's estimate kept";
      return e;
    }
    const KeypointDetection det = MakeStartDetector(start)->Detect(in, rng);
    if (!det.ok) {
      e.detail = "in-hand look: no detection (" + det.detail + "); the pick's estimate kept";
      return e;
    }
    const Isometry3 X_GK_seen = X_WG.inverse() * det.X_WK;
    double best = 1e9;
    for (int k = 0; k < n_sym; ++k) {
      const Isometry3 X_GK_k = X_GK_seen * Isometry3(Eigen::AngleAxisd(2 * M_PI * k / n_sym, Vector3::UnitZ()));
      const double a = Eigen::AngleAxisd((X_GK_pick.inverse() * X_GK_k).linear()).angle();
      if (a < best) best = a, e.X_GK = X_GK_k;
    }
    return e;
  };
}

}  // namespace kpam2::experiment
