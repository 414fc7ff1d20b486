// The simulation's depth cameras: the world rendered into the observations perception receives
// (perception/depth_view.h), so that perception never sees a sim::World.
#pragma once

#include <vector>

#include "common/notation.h"
#include "perception/depth_view.h"
#include "render/renderer.h"
#include "sim/world.h"

namespace kpam2::viz {

// Depth and segmentation images of `world` as it is now, one view per camera pose X_WC (OpenCV
// convention) in that order, all with `intrinsics`. Segmentation ids as WorldScene's
// (BodySegmentId, RobotLinkSegmentId); depth exact, without camera noise. Rendered with this
// thread's context (render::ThreadContext).
std::vector<DepthView> RenderDepthViews(const sim::World& world, const std::vector<Isometry3>& X_WC,
                                        const render::CameraIntrinsics& intrinsics);

}  // namespace kpam2::viz
