#include "perception/wrist_camera.h"

#include "perception/depth_camera.h"

namespace kpam2 {

std::vector<Vector3> SegmentCloud(const std::vector<DepthView>& views, int segment_id, const DepthNoiseParams& noise,
                                  Rng& rng) {
  std::vector<Vector3> cloud_W;
  for (const DepthView& view : views) {
    const cv::Mat depth = AddDepthNoise(view.depth, view.intrinsics, noise, rng);
    for (const Vector3& p_C : UnprojectSegment(depth, view.segmentation, segment_id, view.intrinsics)) {
      cloud_W.push_back(view.X_WC * p_C);
    }
  }
  return cloud_W;
}

}  // namespace kpam2
