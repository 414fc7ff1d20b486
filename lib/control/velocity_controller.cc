#include "control/velocity_controller.h"

#include <algorithm>
#include <stdexcept>

#include <Eigen/SVD>

#include "robot/kinematics.h"

namespace kpam2 {

VectorX SolveBoundedDls(const Matrix6X& J, const Vector6& V, double lambda, const VectorX& lo, const VectorX& hi) {
  const int n = static_cast<int>(J.cols());
  VectorX qd = VectorX::Zero(n);
  std::vector<bool> fixed(n, false);
  for (int iter = 0; iter <= n; ++iter) {
    std::vector<int> free_cols;
    for (int i = 0; i < n; ++i)
      if (!fixed[i]) free_cols.push_back(i);
    if (free_cols.empty()) break;
    Vector6 residual = V;
    for (int i = 0; i < n; ++i)
      if (fixed[i]) residual -= J.col(i) * qd[i];
    Matrix6X Jf(6, free_cols.size());
    for (size_t k = 0; k < free_cols.size(); ++k) Jf.col(k) = J.col(free_cols[k]);
    // Damping only where it is needed: λ² fades in as the smallest singular value drops below
    // kSingularRegion, so away from singularities eq. (1) is solved exactly.
    constexpr double kSingularRegion = 0.08;
    const Eigen::JacobiSVD<MatrixX> svd(Jf);
    const double sigma_min = svd.singularValues().minCoeff();
    const double ratio = std::min(1.0, sigma_min / kSingularRegion);
    const double lambda2 = free_cols.size() < 6 ? lambda * lambda : lambda * lambda * (1.0 - ratio * ratio);
    const Matrix6 A = Jf * Jf.transpose() + std::max(lambda2, 1e-12) * Matrix6::Identity();
    const VectorX x = Jf.transpose() * A.ldlt().solve(residual);
    // Saturate the worst offender and re-solve; stop when everything is inside.
    int worst = -1;
    double worst_ratio = 1.0;
    for (size_t k = 0; k < free_cols.size(); ++k) {
      const int i = free_cols[k];
      qd[i] = x[k];
      double ratio = 1.0;
      if (x[k] > hi[i]) ratio = x[k] / std::max(hi[i], 1e-12);
      if (x[k] < lo[i]) ratio = x[k] / std::min(lo[i], -1e-12);
      if (x[k] > hi[i] && hi[i] <= 0) ratio = 1e12;
      if (x[k] < lo[i] && lo[i] >= 0) ratio = 1e12;
      if (ratio > worst_ratio) {
        worst_ratio = ratio;
        worst = i;
      }
    }
    if (worst < 0) break;
    qd[worst] = std::clamp(qd[worst], lo[worst], hi[worst]);
    fixed[worst] = true;
  }
  for (int i = 0; i < n; ++i) qd[i] = std::clamp(qd[i], lo[i], hi[i]);
  return qd;
}

JointCommand VelocityController::Calc(const RobotModel& model, const RobotState& state, const AttachedFrame& K,
                                      const KeypointCommand& command, double dt_s) const {
  if (command.type != KeypointCommand::Type::kTwist)
    throw std::invalid_argument("VelocityController accepts keypoint twists only");
  const std::vector<int> joints = model.ChainPositions(K.link);
  const Matrix6X J_full = CalcFrameJacobian(model, state.X_WL, K.link, K.X_LK.translation(), Matrix3::Identity());
  const int n = static_cast<int>(joints.size());
  Matrix6X J(6, n);
  VectorX lo(n), hi(n);
  const VectorX qlo = model.PositionLower(), qhi = model.PositionUpper(), vmax = model.VelocityLimit();
  const double horizon = std::max(params_.limit_horizon_s, dt_s);
  for (int k = 0; k < n; ++k) {
    const int i = joints[k];
    J.col(k) = J_full.col(i);
    lo[k] = std::max(-vmax[i], (qlo[i] + params_.position_margin_rad - state.q[i]) / horizon);
    hi[k] = std::min(vmax[i], (qhi[i] - params_.position_margin_rad - state.q[i]) / horizon);
    if (lo[k] > hi[k]) lo[k] = hi[k] = 0.5 * (lo[k] + hi[k]);
  }
  JointCommand out;
  out.mode = JointMode::kVelocity;
  out.joints = joints;
  out.values = SolveBoundedDls(J, command.V_WK_W, params_.damping, lo, hi);
  return out;
}

}  // namespace kpam2
