#include "sim/world.h"

#include <random>

#include <gtest/gtest.h>

#include "robot/kinematics.h"
#include "sim_fixtures.h"

namespace kpam2::sim {
namespace {

using testing::BoxInertia;
using testing::SquarePeg;
using testing::Table;
using testing::ToolDownConfiguration;

TEST(World, BulletLinkPosesMatchOurForwardKinematics) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  Isometry3 X_WB = Isometry3::Identity();
  X_WB.translation() = Vector3(0.1, -0.2, 0.05);
  X_WB.linear() = Eigen::AngleAxisd(0.4, Vector3::UnitZ()).toRotationMatrix();
  World world(m, X_WB, WorldParams{});
  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 10; ++trial) {
    VectorX q(m.num_positions());
    for (int i = 0; i < q.size(); ++i)
      q[i] = std::uniform_real_distribution<double>(m.PositionLower()[i], m.PositionUpper()[i])(rng);
    world.SetRobotState(q, VectorX::Zero(q.size()));
    const auto X_WL = CalcLinkPoses(m, X_WB, q);
    for (size_t l = 0; l < m.links().size(); ++l) {
      const Isometry3 sim = world.CalcLinkPoseFromSim(static_cast<int>(l));
      EXPECT_LT((sim.translation() - X_WL[l].translation()).norm(), 1e-9) << m.links()[l].name;
      EXPECT_LT((sim.linear() - X_WL[l].linear()).norm(), 1e-9) << m.links()[l].name;
    }
  }
}

// Holds the arm still with velocity motors and returns the settled wrist reading in W.
Vector3 SettledSensorForce_W(World& world, int steps) {
  std::vector<JointMode> modes(world.robot().num_positions(), JointMode::kVelocity);
  world.SetJointModes(modes);
  world.SetJointCommand(VectorX::Zero(world.robot().num_positions()));
  Vector3 f = Vector3::Zero();
  for (int i = 0; i < steps; ++i) {
    world.Step();
    if (i >= steps - 100) f += Linear(world.CalcSensorWrench()) / 100.0;
  }
  const Isometry3 X_WS = world.CalcLinkPoseFromSim(world.sensor_link());
  return X_WS.linear() * f;
}

TEST(World, GraspedHalfKiloAtRestWeighsMgOnTheWristSensor) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  const double g = 9.81;
  const VectorX q0 = ToolDownConfiguration(m, Vector3(0.55, 0.1, 0.4), 0.3);
  const double tool_mass = CalcSubtreeMass(m, m.ChildLinkOfJoint("wrist_ft_joint"));

  World bare(m, Isometry3::Identity(), WorldParams{});
  bare.SetRobotState(q0, VectorX::Zero(q0.size()));
  const Vector3 f_bare = SettledSensorForce_W(bare, 300);
  EXPECT_NEAR(f_bare.z(), -tool_mass * g, 0.01 * tool_mass * g);

  World world(m, Isometry3::Identity(), WorldParams{});
  world.SetRobotState(q0, VectorX::Zero(q0.size()));
  const Vector3 size(0.03, 0.03, 0.08);
  BodySpec obj = SquarePeg(0.03, 0.08, 0.5, Isometry3::Identity());
  obj.X_WO.translation() = Vector3(2, 2, 2);  // anywhere: it is attached next
  const int id = world.AddBody(obj);
  Isometry3 X_GO = Isometry3::Identity();
  X_GO.translation() = Vector3(0.0, 0.0, 0.06);  // 6 cm beyond the tool frame, off the wrist axis
  world.AttachBody(id, "gripper_tool", X_GO);
  const Vector3 f = SettledSensorForce_W(world, 300);
  EXPECT_NEAR(f.z() - f_bare.z(), -0.5 * g, 0.01 * 0.5 * g);
  EXPECT_NEAR(f.head<2>().norm(), 0, 0.01);
  // The attached body moves with the gripper.
  const Isometry3 X_WG = world.CalcLinkPoseFromSim(world.robot().LinkIndex("gripper_tool"));
  EXPECT_LT((world.BodyPose(id).translation() - (X_WG * X_GO).translation()).norm(), 1e-9);
}

TEST(World, FreeBoxComesToRestOnTheTable) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  World world(m, Isometry3::Identity(), WorldParams{});
  world.AddBody(Table());
  BodySpec box;
  box.name = "box";
  const Vector3 size(0.05, 0.05, 0.05);
  box.collision = {testing::Box(size, Vector3::Zero())};
  box.inertia = BoxInertia(0.2, size);
  box.X_WO.translation() = Vector3(0.6, 0.4, 0.1);
  const int id = world.AddBody(box);
  for (int i = 0; i < 800; ++i) world.Step();
  EXPECT_NEAR(world.BodyPose(id).translation().z(), 0.025, 2e-4);
  EXPECT_LT(world.BodyVelocity(id).norm(), 1e-3);
  double normal = 0;
  for (const Contact& c : world.Contacts()) normal += c.normal_force_N;
  EXPECT_NEAR(normal, 0.2 * 9.81, 0.02 * 0.2 * 9.81);  // the table carries its weight
}

TEST(World, NonFiniteTorqueIsATypedDivergenceNotACrash) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  World world(m, Isometry3::Identity(), WorldParams{});
  world.SetJointModes(std::vector<JointMode>(m.num_positions(), JointMode::kTorque));
  VectorX tau = VectorX::Zero(m.num_positions());
  tau[2] = std::numeric_limits<double>::quiet_NaN();
  world.SetJointCommand(tau);
  try {
    for (int i = 0; i < 10; ++i) world.Step();
    FAIL() << "no divergence reported";
  } catch (const SimulationDiverged& e) {
    EXPECT_EQ(e.reason(), DivergenceReason::kNotFinite);
  }
}

}  // namespace
}  // namespace kpam2::sim
