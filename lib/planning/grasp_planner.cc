#include "planning/grasp_planner.h"

#include <algorithm>
#include <cmath>


namespace kpam2::planning {
namespace {

constexpr size_t kMinPoints = 30;

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const size_t k = static_cast<size_t>(std::clamp(q, 0.0, 1.0) * (v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

// The points of the band the fingers would hold, and the fingertip height.
std::vector<Vector3> Band(const std::vector<Vector3>& cloud, double table_z, const GripperGeometry& g, double* z_tip,
                          double* z_top) {
  std::vector<double> z;
  for (const Vector3& p : cloud) z.push_back(p.z());
  *z_top = Percentile(z, 0.995);
  *z_tip = std::max(*z_top - g.max_depth_m, table_z + g.tip_clearance_m);
  std::vector<Vector3> band;
  for (const Vector3& p : cloud)
    if (p.z() >= *z_tip) band.push_back(p);
  return band;
}

GraspPlan Plan(const std::vector<Vector3>& band, double z_tip, const Vector3& closing, const GripperGeometry& g) {
  GraspPlan plan;
  const Vector3 x = Vector3(closing.x(), closing.y(), 0).normalized();
  const Vector3 zg(0, 0, -1);
  const Vector3 y = zg.cross(x);
  std::vector<double> along_x, along_y;
  for (const Vector3& p : band) {
    along_x.push_back(p.dot(x));
    along_y.push_back(p.dot(y));
  }
  const double x0 = Percentile(along_x, 0.005), x1 = Percentile(along_x, 0.995);
  const double y0 = Percentile(along_y, 0.005), y1 = Percentile(along_y, 0.995);
  plan.width_m = x1 - x0;
  plan.opening_m = plan.width_m + 2 * g.open_margin_m;
  if (plan.width_m < 0.001) {
    plan.detail = "the top part is thinner than 1 mm across the fingers";
    return plan;
  }
  if (plan.opening_m > g.max_opening_m) {
    plan.detail = "the top part (" + std::to_string(plan.width_m * 1e3) + " mm) is wider than the gripper's stroke";
    return plan;
  }
  plan.X_WG.linear().col(0) = x;
  plan.X_WG.linear().col(1) = y;
  plan.X_WG.linear().col(2) = zg;
  const Vector3 c = 0.5 * (x0 + x1) * x + 0.5 * (y0 + y1) * y;
  plan.X_WG.translation() = Vector3(c.x(), c.y(), z_tip + g.finger_beyond_tool_m);
  plan.ok = true;
  return plan;
}

}  // namespace

GraspPlan PlanTopGrasp(const std::vector<Vector3>& cloud, double table_z, const GripperGeometry& g) {
  GraspPlan fail;
  if (cloud.size() < kMinPoints) {
    fail.detail = "only " + std::to_string(cloud.size()) + " points of the object in view";
    return fail;
  }
  double z_tip = 0, z_top = 0;
  const std::vector<Vector3> band = Band(cloud, table_z, g, &z_tip, &z_top);
  if (band.size() < kMinPoints) {
    fail.detail = "too few points on the object's top part";
    return fail;
  }
  // Close across the narrower side of the band's smallest bounding rectangle in xy, robustly (the
  // 1–99 % extents, so that a few noisy points do not turn it): 1° steps, then 0.1° about the best.
  // For a box handle that is its sides; for a round one any direction.
  const auto extents = [&](double th, double* w, double* l) {
    const Eigen::Vector2d u(std::cos(th), std::sin(th)), v(-std::sin(th), std::cos(th));
    std::vector<double> a, b;
    a.reserve(band.size());
    b.reserve(band.size());
    for (const Vector3& p : band) {
      a.push_back(p.head<2>().dot(u));
      b.push_back(p.head<2>().dot(v));
    }
    *w = Percentile(a, 0.99) - Percentile(a, 0.01);
    *l = Percentile(b, 0.99) - Percentile(b, 0.01);
    return *w * *l;
  };
  double best_area = 1e18, best_th = 0, best_w = 0, best_l = 0;
  const auto consider = [&](double th) {
    double w = 0, l = 0;
    const double area = extents(th, &w, &l);
    if (area < best_area) {
      best_area = area;
      best_th = th;
      best_w = w;
      best_l = l;
    }
  };
  for (int k = 0; k < 90; ++k) consider(k * M_PI / 180);
  const double coarse = best_th;
  for (int k = -10; k <= 10; ++k) consider(coarse + k * M_PI / 1800);
  const double th = best_l < best_w ? best_th + M_PI / 2 : best_th;  // across the narrower side
  return Plan(band, z_tip, Vector3(std::cos(th), std::sin(th), 0), g);
}

GraspPlan PlanTopGraspAtEnd(const std::vector<Vector3>& cloud, double table_z, const Vector3& axis_W,
                            const GripperGeometry& g) {
  GraspPlan fail;
  const Vector3 a = Vector3(axis_W.x(), axis_W.y(), 0);
  if (a.norm() < 1e-6) {
    fail.detail = "the object's axis is vertical: not lying";
    return fail;
  }
  const Vector3 u = a.normalized();
  std::vector<double> along;
  along.reserve(cloud.size());
  for (const Vector3& p : cloud) along.push_back(p.dot(u));
  const double s_end = Percentile(along, 0.995);
  std::vector<Vector3> end;
  for (const Vector3& p : cloud)
    if (p.dot(u) >= s_end - g.pad_width_m - g.end_inset_m) end.push_back(p);
  if (cloud.size() < kMinPoints || end.size() < kMinPoints) {
    fail.detail = "too few points on the object's end";
    return fail;
  }
  double z_tip = 0, z_top = 0;
  const std::vector<Vector3> band = Band(end, table_z, g, &z_tip, &z_top);
  if (band.size() < kMinPoints) {
    fail.detail = "too few points on the object's end";
    return fail;
  }
  GraspPlan plan = Plan(band, z_tip, Vector3(-u.y(), u.x(), 0), g);
  if (!plan.ok) return plan;
  // The pads centred over the end's last pad width, whatever the band's extent along the axis.
  const Vector3 c = plan.X_WG.translation();
  plan.X_WG.translation() = c + (s_end - g.end_inset_m - 0.5 * g.pad_width_m - c.dot(u)) * u;
  return plan;
}

GraspPlan PlanTopGraspAcross(const std::vector<Vector3>& cloud, double table_z, const Vector3& closing,
                             const GripperGeometry& g) {
  double z_tip = 0, z_top = 0;
  const std::vector<Vector3> band = Band(cloud, table_z, g, &z_tip, &z_top);
  if (band.size() < kMinPoints) {
    GraspPlan fail;
    fail.detail = "too few points on the object's top part";
    return fail;
  }
  return Plan(band, z_tip, closing, g);
}

}  // namespace kpam2::planning
