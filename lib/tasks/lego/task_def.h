// The LEGO task (paper Table I row 3): a brick from objects/lego/ pressed onto a baseplate's
// studs, on the insertion trial (tasks/insertion/insertion_task.h) with the keypoints
// brick_bottom (held) and stud_target (fixture), scored by where the brick sits (lego_task.h).
// Its scenario block "lego" holds the fit. Registered in tasks/registry.cc.
#pragma once

#include <memory>

#include "objects/lego.h"
#include "tasks/task.h"

namespace kpam2::experiment {

// The scenario's "lego" block (always written back resolved for this task).
struct LegoBlock : TaskBlock {
  objects::LegoFitParams fit;  // the fit of the bricks on the studs
  void WriteResolved(nlohmann::ordered_json* j) const override;
};

std::unique_ptr<const Task> MakeLegoBlockTask();

}  // namespace kpam2::experiment
