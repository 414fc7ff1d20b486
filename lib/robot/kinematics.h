// Forward kinematics, frame Jacobians and gravity torques of a RobotModel, as free functions
// (const Model&, inputs) → outputs. The robot base B sits at X_WB in the world.
#pragma once

#include <vector>

#include "common/notation.h"
#include "robot/robot_model.h"

namespace kpam2 {

// Poses X_WL of every link for positions q (size model.num_positions()), indexed like links().
std::vector<Isometry3> CalcLinkPoses(const RobotModel& model, const Isometry3& X_WB, const VectorX& q);

// Jacobian J_WF_A (6 × num_positions, rows [ω; v]) of a frame F rigidly attached to `link` at the
// point p_LF (in the link frame): V_WF_A = J_WF_A q̇, the spatial velocity of F measured in W,
// expressed in the frame A whose orientation in W is R_WA. Columns of joints not on the path
// root → link are zero. `X_WL` are the poses from CalcLinkPoses for the same q.
Matrix6X CalcFrameJacobian(const RobotModel& model, const std::vector<Isometry3>& X_WL, int link,
                           const Vector3& p_LF, const Matrix3& R_WA);

// Generalized gravity forces g(q) (size num_positions): the joint torques/forces that hold the
// robot (with any attached bodies) static against gravity g_W (m/s², e.g. (0, 0, -9.81)).
// τ = g(q) is the gravity compensation term of the paper's eq. (2).
VectorX CalcGravityCompensation(const RobotModel& model, const std::vector<Isometry3>& X_WL,
                                const Vector3& g_W);

// The joint-space mass matrix M(q) (num_positions square, symmetric positive definite): the
// links' inertia, Σ J_vᵀ m J_v + J_ωᵀ I J_ω at each link's centre of mass, plus each joint's
// reflected rotor inertia (Link::armature) times `armature_scale` on its diagonal entry, as the
// simulated arm has it (sim::WorldParams::reflected_inertia_scale). No velocity terms.
MatrixX CalcMassMatrix(const RobotModel& model, const std::vector<Isometry3>& X_WL, double armature_scale);

// Total mass (kg) of `link` and everything below it.
double CalcSubtreeMass(const RobotModel& model, int link);

}  // namespace kpam2

namespace kpam2 {

struct IkResult {
  VectorX q;
  bool converged = false;
  double position_error_m = 0;
  double rotation_error_rad = 0;
};

// Positions q that put frame F (rigid with `link` at X_LF) at X_WF_target, by damped
// least-squares iterations from q_seed over the joints on the path root → link, within position
// limits, preferring (in the null space) the seed's posture. Converged when within 1e-6 m and
// 1e-5 rad.
IkResult SolveInverseKinematics(const RobotModel& model, const Isometry3& X_WB, int link, const Isometry3& X_LF,
                                const Isometry3& X_WF_target, const VectorX& q_seed, int max_iterations = 200);

}  // namespace kpam2
