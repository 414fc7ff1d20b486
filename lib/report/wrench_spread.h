// The paper's Fig. 6 claim as a number. The raw wrist reading of a contact varies with the object's
// geometry and the grasp; re-expressed at the oriented keypoint it should be alike across
// instances and grasps. Over the trials of one task and method (their TrialRecord::contact_profile:
// the change since first contact, sampled every kContactProfilePeriod_s), at each sample time τ:
//   spread σ(τ) = sqrt(Σ_i var over trials of component i)   (force in N, torque in N·m),
//   scale  M(τ) = RMS over trials of |the wrist reading's change|   (of the same quantity),
// and the figure of merit of a reading is the median over τ of σ(τ) / M(τ) — the across-trial
// spread as a fraction of the size of the raw contact wrench. Both readings are divided by the
// same M, so the figures compare their absolute spreads in one unit: the claim holds for a
// quantity where the keypoint's figure is the smaller. Only sample times with at least
// kMinSpreadTrials profiles count.
#pragma once

#include <string>
#include <vector>

#include "results/trial_record.h"

namespace kpam2::experiment {

constexpr int kMinSpreadTrials = 3;
constexpr double kSpreadTolerance = 0.05;  // figures within 5 % of each other read "alike"

struct WrenchSpread {
  std::string task, method;
  int trials = 0;   // trials of the cell with a contact profile
  int samples = 0;  // sample times with at least kMinSpreadTrials profiles (0: no figure)
  // Figures of merit (dimensionless, see above) and the median absolute spreads σ.
  double wrist_force = 0, keypoint_force = 0, wrist_torque = 0, keypoint_torque = 0;
  double wrist_force_N = 0, keypoint_force_N = 0, wrist_torque_Nm = 0, keypoint_torque_Nm = 0;
};

// One entry per task and method that has records, in the tables' order.
std::vector<WrenchSpread> CalcWrenchSpreads(const std::vector<TrialRecord>& records);

// The Markdown section of table.md ("" when no trial has a contact profile) and the CSV
// (task, method, trials, samples, the four figures, the four spreads).
std::string FormatWrenchSpreadMarkdown(const std::vector<TrialRecord>& records);
std::string FormatWrenchSpreadCsv(const std::vector<TrialRecord>& records);

}  // namespace kpam2::experiment
