#include "perception/wrist_camera.h"

#include <memory>

#include "perception/depth_camera.h"
#include "render/renderer.h"
#include "viz/world_scene.h"

namespace kpam2 {

std::vector<Vector3> CaptureBodyCloud(const sim::World& world, int body, const std::vector<Isometry3>& X_WC,
                                      const WristCameraParams& p, std::mt19937_64& rng) {
  thread_local std::unique_ptr<render::OsmesaContext> context;
  thread_local int context_w = 0, context_h = 0;
  if (!context || context_w != p.width || context_h != p.height) {
    context = std::make_unique<render::OsmesaContext>(p.width, p.height);
    context_w = p.width;
    context_h = p.height;
  }
  const auto intrinsics = render::CameraIntrinsics::FromVerticalFov(p.width, p.height, p.fov_y_rad);
  const viz::WorldScene scene(world);
  const render::Scene frame = scene.Calc(world);
  std::vector<Vector3> cloud;
  for (const Isometry3& X : X_WC) {
    const render::RenderOutput out = render::Render(*context, frame, X, intrinsics, {false, true, true});
    const cv::Mat depth = AddDepthNoise(out.depth, intrinsics, p.noise, rng);
    for (const Vector3& p_C : UnprojectSegment(depth, out.segmentation, body, intrinsics)) cloud.push_back(X * p_C);
  }
  return cloud;
}

}  // namespace kpam2
