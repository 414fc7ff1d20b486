#include "tasks/lego/lego_task.h"

#include <cmath>
#include <cstdio>

#include "objects/lego.h"

namespace kpam2::experiment {

BrickPlacement ClassifyBrickPlacement(const Isometry3& X_TK, double pitch_m) {
  BrickPlacement b;
  const Vector3 p = X_TK.translation();
  b.height_m = p.z();
  b.lateral_m = p.head<2>().norm();
  const Vector3 z_K = X_TK.linear().col(2), x_K = X_TK.linear().col(0);
  b.tilt_rad = std::acos(std::clamp(-z_K.z(), -1.0, 1.0));
  double yaw = std::abs(std::atan2(x_K.y(), x_K.x()));  // [0, π]
  if (yaw > M_PI / 2) yaw = M_PI - yaw;                  // a brick is symmetric under a half turn
  b.yaw_rad = yaw;
  const bool down = b.height_m <= kLegoSeatedHeightM && b.tilt_rad <= kLegoSeatedTiltRad;
  const bool square = b.yaw_rad <= kLegoAlignedYawRad;
  if (down && square && b.lateral_m <= kLegoAlignedM) {
    b.success = true;
    return b;
  }
  const long ix = std::lround(p.x() / pitch_m), iy = std::lround(p.y() / pitch_m);
  const bool on_grid = std::abs(p.x() - ix * pitch_m) <= kLegoAlignedM && std::abs(p.y() - iy * pitch_m) <= kLegoAlignedM;
  char text[160];
  if (down && square && on_grid) {
    b.failure = Failure::kOffByStud;
    std::snprintf(text, sizeof text, "seated %ld x %ld studs off the target", ix, iy);
  } else if (b.height_m >= kLegoOnStudsHeightM) {
    b.failure = Failure::kNotSeated;
    std::snprintf(text, sizeof text, "on the stud tops, %.2f mm up, %.2f mm from the target", b.height_m * 1e3,
                  b.lateral_m * 1e3);
  } else {
    b.failure = Failure::kJam;
    std::snprintf(text, sizeof text, "part-way down, %.2f mm up, tilted %.1f deg, turned %.1f deg", b.height_m * 1e3,
                  b.tilt_rad * 180 / M_PI, b.yaw_rad * 180 / M_PI);
  }
  b.detail = text;
  return b;
}

void ScoreBrickOnStuds(const Isometry3& X_HK, bool, PegHoleOutcome* out) {
  const BrickPlacement b = ClassifyBrickPlacement(X_HK, objects::kLegoPitchM);
  out->success = out->failure == Failure::kNone && b.success;
  if (out->failure == Failure::kNone) {
    out->failure = b.failure;
    out->detail = b.detail;
  } else if (out->detail.empty() || out->failure == Failure::kJointLimit) {
    out->detail += (out->detail.empty() ? "" : "; ") + std::string("brick state: ") + (b.success ? "seated" : b.detail);
  }
}

}  // namespace kpam2::experiment
