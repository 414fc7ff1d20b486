#include "perception/keypoint_detector.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace kpam2 {
namespace {

Vector3 RandomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  Vector3 v(n(rng), n(rng), n(rng));
  return v.norm() > 1e-12 ? Vector3(v.normalized()) : Vector3(Vector3::UnitX());
}

double Percentile(std::vector<double> v, double q) {
  const size_t k = static_cast<size_t>(std::clamp(q, 0.0, 1.0) * (v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

}  // namespace

KeypointDetection OracleKeypointDetector::Detect(const DetectionInput& in, std::mt19937_64& rng) const {
  // Draw order fixed: position (3), rotation axis (3) and angle (1), outlier test and direction.
  std::normal_distribution<double> n(0, 1);
  Vector3 dp(n(rng), n(rng), n(rng));
  dp *= noise_.position_sigma_m;
  const Vector3 axis = RandomUnit(rng);
  const double angle = noise_.orientation_sigma_rad * n(rng);
  std::uniform_real_distribution<double> u(0, 1);
  const bool outlier = u(rng) < noise_.outlier_probability;
  const Vector3 dir = RandomUnit(rng);
  if (outlier) dp = noise_.outlier_m * dir;
  KeypointDetection d;
  d.ok = true;
  d.X_WK = in.X_WK_true;
  d.X_WK.translation() += dp;
  d.X_WK.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix() * in.X_WK_true.linear();
  if (outlier) d.detail = "outlier";
  return d;
}

KeypointDetection GeometricPegDetector::Detect(const DetectionInput& in, std::mt19937_64&) const {
  KeypointDetection d;
  const std::vector<Vector3>& c = in.cloud_W;
  if (static_cast<int>(c.size()) < p_.min_points) {
    d.detail = "only " + std::to_string(c.size()) + " points of the object in view";
    return d;
  }
  Vector3 mean = Vector3::Zero();
  for (const Vector3& p : c) mean += p;
  mean /= static_cast<double>(c.size());
  Matrix3 C = Matrix3::Zero();
  for (const Vector3& p : c) C += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Matrix3> eig(C);
  Vector3 a = eig.eigenvectors().col(2);  // the principal axis
  if (a.z() > 0) a = -a;                  // towards the table: the tip of a peg standing on it
  std::vector<double> s;
  for (const Vector3& p : c) s.push_back((p - mean).dot(a));
  const double s_tip = Percentile(s, 0.998);
  // The tip section: the points near the lower extreme, in the plane across the axis.
  const Vector3 e1 = eig.eigenvectors().col(0), e2 = a.cross(e1).normalized();
  std::vector<Eigen::Vector2d> q;
  for (size_t i = 0; i < c.size(); ++i)
    if (s[i] >= s_tip - p_.tip_slab_m) q.emplace_back((c[i] - mean).dot(e1), (c[i] - mean).dot(e2));
  if (q.size() < 20) {
    d.detail = "too few points near the tip";
    return d;
  }
  // The section's orientation: the minimum-area bounding rectangle over 0.5° steps in [0, 90°);
  // its centre is the axis, its longer side x (a rectangle's width; any facet for regular ones).
  double best_area = 1e18, best_th = 0;
  Eigen::Vector2d best_center = Eigen::Vector2d::Zero(), best_size = Eigen::Vector2d::Zero();
  for (int k = 0; k < 180; ++k) {
    const double th = k * M_PI / 360;
    const Eigen::Vector2d u(std::cos(th), std::sin(th)), v(-std::sin(th), std::cos(th));
    double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9;
    for (const auto& p : q) {
      u0 = std::min(u0, p.dot(u));
      u1 = std::max(u1, p.dot(u));
      v0 = std::min(v0, p.dot(v));
      v1 = std::max(v1, p.dot(v));
    }
    const double area = (u1 - u0) * (v1 - v0);
    if (area < best_area) {
      best_area = area;
      best_th = th;
      best_center = 0.5 * (u0 + u1) * u + 0.5 * (v0 + v1) * v;
      best_size = Eigen::Vector2d(u1 - u0, v1 - v0);
    }
  }
  double th = best_th;
  if (best_size.y() > best_size.x()) th += M_PI / 2;  // x along the longer side
  const Vector3 x = std::cos(th) * e1 + std::sin(th) * e2;
  d.X_WK.linear().col(2) = a;
  d.X_WK.linear().col(0) = x;
  d.X_WK.linear().col(1) = a.cross(x);
  d.X_WK.translation() = mean + s_tip * a + best_center.x() * e1 + best_center.y() * e2;
  d.ok = true;
  return d;
}

}  // namespace kpam2
