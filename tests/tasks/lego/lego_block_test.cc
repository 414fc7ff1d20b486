// Physical facts about the LEGO task: where a brick ends up on the baseplate's studs decides the
// outcome (seated, off by a stud, on the stud tops), and what each method does about an error.
#include <unistd.h>

#include <filesystem>

#include <gtest/gtest.h>

#include "agent/lego_agent.h"
#include "agent/open_loop_agent.h"
#include "tasks/lego/lego_task.h"
#include "tasks/insertion/insertion_task.h"
#include "objects/lego.h"
#include "robot/robot_model.h"
#include "sim/world.h"

namespace kpam2::experiment {
namespace {

std::string TestDir(const std::string& name) {
  return (std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()))).string();
}

Isometry3 At(double x, double y, double z, double yaw = 0) {
  Isometry3 X = Isometry3::Identity();
  X.linear() = Eigen::AngleAxisd(yaw, Vector3::UnitZ()).toRotationMatrix();
  X.translation() = Vector3(x, y, z);
  return X;
}

// brick_bottom on stud_target: K's z down, x along T's x.
Isometry3 OnTarget(double x, double y, double z, double yaw = 0) {
  Isometry3 X = At(x, y, z, yaw);
  X.linear() = X.linear() * Eigen::AngleAxisd(M_PI, Vector3::UnitX()).toRotationMatrix();
  return X;
}

TEST(BrickPlacement, SeatedOnTheTargetOffByAStudOnTheStudsOrPartWay) {
  const double P = objects::kLegoPitchM;
  EXPECT_TRUE(ClassifyBrickPlacement(OnTarget(0.0002, -0.0001, 0.0001), P).success);
  EXPECT_TRUE(ClassifyBrickPlacement(OnTarget(0, 0, 0, M_PI), P).success);  // a half turn is the same brick
  EXPECT_EQ(ClassifyBrickPlacement(OnTarget(P, 0, 0), P).failure, Failure::kOffByStud);
  EXPECT_EQ(ClassifyBrickPlacement(OnTarget(-P, P, 0.0001), P).failure, Failure::kOffByStud);
  EXPECT_EQ(ClassifyBrickPlacement(OnTarget(0.004, 0, 0.0017), P).failure, Failure::kNotSeated);
  EXPECT_EQ(ClassifyBrickPlacement(OnTarget(0.0003, 0, 0.0008), P).failure, Failure::kJam);
  EXPECT_EQ(ClassifyBrickPlacement(OnTarget(0, 0, 0, 0.1), P).failure, Failure::kJam);  // turned 5.7°, flat: not on the grid
}

sim::BodySpec Body(const objects::ObjectInstance& o, const Isometry3& X_WO) {
  sim::BodySpec b;
  b.name = o.name;
  b.collision = o.collision;
  b.inertia = o.inertia;
  b.X_WO = X_WO;
  b.friction = 0.3;
  return b;
}

struct Bricks {
  RobotModel robot = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  objects::ObjectInstance brick, plate;
  explicit Bricks(int x = 4, int y = 2) {
    objects::BrickParams p;
    p.name = "brick_" + std::to_string(x) + "x" + std::to_string(y);
    p.studs_x = x;
    p.studs_y = y;
    const std::string dir = TestDir("kpam2_lego_test");
    brick = objects::MakeBrick(p, objects::LegoFitParams{}, dir);
    plate = objects::MakeBaseplateFor(brick, objects::LegoFitParams{}, dir);
  }
  // Lets the brick fall from 0.5 mm above the stud tops, offset by (dx, dy) from the target, and
  // returns where it came to rest (brick_bottom in the stud_target frame).
  BrickPlacement Drop(double dx, double dy, double yaw = 0) const {
    sim::World world(robot, Isometry3::Identity(), sim::WorldParams{});
    const Isometry3 X_WT = At(0.6, -0.3, objects::kLegoPlateThicknessM, 0.4);
    world.AddBody(Body(plate, X_WT));
    const int b = world.AddBody(Body(brick, X_WT * OnTarget(dx, dy, objects::kLegoStudHeightM + 0.0005, yaw)));
    for (int i = 0; i < 800; ++i) world.Step();
    return ClassifyBrickPlacement(X_WT.inverse() * world.BodyPose(b), objects::kLegoPitchM);
  }
};

TEST(LegoPhysics, ABrickDroppedOnItsStudsSeatsItself) {
  const Bricks f;
  const BrickPlacement b = f.Drop(0, 0);
  EXPECT_TRUE(b.success) << b.detail;
  EXPECT_NEAR(b.height_m, 0.0, 0.0001);  // the skirt on the plate
}

TEST(LegoPhysics, WithinTheLeadInItSlidesHomeUnderItsOwnWeight) {
  const Bricks f;
  const BrickPlacement b = f.Drop(0.0003, -0.0002);
  EXPECT_TRUE(b.success) << b.detail;
  EXPECT_LT(b.lateral_m, 0.0001);  // centred by the studs to within the clearance
}

TEST(LegoPhysics, OneStudOffItSeatsOnTheNeighbouringStuds) {
  const Bricks f;
  const BrickPlacement b = f.Drop(objects::kLegoPitchM, 0);
  EXPECT_EQ(b.failure, Failure::kOffByStud) << b.detail;
  EXPECT_NEAR(b.height_m, 0.0, 0.0001);
}

TEST(LegoPhysics, HalfAPitchOffItRestsOnTheStudTops) {
  const Bricks f;
  const BrickPlacement b = f.Drop(0.004, 0.004);
  EXPECT_EQ(b.failure, Failure::kNotSeated) << b.detail;
  EXPECT_NEAR(b.height_m, objects::kLegoStudHeightM, 0.0002);
}

// A trial with the baseplate perceived `error` off; the brick's keypoint is perceived exactly.
PegHoleTrialSetup Trial(const Bricks& f, const Isometry3& error) {
  PegHoleTrialSetup s;
  s.peg = &f.brick;
  s.hole = &f.plate;
  s.held_keypoint = "brick_bottom";
  s.fixture_keypoint = "stud_target";
  s.score_end = ScoreBrickOnStuds;
  s.finger_opening_m = 0.5 * f.brick.grasp_width_m;
  s.X_GO = f.brick.X_OG_nominal.inverse();
  s.X_GK_est = s.X_GO * f.brick.keypoints.at("brick_bottom");
  s.X_WH = At(0.58, 0.1, objects::kLegoPlateThicknessM, -0.3);
  s.X_WH_est = s.X_WH * error;
  s.approach_height_m = 0.02;
  s.time_limit_s = 15;
  s.force_limit_N = 40;
  return s;
}

OpenLoopAgentParams LegoOpenLoop() {
  OpenLoopAgentParams p;
  p.target_depth_m = 0.002;
  return p;
}

TEST(LegoTrial, WithPerfectPerceptionBothMethodsSeatTheBrick) {
  const Bricks f;
  const PegHoleTrialSetup s = Trial(f, Isometry3::Identity());
  LegoAgent closed;
  OpenLoopAgent open(LegoOpenLoop());
  const PegHoleOutcome a = RunPegHoleTrial(f.robot, s, closed);
  const PegHoleOutcome b = RunPegHoleTrial(f.robot, s, open);
  EXPECT_TRUE(a.success) << ToString(a.failure) << ": " << a.detail;
  EXPECT_TRUE(b.success) << ToString(b.failure) << ": " << b.detail;
  EXPECT_LT(a.peak_force_N, s.force_limit_N);
}

TEST(LegoTrial, AOnePointFiveMillimetreErrorLeavesTheOpenLoopOnTheStudsAndTheSearchFindsThem) {
  const Bricks f;
  const PegHoleTrialSetup s = Trial(f, At(0.0015, -0.001, 0, 0.5 * M_PI / 180));
  OpenLoopAgent open(LegoOpenLoop());
  const PegHoleOutcome b = RunPegHoleTrial(f.robot, s, open);
  EXPECT_EQ(b.failure, Failure::kNotSeated) << b.detail;
  LegoAgent closed;
  const PegHoleOutcome a = RunPegHoleTrial(f.robot, s, closed);
  EXPECT_TRUE(a.success) << ToString(a.failure) << ": " << a.detail << " (" << a.last_phase << ")";
}

TEST(LegoTrial, PerceivedAWholeStudOffTheOpenLoopSeatsItOnTheWrongStuds) {
  const Bricks f;
  const PegHoleTrialSetup s = Trial(f, At(objects::kLegoPitchM, 0, 0));
  OpenLoopAgent open(LegoOpenLoop());
  const PegHoleOutcome b = RunPegHoleTrial(f.robot, s, open);
  EXPECT_EQ(b.failure, Failure::kOffByStud) << b.detail;
}

}  // namespace
}  // namespace kpam2::experiment
