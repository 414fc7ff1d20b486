// The insertion tasks (paper Table I rows 2 and 4): a peg into its printed hole ("peg_hole",
// objects/pegs/) and a USB drive into its port ("usb_port", objects/usb/): the same trial
// (insertion_task.h), scored by the peg's depth in the hole. Registered in tasks/registry.cc.
#pragma once

#include <memory>

#include "tasks/insertion/insertion_task.h"
#include "tasks/task.h"

namespace kpam2::experiment {

std::unique_ptr<const Task> MakePegHoleTask();
std::unique_ptr<const Task> MakeUsbPortTask();

// The fixture's body frame (its keypoint's frame) in W for a placement: turned by its yaw about
// W's z, its top at the fixture's `top_z_m` parameter (or the hole block's depth + base) above
// the table. Shared with the LEGO task, whose baseplate is placed the same way.
Isometry3 PlacedFixturePose(const Scenario& s, const InstanceObjects& inst, const std::string& fixture_keypoint,
                            const TrialDraws& d);

// The insertion trial's setup for a trial of `task` (its keypoints; the scenario's success depth
// and clearance); the caller adds a task's own scoring (PegHoleTrialSetup::score_end).
PegHoleTrialSetup InsertionTrialSetup(const Task& task, const TaskTrial& t);

}  // namespace kpam2::experiment
