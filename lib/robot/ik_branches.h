// Inverse kinematics over the arm's wrist branches. The local solve (SolveInverseKinematics) follows
// its seed: when the wanted hand pose lies beyond a wrist joint's limit on the seed's branch it
// stops at the limit, although the same pose is reachable with the wrist turned the other way.
#pragma once

#include <vector>

#include "robot/kinematics.h"

namespace kpam2 {

// The seed and its wrist's other branches, in this order, each only if it is within the position
// limits (an angle turned by π is taken less a whole turn where that fits): the chain's last joint
// turned by π, and the spherical wrist flipped (its first and last joints turned by π, the middle
// one negated: for the iiwa's joints 5–7 the same hand pose). For a chain of fewer than three
// joints, the seed alone.
std::vector<VectorX> WristBranchSeeds(const RobotModel& model, int link, const VectorX& q_seed);

// SolveInverseKinematics from each of WristBranchSeeds in turn; the first that converges (the
// seed's own branch first, so a pose reachable there is solved as before), else the seed's result.
IkResult SolveInverseKinematicsOverBranches(const RobotModel& model, const Isometry3& X_WB, int link,
                                            const Isometry3& X_LF, const Isometry3& X_WF_target,
                                            const VectorX& q_seed, int max_iterations);

}  // namespace kpam2
