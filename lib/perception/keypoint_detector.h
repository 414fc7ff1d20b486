// Keypoint detection from the wrist camera (paper Sec. III-A; kPAM [11]): the held object's
// keypoint in W, detected once while the object lies on the table, before the grasp. One
// interface, two implementations:
//  - OracleKeypointDetector: the true keypoint plus a configured error (Gaussian position and
//    orientation, and outliers: with a probability, a position error of a fixed size in a random
//    direction). The documented stand-in for a learned detector (no network weights here): its
//    error distribution is the scenario's, nothing else.
//  - GeometricPegDetector: works from the segmented depth cloud alone, for pegs (and USB drives)
//    standing on their tip: the principal axis of the cloud is the peg axis, its lower extreme
//    the tip (peg_end) — the axis refined through the section centres of two slabs of the body —,
//    and the section's orientation about the axis the rectangle whose sides hold the most of the
//    points near the tip. Its error is whatever the geometry and the camera noise make it.
#pragma once

#include "common/random.h"
#include <string>
#include <vector>

#include "common/notation.h"

namespace kpam2 {

struct KeypointDetection {
  bool ok = false;
  std::string detail;
  Isometry3 X_WK = Isometry3::Identity();
};

struct DetectionInput {
  std::vector<Vector3> cloud_W;                 // the object's segmented points, in W
  Isometry3 X_WK_true = Isometry3::Identity();  // the oracle only (see above)
};

class KeypointDetector {
 public:
  virtual ~KeypointDetector() = default;
  virtual KeypointDetection Detect(const DetectionInput& input, Rng& rng) const = 0;
};

struct OracleNoise {
  double position_sigma_m = 0;
  double orientation_sigma_rad = 0;
  double outlier_probability = 0;
  double outlier_m = 0.01;
};

class OracleKeypointDetector final : public KeypointDetector {
 public:
  explicit OracleKeypointDetector(OracleNoise noise) : noise_(noise) {}
  KeypointDetection Detect(const DetectionInput& input, Rng& rng) const override;

 private:
  OracleNoise noise_;
};

struct GeometricPegDetectorParams {
  int min_points = 150;
  double tip_slab_m = 0.008;  // points within this of the lower extreme describe the tip section
};

class GeometricPegDetector final : public KeypointDetector {
 public:
  explicit GeometricPegDetector(GeometricPegDetectorParams params = {}) : p_(params) {}
  KeypointDetection Detect(const DetectionInput& input, Rng& rng) const override;

 private:
  GeometricPegDetectorParams p_;
};

}  // namespace kpam2
