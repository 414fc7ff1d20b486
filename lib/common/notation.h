// kpam2 frame glossary and the Eigen types every part of the code speaks.
//
// Monogram notation (as in Drake):
//   X_AB     pose of frame B measured in frame A (Eigen::Isometry3d), so p_A = X_AB * p_B
//   R_AB     rotation of frame B in A;   p_AB  position of B's origin measured from A, expressed in A
//   V_AB_C   spatial velocity of B measured in A, expressed in C, stacked [ω; v] (rad/s, m/s)
//   F_B_C    spatial force (wrench) applied at B's origin, expressed in C, stacked [τ; f] (N·m, N)
//   J_AB_C   6×n Jacobian mapping q̇ to V_AB_C, rows [ω; v]
//
// Frames:
//   W  world (z up, on the table top plane's floor)    B  robot base
//   E  end effector / flange of link 7                  S  force/torque sensor
//   G  gripper tool frame (between the finger pads)     O  object (grasped or fixture)
//   K  oriented keypoint (z along the task axis)        N  nominal frame (paper Sec. II-D)
//   C  camera (x right, y down, z forward: OpenCV)      L  a robot link
//
// Units: SI everywhere (m, kg, s, N, rad). Scenario files may carry _mm / _deg keys; they are
// converted once when the scenario is parsed.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

namespace kpam2 {

using Vector3 = Eigen::Vector3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using VectorX = Eigen::VectorXd;
using Matrix3 = Eigen::Matrix3d;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using MatrixX = Eigen::MatrixXd;
using Isometry3 = Eigen::Isometry3d;
using Quaternion = Eigen::Quaterniond;

// Spatial vectors are stacked angular-first: [ω; v] for velocities, [τ; f] for wrenches.
inline Vector3 Angular(const Vector6& s) { return s.head<3>(); }
inline Vector3 Linear(const Vector6& s) { return s.tail<3>(); }
inline Vector6 Spatial(const Vector3& angular, const Vector3& linear) {
  Vector6 s;
  s << angular, linear;
  return s;
}

// An oriented keypoint (paper Sec. II-A): a point with a rigid frame attached. `X_WK` locates it.
struct OrientedKeypoint {
  std::string name;
  Isometry3 X_WK = Isometry3::Identity();  // pose of keypoint K in W
};

}  // namespace kpam2
