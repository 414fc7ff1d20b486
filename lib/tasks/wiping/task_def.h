// The whiteboard-wiping task (paper Table I row 1): an eraser from objects/erasers/ wipes a strip
// of a whiteboard lying on the table (the trial and its coverage scoring: wiping_task.h). Its
// scenario block "wiping" holds the board, the strip and the success criterion. Registered in
// tasks/registry.cc.
#pragma once

#include <memory>

#include "tasks/task.h"

namespace kpam2::experiment {

// The whiteboard-wiping task (task "wiping"): the board, its strip and the success criterion.
// Used only for that task; written back (resolved) only for it.
struct WipingSpec : TaskBlock {
  double strip_length_m = 0.250;       // along the board's frame (x)
  double strip_width_m = 0.020;        // across, from the frame's inner face (y)
  double cell_m = 0.002;               // coverage grid cell
  double coverage_threshold = 0.90;    // success: at least this fraction of the strip's cells pressed on
  double normal_force_N = 1.0;         // a step marks cells when the pad's normal force exceeds this
  double table_force_N = 0.5;          // a tool-side contact with the table above this: collision_with_table
  double board_margin_m = 0.120;       // the board beyond each end of the strip
  double board_depth_m = 0.250;        // the board across, from the frame
  double board_thickness_m = 0.015;
  double rim_height_m = 0.006;         // the board's raised frame along the strip
  double rim_width_m = 0.015;
  double press_force_N = 4.0;          // the agents' normal force (the open loop's preload depth from it)
  void WriteResolved(nlohmann::ordered_json* j) const override;
};

std::unique_ptr<const Task> MakeWipingTask();

}  // namespace kpam2::experiment
