#include "perception/keypoint_detector.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace kpam2 {
namespace {

Vector3 RandomUnit(Rng& rng) {
  Vector3 v;
  for (int i = 0; i < 3; ++i) v[i] = rng.Normal();
  return v.norm() > 1e-12 ? Vector3(v.normalized()) : Vector3(Vector3::UnitX());
}

double Percentile(std::vector<double> v, double q) {
  const size_t k = static_cast<size_t>(std::clamp(q, 0.0, 1.0) * (v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

}  // namespace

KeypointDetection OracleKeypointDetector::Detect(const DetectionInput& in, Rng& rng) const {
  // Draw order fixed: position (3), rotation axis (3) and angle (1), outlier test and direction.
  Vector3 dp;
  for (int i = 0; i < 3; ++i) dp[i] = rng.Normal();
  dp *= noise_.position_sigma_m;
  const Vector3 axis = RandomUnit(rng);
  const double angle = noise_.orientation_sigma_rad * rng.Normal();
  const bool outlier = rng.Uniform01() < noise_.outlier_probability;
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

KeypointDetection GeometricPegDetector::Detect(const DetectionInput& in, Rng&) const {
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
  // The section in a slab across the axis: the centre and orientation of the smallest bounding
  // rectangle of the points whose coordinate along the axis lies in [lo, hi] (0.5° steps).
  struct Slab {
    bool ok = false;
    Vector3 center = Vector3::Zero();
    Vector3 x = Vector3::UnitX();
  };
  const auto slab = [&](const Vector3& axis, const Vector3& origin, double lo, double hi) {
    Slab out;
    const Vector3 e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
    std::vector<Eigen::Vector2d> q;
    for (const Vector3& p : c) {
      const double t = (p - origin).dot(axis);
      if (t >= lo && t <= hi) q.emplace_back((p - origin).dot(e1), (p - origin).dot(e2));
    }
    if (q.size() < 20) return out;
    // The orientation that puts the most points on the rectangle's sides (within 1 mm): what
    // the cameras see of a prism is a few of its faces, an L whose minimum-area rectangle is
    // turned; on the sides' rectangle every one of those points lies on an edge.
    double best_score = -1, best_area = 1e18, best_th = 0;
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
      int on_edge = 0;
      for (const auto& p : q) {
        const double du = std::min(p.dot(u) - u0, u1 - p.dot(u)), dv = std::min(p.dot(v) - v0, v1 - p.dot(v));
        on_edge += std::min(du, dv) < 0.001;
      }
      const double area = (u1 - u0) * (v1 - v0);
      if (on_edge > best_score || (on_edge == best_score && area < best_area)) {
        best_score = on_edge;
        best_area = area;
        best_th = th;
        best_center = 0.5 * (u0 + u1) * u + 0.5 * (v0 + v1) * v;
        best_size = Eigen::Vector2d(u1 - u0, v1 - v0);
      }
    }
    double th = best_th;
    if (best_size.y() > best_size.x()) th += M_PI / 2;  // x along the longer side
    out.ok = true;
    out.center = origin + best_center.x() * e1 + best_center.y() * e2 + 0.5 * (lo + hi) * axis;
    out.x = std::cos(th) * e1 + std::sin(th) * e2;
    return out;
  };
  const auto tip_extent = [&](const Vector3& axis, const Vector3& origin) {
    std::vector<double> s;
    s.reserve(c.size());
    for (const Vector3& p : c) s.push_back((p - origin).dot(axis));
    return Percentile(s, 0.998);
  };
  // The axis through the section centres of two slabs of the body (near the tip and 20 mm up),
  // refined once: the principal axis alone leans towards the handle and the side the cameras see.
  for (int pass = 0; pass < 2; ++pass) {
    const double s_tip = tip_extent(a, mean);
    const Slab lower = slab(a, mean, s_tip - p_.tip_slab_m, s_tip);
    const Slab upper = slab(a, mean, s_tip - 0.020 - p_.tip_slab_m, s_tip - 0.020);
    if (!lower.ok || !upper.ok) break;
    a = (lower.center - upper.center).normalized();
    mean = lower.center;
  }
  const double s_tip = tip_extent(a, mean);
  const Slab tip = slab(a, mean, s_tip - p_.tip_slab_m, s_tip);
  if (!tip.ok) {
    d.detail = "too few points near the tip";
    return d;
  }
  const Vector3 x = (tip.x - tip.x.dot(a) * a).normalized();
  d.X_WK.linear().col(2) = a;
  d.X_WK.linear().col(0) = x;
  d.X_WK.linear().col(1) = a.cross(x);
  d.X_WK.translation() = tip.center + 0.5 * p_.tip_slab_m * a;  // the slab's centre → its lower face
  d.ok = true;
  return d;
}

}  // namespace kpam2
