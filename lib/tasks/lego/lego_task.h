// The LEGO task's outcome (Table I row 3): where the brick ended up on the baseplate, from the true
// poses the simulation left — seated on the target studs, off by a stud, jammed part-way, or still
// on the stud tops. The trial loop is the insertion task's (tasks/insertion/insertion_task.h) with the keypoints
// brick_bottom (held) and stud_target (fixture); objects/lego.h has the geometry and the fit.
#pragma once

#include <string>

#include "common/notation.h"
#include "results/trial_record.h"
#include "tasks/insertion/insertion_task.h"

namespace kpam2::experiment {

// Tolerances of the classification, against the LEGO geometry (8 mm pitch, 1.7 mm studs).
constexpr double kLegoSeatedHeightM = 0.0003;           // bottom within this of the plate: down
constexpr double kLegoSeatedTiltRad = 1.5 * M_PI / 180;  // and level within this
constexpr double kLegoAlignedM = 0.001;                  // on the target: centre within this …
constexpr double kLegoAlignedYawRad = 2.0 * M_PI / 180;  // … and turned by less than this (mod 180°)
constexpr double kLegoOnStudsHeightM = 0.0012;           // bottom this high or higher: on the stud tops

struct BrickPlacement {
  bool success = false;
  Failure failure = Failure::kNone;  // kOffByStud, kJam (part-way down), kNotSeated (on the studs)
  std::string detail;
  double height_m = 0;   // brick_bottom above the plate (stud_target's z)
  double lateral_m = 0;  // brick_bottom from stud_target in the plate's plane
  double yaw_rad = 0;    // the brick's x against the target's x, folded into [0, 90°]
  double tilt_rad = 0;   // brick_bottom's z against −stud_target's z
};

// X_TK: the true brick_bottom K in the true stud_target frame T.
BrickPlacement ClassifyBrickPlacement(const Isometry3& X_TK, double pitch_m);

// The insertion trial's end scoring for a brick (PegHoleTrialSetup::score_end): where it ended on
// the studs decides; a failure of the loop keeps its reason, with the brick's state in the detail.
void ScoreBrickOnStuds(const Isometry3& X_HK, bool agent_done, PegHoleOutcome* out);

}  // namespace kpam2::experiment
