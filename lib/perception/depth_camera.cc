#include "perception/depth_camera.h"

#include <algorithm>
#include <cmath>

namespace kpam2 {
namespace {

Vector3 Unproject(const render::CameraIntrinsics& k, int u, int v, double z) {
  return Vector3((u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z);
}

}  // namespace

cv::Mat AddDepthNoise(const cv::Mat& depth, const render::CameraIntrinsics& k, const DepthNoiseParams& p,
                      Rng& rng) {
  CV_Assert(depth.type() == CV_32FC1);
  const int w = depth.cols, h = depth.rows;
  const auto z_at = [&](int u, int v) -> double {
    return u < 0 || v < 0 || u >= w || v >= h ? 0.0 : static_cast<double>(depth.at<float>(v, u));
  };

  // 1–2. Which pixels return at all, judged on the exact geometry.
  cv::Mat valid(h, w, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const double z = z_at(u, v);
      if (z <= 0) continue;
      bool keep = true;
      const int r = std::max(1, p.edge_dropout_px);
      if (p.edge_jump_m > 0 && p.edge_dropout_px > 0) {
        for (int dv = -r; dv <= r && keep; ++dv) {
          for (int du = -r; du <= r && keep; ++du) {
            const double zn = z_at(u + du, v + dv);
            keep = !(zn <= 0 || std::abs(zn - z) > p.edge_jump_m);
          }
        }
      }
      if (keep && p.grazing_dropout_rad > 0) {
        const double zl = z_at(u - 1, v), zr = z_at(u + 1, v), zu = z_at(u, v - 1), zd = z_at(u, v + 1);
        if (zl > 0 && zr > 0 && zu > 0 && zd > 0) {
          const Vector3 n = (Unproject(k, u + 1, v, zr) - Unproject(k, u - 1, v, zl))
                                .cross(Unproject(k, u, v + 1, zd) - Unproject(k, u, v - 1, zu));
          const Vector3 ray = Unproject(k, u, v, z);
          if (n.norm() > 0) {
            const double c = std::abs(n.dot(ray)) / (n.norm() * ray.norm());
            keep = std::acos(std::min(1.0, c)) <= p.grazing_dropout_rad;
          }
        }
      }
      valid.at<uint8_t>(v, u) = keep ? 1 : 0;
    }
  }

  // 3–5. The value each returning pixel reads.
  cv::Mat out(h, w, CV_32FC1, cv::Scalar(0));
  const double fb = k.fx * p.baseline_m;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      if (!valid.at<uint8_t>(v, u)) continue;
      int us = u, vs = v;
      if (p.lateral_sigma_px > 0) {
        us = u + static_cast<int>(std::lround(p.lateral_sigma_px * rng.Normal()));
        vs = v + static_cast<int>(std::lround(p.lateral_sigma_px * rng.Normal()));
        if (us < 0 || vs < 0 || us >= w || vs >= h || !valid.at<uint8_t>(vs, us)) {
          us = u;
          vs = v;
        }
      }
      double z = z_at(us, vs);
      if (p.axial_sigma_at_1m_m > 0) z += p.axial_sigma_at_1m_m * z * z * rng.Normal();
      if (p.disparity_step_px > 0 && fb > 0 && z > 0) {
        const double d = std::max(p.disparity_step_px, std::round(fb / z / p.disparity_step_px) * p.disparity_step_px);
        z = fb / d;
      }
      out.at<float>(v, u) = z > 0 ? static_cast<float>(z) : 0.0f;
    }
  }
  return out;
}

std::vector<Vector3> UnprojectSegment(const cv::Mat& depth, const cv::Mat& segmentation, int id,
                                      const render::CameraIntrinsics& k, int stride) {
  CV_Assert(depth.type() == CV_32FC1 && segmentation.type() == CV_32SC1 && depth.size() == segmentation.size());
  stride = std::max(1, stride);
  std::vector<Vector3> points;
  for (int v = 0; v < depth.rows; v += stride) {
    for (int u = 0; u < depth.cols; u += stride) {
      const double z = depth.at<float>(v, u);
      if (z > 0 && segmentation.at<int32_t>(v, u) == id) points.push_back(Unproject(k, u, v, z));
    }
  }
  return points;
}

}  // namespace kpam2
