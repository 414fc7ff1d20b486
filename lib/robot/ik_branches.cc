#include "robot/ik_branches.h"

#include <cmath>

namespace kpam2 {
namespace {

// q turned by whole turns into [lo, hi] if it can be; false if no turn fits.
bool IntoLimits(double lo, double hi, double* q) {
  for (const double turn : {0.0, -2 * M_PI, 2 * M_PI}) {
    if (*q + turn >= lo && *q + turn <= hi) {
      *q += turn;
      return true;
    }
  }
  return false;
}

}  // namespace

std::vector<VectorX> WristBranchSeeds(const RobotModel& model, int link, const VectorX& q_seed) {
  std::vector<VectorX> seeds{q_seed};
  const std::vector<int> chain = model.ChainPositions(link);
  if (chain.size() < 3) return seeds;
  const VectorX lo = model.PositionLower(), hi = model.PositionUpper();
  const int a = chain[chain.size() - 3], b = chain[chain.size() - 2], c = chain.back();
  const auto add = [&](double da, bool negate_b, double dc) {
    VectorX q = q_seed;
    q[a] += da;
    if (negate_b) q[b] = -q[b];
    q[c] += dc;
    if (!IntoLimits(lo[a], hi[a], &q[a]) || q[b] < lo[b] || q[b] > hi[b] || !IntoLimits(lo[c], hi[c], &q[c])) return;
    for (const VectorX& s : seeds) {
      if ((s - q).cwiseAbs().maxCoeff() < 1e-9) return;
    }
    seeds.push_back(q);
  };
  add(0, false, M_PI);
  add(M_PI, true, M_PI);
  return seeds;
}

IkResult SolveInverseKinematicsOverBranches(const RobotModel& model, const Isometry3& X_WB, int link,
                                            const Isometry3& X_LF, const Isometry3& X_WF_target,
                                            const VectorX& q_seed, int max_iterations) {
  IkResult first;
  for (const VectorX& seed : WristBranchSeeds(model, link, q_seed)) {
    IkResult r = SolveInverseKinematics(model, X_WB, link, X_LF, X_WF_target, seed, max_iterations);
    if (r.converged) return r;
    if (first.q.size() == 0) first = r;
  }
  return first;
}

}  // namespace kpam2
