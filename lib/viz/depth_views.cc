#include "viz/depth_views.h"

#include "render/thread_context.h"
#include "viz/world_scene.h"

namespace kpam2::viz {

std::vector<DepthView> RenderDepthViews(const sim::World& world, const std::vector<Isometry3>& X_WC,
                                        const render::CameraIntrinsics& intrinsics) {
  const WorldScene scene(world);
  const render::Scene frame = scene.Calc(world);
  render::OsmesaContext& context = render::ThreadContext(intrinsics.width, intrinsics.height);
  std::vector<DepthView> views;
  views.reserve(X_WC.size());
  for (const Isometry3& X : X_WC) {
    render::RenderOutput out = render::Render(context, frame, X, intrinsics, {false, true, true});
    views.push_back({std::move(out.depth), std::move(out.segmentation), intrinsics, X});
  }
  return views;
}

}  // namespace kpam2::viz
