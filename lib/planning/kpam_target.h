// The kPAM target (paper Sec. III-A, ref. [11]): where to move a held object so that its keypoints
// meet the task's geometric requirements, as a small optimisation over the object's rigid
// transform T (applied in W: a keypoint at X_WK goes to T · X_WK). Requirements are constraints
// with tolerances — a keypoint within a distance of a target point, a keypoint axis within an
// angle of a target direction — and costs; T is found by Levenberg–Marquardt on the constraint
// violations (heavily weighted) plus the costs, and reported infeasible when a constraint is still
// violated at the optimum. Eigen only.
#pragma once

#include <string>
#include <vector>

#include "common/notation.h"

namespace kpam2::planning {

struct KeypointPointTerm {
  int keypoint = 0;               // index into the problem's keypoints
  Vector3 target_W = Vector3::Zero();
  double tolerance_m = 0;         // constraint: |p − target| ≤ tolerance
  bool is_cost = false;           // a cost (weight · |p − target|²) instead of a constraint
  double weight = 1;
};

struct KeypointAxisTerm {
  int keypoint = 0;
  Vector3 axis_K = Vector3::UnitZ();   // the keypoint's own axis (in K)
  Vector3 target_W = Vector3::UnitZ(); // the direction it should point (unit, in W)
  double tolerance_rad = 0;            // constraint: angle ≤ tolerance
  bool is_cost = false;
  double weight = 1;
};

struct KpamTargetProblem {
  std::vector<Isometry3> X_WK;               // the held object's keypoints now
  std::vector<KeypointPointTerm> points;
  std::vector<KeypointAxisTerm> axes;
  double rotation_regulariser = 1e-6;        // cost on |T's rotation|² (prefers the smallest turn)
};

struct KpamTargetResult {
  bool feasible = false;
  Isometry3 T = Isometry3::Identity();
  double max_violation = 0;     // largest constraint violation at T (m for points, rad for axes)
  int iterations = 0;
  std::string detail;           // which constraint is violated, when infeasible
};

KpamTargetResult SolveKpamTarget(const KpamTargetProblem& problem);

}  // namespace kpam2::planning
