#include "robot/kinematics.h"

#include <algorithm>

#include "common/error.h"

namespace kpam2 {
namespace {
Isometry3 JointMotion(const Link& link, double q) {
  Isometry3 X = Isometry3::Identity();
  if (link.joint_type == JointType::kRevolute)
    X.linear() = Eigen::AngleAxisd(q, link.axis_J).toRotationMatrix();
  else if (link.joint_type == JointType::kPrismatic)
    X.translation() = q * link.axis_J;
  return X;
}
}  // namespace

std::vector<Isometry3> CalcLinkPoses(const RobotModel& model, const Isometry3& X_WB, const VectorX& q) {
  KPAM2_DEMAND(q.size() == model.num_positions(), "q has the wrong size");
  const auto& links = model.links();
  std::vector<Isometry3> X_WL(links.size());
  X_WL[0] = X_WB;
  for (size_t i = 1; i < links.size(); ++i) {
    const Link& l = links[i];
    const double qi = l.q_index >= 0 ? q[l.q_index] : 0.0;
    X_WL[i] = X_WL[l.parent] * l.X_PJ * JointMotion(l, qi);
  }
  return X_WL;
}

Matrix6X CalcFrameJacobian(const RobotModel& model, const std::vector<Isometry3>& X_WL, int link,
                           const Vector3& p_LF, const Matrix3& R_WA) {
  const auto& links = model.links();
  Matrix6X J_WF_W = Matrix6X::Zero(6, model.num_positions());
  const Vector3 p_WF = X_WL[link] * p_LF;
  for (int l = link; l > 0; l = links[l].parent) {
    const Link& k = links[l];
    if (k.q_index < 0) continue;
    // The joint axis is fixed in the child link frame, whose origin lies on the axis.
    const Vector3 axis_W = X_WL[l].linear() * k.axis_J;
    if (k.joint_type == JointType::kRevolute) {
      J_WF_W.col(k.q_index) << axis_W, axis_W.cross(p_WF - X_WL[l].translation());
    } else {
      J_WF_W.col(k.q_index) << Vector3::Zero(), axis_W;
    }
  }
  const Matrix3 R_AW = R_WA.transpose();
  Matrix6X J_WF_A(6, model.num_positions());
  J_WF_A.topRows<3>() = R_AW * J_WF_W.topRows<3>();
  J_WF_A.bottomRows<3>() = R_AW * J_WF_W.bottomRows<3>();
  return J_WF_A;
}

MatrixX CalcMassMatrix(const RobotModel& model, const std::vector<Isometry3>& X_WL, double armature_scale) {
  const auto& links = model.links();
  const int n = model.num_positions();
  MatrixX M = MatrixX::Zero(n, n);
  for (size_t l = 1; l < links.size(); ++l) {
    const SpatialInertia& I = links[l].inertia;
    if (I.mass <= 0) continue;
    const Matrix6X J = CalcFrameJacobian(model, X_WL, static_cast<int>(l), I.p_LCm, Matrix3::Identity());
    const Matrix3 R_WL = X_WL[l].linear();
    const Matrix3 I_W = R_WL * I.I_Cm_L * R_WL.transpose();
    M.noalias() += I.mass * J.bottomRows<3>().transpose() * J.bottomRows<3>();
    M.noalias() += J.topRows<3>().transpose() * I_W * J.topRows<3>();
  }
  for (const Link& k : links)
    if (k.q_index >= 0) M(k.q_index, k.q_index) += armature_scale * k.armature;
  return M;
}

VectorX CalcGravityCompensation(const RobotModel& model, const std::vector<Isometry3>& X_WL, const Vector3& g_W) {
  // One backward pass: each joint carries the weight of its subtree, acting at the subtree's
  // centre of mass. O(links), no Jacobians.
  const auto& links = model.links();
  const size_t n = links.size();
  std::vector<double> mass(n, 0.0);
  std::vector<Vector3> first_moment(n, Vector3::Zero());  // Σ m p_WCm over the subtree
  for (size_t i = n; i-- > 0;) {
    const Link& l = links[i];
    mass[i] += l.inertia.mass;
    first_moment[i] += l.inertia.mass * (X_WL[i] * l.inertia.p_LCm);
    if (l.parent >= 0) {
      mass[l.parent] += mass[i];
      first_moment[l.parent] += first_moment[i];
    }
  }
  VectorX tau = VectorX::Zero(model.num_positions());
  for (size_t i = 1; i < n; ++i) {
    const Link& l = links[i];
    if (l.q_index < 0 || mass[i] <= 0) continue;
    const Vector3 axis_W = X_WL[i].linear() * l.axis_J;
    const Vector3 f_W = mass[i] * g_W;  // the subtree's weight
    if (l.joint_type == JointType::kRevolute) {
      const Vector3 p_com = first_moment[i] / mass[i];
      tau[l.q_index] = -axis_W.dot((p_com - X_WL[i].translation()).cross(f_W));
    } else {
      tau[l.q_index] = -axis_W.dot(f_W);
    }
  }
  return tau;
}

double CalcSubtreeMass(const RobotModel& model, int link) {
  double m = 0;
  for (size_t i = 0; i < model.links().size(); ++i)
    if (model.IsInSubtree(static_cast<int>(i), link)) m += model.links()[i].inertia.mass;
  return m;
}

}  // namespace kpam2

namespace kpam2 {

namespace {
bool err_norm_for_posture(double position_error_m, double rotation_error_rad) {
  return position_error_m > 1e-4 || std::abs(rotation_error_rad) > 1e-3;
}
}  // namespace

IkResult SolveInverseKinematics(const RobotModel& model, const Isometry3& X_WB, int link, const Isometry3& X_LF,
                                const Isometry3& X_WF_target, const VectorX& q_seed, int max_iterations) {
  IkResult r;
  r.q = q_seed;
  const std::vector<int> chain = model.ChainPositions(link);
  const VectorX lo = model.PositionLower(), hi = model.PositionUpper();
  for (int it = 0; it < max_iterations; ++it) {
    const auto X_WL = CalcLinkPoses(model, X_WB, r.q);
    const Isometry3 X_WF = X_WL[link] * X_LF;
    const Eigen::AngleAxisd aa(X_WF_target.linear() * X_WF.linear().transpose());
    const Vector3 w = aa.angle() * aa.axis();
    const Vector3 v = X_WF_target.translation() - X_WF.translation();
    r.position_error_m = v.norm();
    r.rotation_error_rad = std::abs(aa.angle());
    if (r.position_error_m < 1e-6 && r.rotation_error_rad < 1e-5) {
      r.converged = true;
      return r;
    }
    const Matrix6X J = CalcFrameJacobian(model, X_WL, link, X_LF.translation(), Matrix3::Identity());
    Matrix6X Jc(6, chain.size());
    for (size_t k = 0; k < chain.size(); ++k) Jc.col(k) = J.col(chain[k]);
    const Vector6 err = Spatial(w, v);
    const double lambda = 1e-3 + 0.05 * err.norm();
    const MatrixX Jpinv = Jc.transpose() * (Jc * Jc.transpose() + lambda * lambda * Matrix6::Identity()).inverse();
    // Secondary task in the null space: stay near the seed posture (elbow and wrist as seeded).
    VectorX posture(chain.size());
    // The damped null-space projector is not exact: drop the posture term once near the target.
    const double posture_gain = err_norm_for_posture(v.norm(), aa.angle()) ? 0.2 : 0.0;
    for (size_t k = 0; k < chain.size(); ++k) posture[k] = posture_gain * (q_seed[chain[k]] - r.q[chain[k]]);
    const MatrixX N = MatrixX::Identity(chain.size(), chain.size()) - Jpinv * Jc;
    const VectorX dq = Jpinv * err + N * posture;
    for (size_t k = 0; k < chain.size(); ++k) {
      const int i = chain[k];
      r.q[i] = std::clamp(r.q[i] + std::clamp(dq[k], -0.3, 0.3), lo[i], hi[i]);
    }
  }
  return r;
}

}  // namespace kpam2
