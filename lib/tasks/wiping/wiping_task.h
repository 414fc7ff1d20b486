// The whiteboard-wiping task's trial lifecycle (issue 7; paper Table I row 1): the eraser attached
// to the gripper, the whiteboard lying on the table, the method an Agent acting on the perceived
// keypoints (pad_center in G, board_edge in W) and the wrist wrench at pad_center.
//
// Scoring from the physics: every step, the pad's contact points on the board's writing surface
// and their normal forces come from Bullet; when their total exceeds the normal-force threshold,
// the strip's cells inside the convex hull of those points (grown by half a cell) are marked.
// Coverage = marked cells / strip cells. Failures: the eraser or the gripper pressing on the table
// (collision_with_table), the 10 ms mean contact force above the limit (force_limit), and, for a
// coverage below the threshold, not_aligned_with_edge when the whole length was pressed on but a
// band across it was missed, or when the pad pressed on the board mostly off the strip (on the
// frame's top, beside the strip); else contact_lost (the pad was off the board for part of the way).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "agent/agent.h"
#include "control/torque_controller.h"
#include "tasks/common/trial_setup.h"
#include "objects/object_instance.h"
#include "sensing/ft_sensor.h"
#include "sim/world.h"

namespace kpam2::experiment {

// The strip as a grid of square cells in the board frame B (x along the strip from 0, y from
// −width to 0).
class CoverageGrid {
 public:
  CoverageGrid(double length_m, double width_m, double cell_m);
  // Marks the cells whose centres lie within half a cell of the convex hull of `points_B` (xy in
  // B, m): a patch of a face contact, or the segment of an edge contact, or one point.
  void MarkHull(const std::vector<Eigen::Vector2d>& points_B);
  double Coverage() const;          // marked / all cells
  double LengthCoverage() const;    // columns (along x) with at least one marked cell / all columns
  int columns() const { return nx_; }
  int rows() const { return ny_; }
  bool marked(int ix, int iy) const { return cells_[iy * nx_ + ix] != 0; }
  Eigen::Vector2d CellCentre(int ix, int iy) const;

 private:
  int nx_, ny_;
  double cell_m_, length_m_, width_m_;
  std::vector<char> cells_;
};

// Thresholds of the task's success criterion and failure notes (from the scenario).
struct WipingCriteria {
  double strip_length_m = 0.25;
  double strip_width_m = 0.02;
  double cell_m = 0.002;
  double coverage_threshold = 0.9;  // success: coverage at least this
  double normal_force_N = 1.0;      // a step marks cells when the pad's total normal force exceeds this
  double table_force_N = 0.5;       // a contact of the eraser or the gripper with the table above this
  double surface_tolerance_m = 0.001;  // a contact point within this of the writing surface is on it
};

// The pad–board contact of one step, from the world's contacts: points on the writing surface in
// B (xy) that lie in the eraser's pad layer, and their total normal force; plus the largest normal
// force of any tool-side contact with the table.
struct PadContact {
  std::vector<Eigen::Vector2d> points_B;
  double normal_force_N = 0;   // of those points
  bool in_strip = false;       // one of them inside the strip
  double support_force_N = 0;  // every eraser–board contact with a normal along B's z (surface, frame top)
  double table_force_N = 0;
};
PadContact CalcPadContact(const sim::World& world, const std::string& eraser_link, const Isometry3& X_WO_eraser,
                          double pad_thickness_m, const Isometry3& X_WB, const WipingCriteria& criteria);
// Marks the grid for one step's contact when its force exceeds the threshold.
void AccumulateCoverage(const PadContact& contact, const WipingCriteria& criteria, CoverageGrid* grid);

struct WipingTrialSetup : TrialCommon {
  WipingTrialSetup() {
    time_limit_s = 15.0;
    force_limit_N = 40.0;
  }
  const objects::ObjectInstance* eraser = nullptr;
  const objects::ObjectInstance* board = nullptr;
  Isometry3 X_WB = Isometry3::Identity();      // true board frame (= board_edge) in W
  Isometry3 X_WB_est = Isometry3::Identity();  // perceived board_edge in W
  WipingCriteria criteria;
};

struct WipingOutcome : TrialOutcome {
  double coverage = 0;
  double length_coverage = 0;
  std::optional<CoverageGrid> grid;  // the strip's marked cells at the end
};

// Builds the scene (table, whiteboard at X_WB, eraser attached at X_GO); exposed for tests.
struct WipingScene {
  int board_body = -1;
  int eraser_body = -1;
};
WipingScene BuildWipingScene(sim::World& world, const WipingTrialSetup& setup);

// Runs one trial of `agent` (keyframes as RunPegHoleTrial's: "first", "contact", "last", "frame").
// The closed-loop start: the pad down over the middle of the perceived strip's start (X_WB_est the
// perceived board_edge), approach_height_m above the board.
Isometry3 WipingStartPose(const Isometry3& X_WB_est, double strip_width_m, double approach_height_m);

WipingOutcome RunWipingTrial(const RobotModel& robot, const WipingTrialSetup& setup, Agent& agent,
                             const FrameHook& hook = {});

}  // namespace kpam2::experiment
