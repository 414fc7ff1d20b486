// Physical facts about the whiteboard-wiping task: coverage comes from the pad's contacts in the
// Bullet world, and what the methods achieve is what the world did.
#include "tasks/wiping/wiping_task.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "agent/wiping_agent.h"
#include "run/runner.h"
#include "tasks/common/task_common.h"
#include "objects/eraser.h"
#include "sim/world.h"

namespace kpam2::experiment {
namespace {

std::string TestDir(const std::string& name) {
  return (std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()))).string();
}

struct Fixture {
  objects::ObjectInstance eraser, board;
  objects::WhiteboardParams board_params;
  RobotModel robot = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  explicit Fixture(const std::string& catalog = "eraser_block_100x40") {
    const std::string dir = TestDir("kpam2_wiping_test");
    objects::EraserParams p = objects::LoadCatalogEraser(std::string(KPAM2_SOURCE_DIR) + "/objects", catalog);
    eraser = objects::MakeEraser(p, dir);
    board = objects::MakeWhiteboard(board_params, dir);
  }
  // The board as in the paper scenario (strip along −y in W, frame on the far side); `board_error`
  // is the perceived board frame relative to the true one (in B).
  WipingTrialSetup Setup(const Isometry3& board_error = Isometry3::Identity()) const {
    WipingTrialSetup s;
    s.eraser = &eraser;
    s.board = &board;
    s.X_GO = eraser.X_OG_nominal.inverse();
    s.X_GK_est = s.X_GO * eraser.keypoints.at("pad_center");
    s.X_WB.linear() = Eigen::AngleAxisd(-M_PI / 2, Vector3::UnitZ()).toRotationMatrix();
    s.X_WB.translation() = Vector3(0.56, 0.125, board_params.thickness_m);
    s.X_WB_est = s.X_WB * board_error;
    s.criteria.strip_length_m = board_params.strip_length_m;
    s.criteria.strip_width_m = board_params.strip_width_m;
    return s;
  }
  WipingAgentParams AgentParams(bool closed) const {
    WipingAgentParams p;
    p.force_feedback = closed;
    p.strip_length_m = board_params.strip_length_m;
    p.pad_half_width_m = 0.5 * eraser.parameters.at("pad_width_m");
    return p;
  }
};

// The grid as text, the frame's side (y = 0) on top, every other column: for failure messages.
std::string GridText(const CoverageGrid& g) {
  std::string t = "\n";
  for (int iy = g.rows() - 1; iy >= 0; --iy) {
    for (int ix = 0; ix < g.columns(); ix += 2) t += g.marked(ix, iy) ? '#' : '.';
    t += '\n';
  }
  return t;
}

Isometry3 Lift(double dz) {
  Isometry3 E = Isometry3::Identity();
  E.translation() = Vector3(0, 0, dz);
  return E;
}

// ---- The coverage grid (pure geometry) ----

TEST(CoverageGrid, AFaceContactOverHalfTheStripCoversHalf) {
  CoverageGrid g(0.250, 0.020, 0.002);
  g.MarkHull({{0.0, -0.020}, {0.124, -0.020}, {0.124, 0.0}, {0.0, 0.0}});  // 62 of 125 columns, every row
  EXPECT_NEAR(g.Coverage(), 62.0 / 125, 1e-12);
  EXPECT_NEAR(g.LengthCoverage(), 62.0 / 125, 1e-12);
}

TEST(CoverageGrid, AnEdgeContactMarksALineAndAPointOneCell) {
  CoverageGrid g(0.250, 0.020, 0.002);
  g.MarkHull({{0.0, -0.011}, {0.250, -0.011}});  // a long edge along the strip, on a row of cell centres
  EXPECT_NEAR(g.Coverage(), 1.0 / 10, 1e-12);  // that row only: the next are a cell away
  EXPECT_DOUBLE_EQ(g.LengthCoverage(), 1.0);
  CoverageGrid p(0.250, 0.020, 0.002);
  p.MarkHull({{0.101, -0.001}});
  EXPECT_NEAR(p.Coverage(), 1.0 / 1250, 1e-12);
}

// ---- Coverage from the Bullet world: an eraser resting on the board by hand ----

struct RestingEraser {
  objects::ObjectInstance eraser, board;
  RobotModel robot = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  Isometry3 X_WB = Isometry3::Identity();
  WipingCriteria criteria;
  RestingEraser() {
    const std::string dir = TestDir("kpam2_wiping_resting");
    objects::EraserParams p;
    p.name = "eraser_125x40";
    p.length_m = 0.125;  // half the strip's length
    p.width_m = 0.040;   // wider than the strip
    p.pad_thickness_m = 0.008;
    p.body_height_m = 0.030;
    p.density_kg_m3 = 1200;
    eraser = objects::MakeEraser(p, dir);
    board = objects::MakeWhiteboard(objects::WhiteboardParams{}, dir);
    X_WB.translation() = Vector3(0.6, 0.0, objects::WhiteboardParams{}.thickness_m);
  }
  double weight_N() const { return eraser.inertia.mass * 9.81; }
  // Pad down on the board with its centre at (x, y) in B, `height_m` above the surface; the
  // world steps `settle` times, then `steps` times with every step's pad contact marking the grid.
  CoverageGrid Run(double x, double y, double height_m, const sim::WorldParams& params, int steps = 100,
                   int settle = 100) const {
    sim::World world(robot, Isometry3::Identity(), params);
    world.AddBody(TableBody());
    world.AddBody(FromInstance(board, X_WB));
    Isometry3 X_BO = Isometry3::Identity();
    X_BO.linear() = Eigen::AngleAxisd(M_PI, Vector3::UnitX()).toRotationMatrix();
    X_BO.translation() = Vector3(x, y, height_m);
    const int body = world.AddBody(FromInstance(eraser, X_WB * X_BO));
    CoverageGrid grid(criteria.strip_length_m, criteria.strip_width_m, criteria.cell_m);
    for (int i = 0; i < settle; ++i) world.Step();
    for (int i = 0; i < steps; ++i) {
      world.Step();
      const PadContact c = CalcPadContact(world, eraser.name, world.BodyPose(body),
                                          eraser.parameters.at("pad_thickness_m"), X_WB, criteria);
      AccumulateCoverage(c, criteria, &grid);
    }
    return grid;
  }
};

TEST(WipingCoverage, APadRestingOnHalfTheStripCoversAboutHalf) {
  RestingEraser r;
  ASSERT_GT(r.weight_N(), 2 * r.criteria.normal_force_N);
  // Pad x ∈ [0, 125] mm, y ∈ [−40.5, −0.5] mm: the first half of the strip, across all of it.
  const CoverageGrid g = r.Run(0.0625, -0.0205, 0.0001, sim::WorldParams{});
  EXPECT_NEAR(g.Coverage(), 0.5, 0.02);
  EXPECT_NEAR(g.LengthCoverage(), 0.5, 0.02);
  for (int iy = 0; iy < g.rows(); ++iy) {
    EXPECT_TRUE(g.marked(10, iy));                 // x = 21 mm: under the pad
    EXPECT_FALSE(g.marked(g.columns() - 10, iy));  // x = 229 mm: not
  }
}

TEST(WipingCoverage, APadHeldTwoMillimetresAboveCoversNothing) {
  RestingEraser r;
  sim::WorldParams weightless;
  weightless.gravity_W = Vector3::Zero();
  EXPECT_EQ(r.Run(0.0625, -0.0205, 0.002, weightless).Coverage(), 0.0);
  // The same placement touching the surface, weightless: no normal force, nothing marked either.
  EXPECT_EQ(r.Run(0.0625, -0.0205, 0.0, weightless).Coverage(), 0.0);
}

TEST(WipingCoverage, APadPressingBelowTheForceThresholdCoversNothing) {
  RestingEraser r;
  r.criteria.normal_force_N = 1.5 * r.weight_N();  // its weight alone is below the threshold
  EXPECT_EQ(r.Run(0.0625, -0.0205, 0.0001, sim::WorldParams{}).Coverage(), 0.0);
  r.criteria.normal_force_N = 0.5 * r.weight_N();
  EXPECT_GT(r.Run(0.0625, -0.0205, 0.0001, sim::WorldParams{}).Coverage(), 0.45);
}

TEST(WipingCoverage, APadOnTheFrameOrBesideTheStripCoversNothing) {
  RestingEraser r;
  // Beside the strip: y ∈ [−70, −30] mm.
  EXPECT_EQ(r.Run(0.0625, -0.050, 0.0001, sim::WorldParams{}).Coverage(), 0.0);
}

// ---- End to end ----

TEST(WipingTask, ClosedLoopWipesTheStripWithExactPerception) {
  Fixture f;
  WipingTrialSetup s = f.Setup();
  s.criteria.strip_length_m = f.board_params.strip_length_m;
  WipingAgent agent(f.AgentParams(true));
  const WipingOutcome out = RunWipingTrial(f.robot, s, agent);
  EXPECT_TRUE(out.success) << ToString(out.failure) << ": " << out.detail;
  EXPECT_GE(out.coverage, 0.9);
  EXPECT_LT(out.peak_force_N, s.force_limit_N);
}

TEST(WipingTask, OpenLoopWithTheBoardPerceivedThreeMillimetresHighLosesContactUnlessItPressesDeeperTheClosedLoopWipes) {
  Fixture f;
  const WipingTrialSetup s = f.Setup(Lift(0.003));  // the perceived surface 3 mm above the true one
  // The open loop holds the pad 1.3 mm below the perceived surface, 1.7 mm above the true one:
  // nothing touches until the pad, soft about its tangent axes (the closed loop's gains), tips
  // onto its trailing end while dragged (the arm's joint damping pulls it back); the trailing
  // edge wipes, the front end stays up, and the strip's end is never pressed on.
  WipingAgent open(f.AgentParams(false));
  const WipingOutcome o = RunWipingTrial(f.robot, s, open);
  EXPECT_FALSE(o.success);
  EXPECT_EQ(o.failure, Failure::kContactLost) << o.detail;
  EXPECT_LT(o.length_coverage, 0.9);
  ASSERT_TRUE(o.grid.has_value());
  SCOPED_TRACE(GridText(*o.grid));
  for (int iy = 0; iy < o.grid->rows(); ++iy) EXPECT_FALSE(o.grid->marked(o.grid->columns() - 3, iy));  // x = 245 mm
  WipingAgent closed(f.AgentParams(true));
  const WipingOutcome c = RunWipingTrial(f.robot, s, closed);
  EXPECT_TRUE(c.success) << ToString(c.failure) << ": " << c.detail;
  // Commanded 5 mm below the perceived surface (the baseline's own press depth), the open loop's
  // pad reaches 2 mm into the true one and stays on it along the strip.
  WipingAgentParams deep = f.AgentParams(false);
  deep.open_press_depth_m = 0.005;
  WipingAgent open_deep(deep);
  const WipingOutcome d = RunWipingTrial(f.robot, s, open_deep);
  EXPECT_TRUE(d.success) << ToString(d.failure) << ": " << d.detail;
}

TEST(WipingTask, OpenLoopWithTheFramePerceivedFourMillimetresOutMissesTheBandAlongIt) {
  Fixture f;
  Isometry3 E = Isometry3::Identity();
  E.translation() = Vector3(0, -0.004, 0);  // the perceived frame 4 mm in from the true one
  const WipingTrialSetup s = f.Setup(E);
  WipingAgent open(f.AgentParams(false));
  const WipingOutcome o = RunWipingTrial(f.robot, s, open);
  EXPECT_FALSE(o.success) << o.detail;
  ASSERT_TRUE(o.grid.has_value());
  SCOPED_TRACE(GridText(*o.grid));
  // The pad's side ran 4 mm from the frame: the cells within 3 mm of it (beyond the half-cell
  // growth of the contact patch) stay unwiped along the whole strip, those under the pad not.
  const int rows = o.grid->rows();
  for (int ix = 0; ix < o.grid->columns(); ++ix) EXPECT_FALSE(o.grid->marked(ix, rows - 1));  // y = −1 mm
  for (int iy = 0; iy < rows - 2; ++iy) EXPECT_TRUE(o.grid->marked(o.grid->columns() / 2, iy));  // y ≤ −5 mm
  WipingAgent closed(f.AgentParams(true));
  EXPECT_TRUE(RunWipingTrial(f.robot, s, closed).success);  // it registers against the frame
}

}  // namespace
}  // namespace kpam2::experiment
