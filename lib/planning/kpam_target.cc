#include "planning/kpam_target.h"

#include <cmath>
#include <cstdio>

#include <Eigen/Dense>

namespace kpam2::planning {
namespace {

constexpr double kConstraintWeight = 1e4;  // violations, relative to the costs
constexpr double kFeasibilityTol = 1e-7;

Matrix3 Exp(const Vector3& w) {
  const double a = w.norm();
  return a < 1e-15 ? Matrix3::Identity() : Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

double Angle(const Vector3& a, const Vector3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// The residual vector at (R, t) and the largest constraint violation.
Eigen::VectorXd Residuals(const KpamTargetProblem& p, const Matrix3& R, const Vector3& t, double* max_violation,
                          std::string* worst) {
  std::vector<double> r;
  double worst_v = 0;
  for (size_t i = 0; i < p.points.size(); ++i) {
    const KeypointPointTerm& term = p.points[i];
    const Vector3 q = R * p.X_WK.at(term.keypoint).translation() + t;
    const Vector3 e = q - term.target_W;
    if (term.is_cost) {
      for (int k = 0; k < 3; ++k) r.push_back(std::sqrt(term.weight) * e[k]);
    } else {
      const double v = std::max(0.0, e.norm() - term.tolerance_m);
      // The excess along e (a smooth-enough hinge for LM).
      const Vector3 ex = e.norm() > 0 ? Vector3(e * (v / e.norm())) : Vector3::Zero();
      for (int k = 0; k < 3; ++k) r.push_back(std::sqrt(kConstraintWeight * term.weight) * ex[k]);
      if (v > worst_v) {
        worst_v = v;
        if (worst) *worst = "point term " + std::to_string(i);
      }
    }
  }
  for (size_t i = 0; i < p.axes.size(); ++i) {
    const KeypointAxisTerm& term = p.axes[i];
    const Vector3 a = R * p.X_WK.at(term.keypoint).linear() * term.axis_K.normalized();
    const double angle = Angle(a, term.target_W.normalized());
    const double v = term.is_cost ? angle : std::max(0.0, angle - term.tolerance_rad);
    r.push_back(std::sqrt((term.is_cost ? 1.0 : kConstraintWeight) * term.weight) * v);
    if (!term.is_cost && v > worst_v) {
      worst_v = v;
      if (worst) *worst = "axis term " + std::to_string(i);
    }
  }
  const Eigen::AngleAxisd aa(R);
  const Vector3 w = aa.angle() * aa.axis();
  for (int k = 0; k < 3; ++k) r.push_back(std::sqrt(p.rotation_regulariser) * w[k]);
  if (max_violation) *max_violation = worst_v;
  return Eigen::Map<Eigen::VectorXd>(r.data(), static_cast<Eigen::Index>(r.size()));
}

}  // namespace

KpamTargetResult SolveKpamTarget(const KpamTargetProblem& p) {
  KpamTargetResult out;
  Matrix3 R = Matrix3::Identity();
  Vector3 t = Vector3::Zero();
  // Start from the translation that puts the first point target's keypoint on its target.
  for (const auto& term : p.points) {
    if (!term.is_cost) {
      t = term.target_W - p.X_WK.at(term.keypoint).translation();
      break;
    }
  }
  double lambda = 1e-3;
  Eigen::VectorXd r = Residuals(p, R, t, nullptr, nullptr);
  double cost = r.squaredNorm();
  constexpr double h = 1e-7;
  bool converged = false;
  for (out.iterations = 0; out.iterations < 200 && !converged; ++out.iterations) {
    // Jacobian by central differences in (δω, δt), δω applied on the left.
    Eigen::MatrixXd J(r.size(), 6);
    for (int k = 0; k < 6; ++k) {
      Vector6 d = Vector6::Zero();
      d[k] = h;
      const Eigen::VectorXd rp = Residuals(p, Exp(d.head<3>()) * R, t + d.tail<3>(), nullptr, nullptr);
      const Eigen::VectorXd rm = Residuals(p, Exp(-d.head<3>()) * R, t - d.tail<3>(), nullptr, nullptr);
      J.col(k) = (rp - rm) / (2 * h);
    }
    const Eigen::MatrixXd A = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 20 && !improved; ++tries) {
      Eigen::MatrixXd Ad = A;
      Ad.diagonal() += lambda * (A.diagonal().array() + 1e-12).matrix();
      const Vector6 step = -Ad.ldlt().solve(g);
      const Matrix3 R2 = Exp(step.head<3>()) * R;
      const Vector3 t2 = t + step.tail<3>();
      const Eigen::VectorXd r2 = Residuals(p, R2, t2, nullptr, nullptr);
      const double c2 = r2.squaredNorm();
      if (c2 < cost) {
        const double gain = cost - c2;
        R = R2;
        t = t2;
        r = r2;
        cost = c2;
        lambda = std::max(1e-9, lambda / 3);
        improved = true;
        converged = gain < 1e-24 || step.norm() < 1e-13;
      } else {
        lambda *= 4;
      }
    }
    if (!improved) break;  // no step lowers the cost: at the optimum
  }
  out.T.linear() = R;
  out.T.translation() = t;
  std::string worst;
  Residuals(p, R, t, &out.max_violation, &worst);
  out.feasible = out.max_violation <= kFeasibilityTol;
  if (!out.feasible) {
    char text[120];
    std::snprintf(text, sizeof text, "%s violated by %.3g", worst.c_str(), out.max_violation);
    out.detail = text;
  }
  return out;
}

}  // namespace kpam2::planning
