#include "experiment/task_common.h"

#include <algorithm>

#include "robot/kinematics.h"

namespace kpam2::experiment {

sim::BodySpec TableBody() {
  sim::BodySpec table;
  table.name = "table";
  Geometry top;
  top.size = Vector3(1.4, 1.6, kTableThickness);
  top.X_LG.translation() = Vector3(0.4, 0, -kTableThickness / 2);
  top.rgba = Eigen::Vector4d(0.66, 0.53, 0.40, 1);  // light oak
  table.collision = {top};
  table.friction = 0.5;
  return table;
}

sim::BodySpec FromInstance(const objects::ObjectInstance& o, const Isometry3& X_WO) {
  sim::BodySpec b;
  b.name = o.name;
  b.collision = o.collision;
  for (auto& g : b.collision) g.rgba = o.rgba;
  if (!o.render_mesh_path.empty()) {
    Geometry vis;
    vis.shape = Geometry::Shape::kMesh;
    vis.mesh_path = o.render_mesh_path;
    vis.rgba = o.rgba;
    b.visual = {vis};
  }
  b.inertia = o.inertia;
  b.X_WO = X_WO;
  b.friction = 0.3;
  return b;
}

RobotModel IdentifyPayload(const RobotModel& robot, const VectorX& q, const Vector6& F_rest_S, const Isometry3& X_GK_est,
                           double g) {
  const int sensor = robot.ChildLinkOfJoint(ArmFrames{}.sensor_joint);
  const int tool = robot.LinkIndex(ArmFrames{}.tool_link);
  const auto X_WL = CalcLinkPoses(robot, Isometry3::Identity(), q);
  const Isometry3 X_SW = X_WL[sensor].inverse();
  // The gripper side of the model: mass and first moment in S.
  double m_grip = 0;
  Vector3 moment_grip = Vector3::Zero();
  for (size_t i = 0; i < robot.links().size(); ++i) {
    if (!robot.IsInSubtree(static_cast<int>(i), sensor)) continue;
    const Link& l = robot.links()[i];
    m_grip += l.inertia.mass;
    moment_grip += l.inertia.mass * (X_SW * (X_WL[i] * l.inertia.p_LCm));
  }
  const Vector3 f = Linear(F_rest_S), tau = Angular(F_rest_S);
  const double m_total = f.norm() / g;
  const double m_payload = std::max(0.0, m_total - m_grip);
  SpatialInertia payload;
  payload.mass = m_payload;
  payload.I_Cm_L = Matrix3::Identity() * 1e-5;
  if (m_payload > 1e-3 && f.norm() > 1e-6) {
    const Vector3 r_total_perp = f.cross(tau) / f.squaredNorm();  // COM of everything below S, ⊥ f
    const Vector3 u = f.normalized();
    const Vector3 grip_com = moment_grip / m_grip;
    const Vector3 r_payload_perp = (m_total * r_total_perp - m_grip * (grip_com - u * u.dot(grip_com))) / m_payload;
    const Isometry3 X_SG = X_SW * X_WL[tool];
    const Vector3 p_S_mid = X_SG * (0.5 * X_GK_est.translation());
    const Vector3 p_S = r_payload_perp + u * u.dot(p_S_mid);
    payload.p_LCm = X_SG.inverse() * p_S;  // in G
  }
  return robot.WithAttachedBody(ArmFrames{}.tool_link, "payload_estimate", Isometry3::Identity(), payload, {}, {});
}


}  // namespace kpam2::experiment
