#include "perception/pose_estimator.h"

#include <cmath>
#include <stdexcept>

#include "perception/depth_camera.h"
#include "render/mesh.h"

namespace kpam2 {

PoseKeypointEstimator::PoseKeypointEstimator(const objects::ObjectInstance& t, const std::string& keypoint,
                                             PoseEstimatorParams params)
    : template_name_(t.name), p_(std::move(params)) {
  const auto k = t.keypoints.find(keypoint);
  if (k == t.keypoints.end()) throw std::invalid_argument("template " + t.name + " has no keypoint " + keypoint);
  X_TK_ = k->second;
  if (t.render_mesh_path.empty()) throw std::invalid_argument("template " + t.name + " has no mesh");
  const render::TriangleMesh mesh = render::LoadMesh(t.render_mesh_path);
  std::vector<Vector3> vertices;
  vertices.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) vertices.push_back(v.cast<double>());
  std::vector<Eigen::Vector3i> triangles;
  for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
    triangles.emplace_back(mesh.indices[i], mesh.indices[i + 1], mesh.indices[i + 2]);
  }
  // The template is sampled once, with a fixed seed: it is model data, the same for every trial.
  target_ = std::make_unique<IcpTarget>(SampleMesh(vertices, triangles, p_.template_points, 1));
}

PoseKeypointEstimator::~PoseKeypointEstimator() = default;

std::vector<Isometry3> HeldObjectCameraPoses(const std::vector<CameraView>& views, double distance_m,
                                             const Isometry3& X_WG, const Isometry3& X_GK_detected) {
  const Vector3 p_WTarget = 0.5 * (X_WG.translation() + (X_WG * X_GK_detected).translation());
  std::vector<Isometry3> X_WC;
  for (const CameraView& view : views) {
    const Vector3 dir(std::cos(view.elevation_rad) * std::cos(view.azimuth_rad),
                      std::cos(view.elevation_rad) * std::sin(view.azimuth_rad), std::sin(view.elevation_rad));
    X_WC.push_back(render::LookAt(p_WTarget + distance_m * dir, p_WTarget, Vector3::UnitZ()));
  }
  return X_WC;
}

std::vector<Isometry3> PoseKeypointEstimator::CameraPoses(const Isometry3& X_WG, const Isometry3& X_GK_detected) const {
  return HeldObjectCameraPoses(p_.views, p_.distance_m, X_WG, X_GK_detected);
}

render::CameraIntrinsics PoseKeypointEstimator::Intrinsics() const {
  return render::CameraIntrinsics::FromVerticalFov(p_.width, p_.height, p_.fov_y_rad);
}

GraspedPoseEstimate PoseKeypointEstimator::Estimate(const std::vector<DepthView>& views, int segment_id,
                                                    const Isometry3& X_WG, const Isometry3& X_GK_detected,
                                                    std::uint64_t seed) const {
  GraspedPoseEstimate e;
  const Isometry3 X_GW = X_WG.inverse();
  Rng rng(seed);
  std::vector<Vector3> cloud_G;
  for (const DepthView& view : views) {
    const cv::Mat depth = AddDepthNoise(view.depth, view.intrinsics, p_.noise, rng);
    const Isometry3 X_GC = X_GW * view.X_WC;
    for (const Vector3& p_C : UnprojectSegment(depth, view.segmentation, segment_id, view.intrinsics)) {
      cloud_G.push_back(X_GC * p_C);
    }
  }
  if (static_cast<int>(cloud_G.size()) < p_.min_cloud_points) {
    e.detail = "only " + std::to_string(cloud_G.size()) + " points of the object in view";
    e.cloud_points = static_cast<int>(cloud_G.size());
    return e;
  }
  // Thin to at most max_cloud_points, evenly over the image order.
  std::vector<Vector3> source;
  const size_t n = cloud_G.size(), m = std::min<size_t>(n, static_cast<size_t>(p_.max_cloud_points));
  source.reserve(m);
  for (size_t i = 0; i < m; ++i) source.push_back(cloud_G[i * n / m]);
  e.cloud_points = static_cast<int>(source.size());

  // Initial alignment: the template's keypoint on the detected one. X_TS maps G into T.
  const Isometry3 X_GT_init = X_GK_detected * X_TK_.inverse();
  const IcpResult r = target_->Register(source, X_GT_init.inverse(), p_.icp);
  e.iterations = r.iterations;
  e.fitness = r.fitness;
  e.rmse_m = r.rmse_m;
  if (!r.converged) {
    e.detail = "registration did not converge: " + r.reason;
    return e;
  }
  e.ok = true;
  e.X_GK = r.X_TS.inverse() * X_TK_;
  return e;
}

}  // namespace kpam2
