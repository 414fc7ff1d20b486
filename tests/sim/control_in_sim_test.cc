// The paper's eq. (1) and (2) closing the loop through Bullet.
#include <gtest/gtest.h>

#include "control/torque_controller.h"
#include "control/velocity_controller.h"
#include "robot/kinematics.h"
#include "sensing/wrench.h"
#include "sim/robot_io.h"
#include "sim_fixtures.h"

namespace kpam2::sim {
namespace {

TEST(ControlInSim, VelocityControllerTracksAKeypointTwist) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  World world(m, Isometry3::Identity(), WorldParams{});
  const VectorX q0 = testing::ToolDownConfiguration(m, Vector3(0.55, 0.0, 0.45));
  world.SetRobotState(q0, VectorX::Zero(q0.size()));
  // A keypoint 12 cm beyond the tool frame, as on a long grasped peg.
  AttachedFrame K{m.LinkIndex("gripper_tool"), Isometry3::Identity()};
  K.X_LK.translation() = Vector3(0.01, 0, 0.12);
  KeypointCommand c;
  c.V_WK_W = Spatial(Vector3(0, 0, 0.2), Vector3(0.05, -0.03, 0.02));
  const VelocityController ctrl;
  const double dt = world.params().time_step_s;
  Isometry3 X_WK0 = Isometry3::Identity();
  double worst = 0;
  const int steps = 1000;
  for (int i = 0; i < steps; ++i) {
    const RobotState s = MeasureRobotState(world);
    ApplyJointCommand(world, ctrl.Calc(m, s, K, c, dt), world.q());
    world.Step();
    if (i == 50) X_WK0 = CalcLinkPoses(m, Isometry3::Identity(), world.q())[K.link] * K.X_LK;
    if (i > 50) {
      const RobotState after = MeasureRobotState(world);
      const Vector6 V = CalcFrameJacobian(m, after.X_WL, K.link, K.X_LK.translation(), Matrix3::Identity()) * after.v;
      worst = std::max(worst, (V - c.V_WK_W).norm() / c.V_WK_W.norm());
    }
  }
  EXPECT_LT(worst, 0.005);  // within 0.5 % of the commanded twist after 50 ms
  const Isometry3 X_WK = CalcLinkPoses(m, Isometry3::Identity(), world.q())[K.link] * K.X_LK;
  const Vector3 travelled = X_WK.translation() - X_WK0.translation();
  EXPECT_LT((travelled - Linear(c.V_WK_W) * (steps - 51) * dt).norm(), 5e-5);
}

// On every engine kpam2 is built with (tests/sim/sim_fixtures.h).
class ControlInEngines : public ::testing::TestWithParam<Engine> {};
INSTANTIATE_TEST_SUITE_P(Engines, ControlInEngines, ::testing::ValuesIn(testing::AllEngines()), testing::EngineName);

TEST_P(ControlInEngines, KeypointWrenchAgainstARigidSurfaceGivesThatContactForce) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  World world(m, Isometry3::Identity(), testing::ParamsFor(GetParam()));
  world.AddBody(testing::Table());
  // A 0.3 kg peg held 10 cm below the tool frame; its tip starts 2 mm above the table.
  const double L = 0.10;
  const VectorX q0 = testing::ToolDownConfiguration(m, Vector3(0.6, 0.1, L + 0.002));
  world.SetRobotState(q0, VectorX::Zero(q0.size()));
  Isometry3 X_GP = Isometry3::Identity();
  X_GP.translation() = Vector3(0, 0, L);  // peg tip frame: z out of the tip = the tool's z (down)
  BodySpec peg = testing::SquarePeg(0.02, L - 0.02, 0.3, Isometry3::Identity());
  peg.X_WO.translation() = Vector3(3, 3, 3);
  const int id = world.AddBody(peg);
  world.AttachBody(id, "gripper_tool", X_GP);
  const RobotModel& mw = world.robot();
  const AttachedFrame K{mw.LinkIndex("peg"), Isometry3::Identity()};
  TorqueControllerParams p;
  p.translational_stiffness_N_per_m.z() = 0;  // force-controlled along z, stiff elsewhere
  const TorqueController ctrl(p);
  KeypointCommand c;
  c.type = KeypointCommand::Type::kImpedance;
  c.X_WK_ref = CalcLinkPoses(mw, Isometry3::Identity(), world.q())[K.link];
  const double push_N = 10.0;
  c.F_K_W = Spatial(Vector3::Zero(), Vector3(0, 0, -push_N));  // K pushes down on the table
  double table_force = 0;
  Vector6 F_K_K_mean = Vector6::Zero();
  const int steps = 1500, window = 200;
  for (int i = 0; i < steps; ++i) {
    ApplyJointCommand(world, ctrl.Calc(mw, MeasureRobotState(world), K, c, 1e-3), world.q());
    world.Step();
    if (i >= steps - window) {
      for (const Contact& ct : world.Contacts())
        if ((ct.body_a == "table") != (ct.body_b == "table")) table_force += ct.normal_force_N / window;
      const auto X_WL = CalcLinkPoses(mw, Isometry3::Identity(), world.q());
      const Isometry3 X_SK = X_WL[world.sensor_link()].inverse() * X_WL[K.link];
      F_K_K_mean += ShiftWrenchToFrame(X_SK, world.CalcSensorWrench()) / window;
    }
  }
  EXPECT_NEAR(table_force, push_N, 0.03 * push_N);
  // The virtual sensor at the tip: the table pushes back along the tip's −z (into the peg)…
  // plus the weight of everything below the sensor (gripper and peg: nothing tares it), along +z.
  const double weight = CalcSubtreeMass(mw, world.sensor_link()) * 9.81;
  EXPECT_NEAR(Linear(F_K_K_mean).z(), -push_N + weight, 0.05 * push_N);
  EXPECT_LT(Angular(F_K_K_mean).norm(), 0.05);
}

// The wrist sensor (Bullet: derived from the tool side's contact impulses; MuJoCo: its own
// force sensor at S) against the contact a dragged peg must feel: the table's push back and
// kinetic friction μN against the drag.
TEST_P(ControlInEngines, DraggingAPressedPegReadsCoulombFrictionOnTheSensor) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  World world(m, Isometry3::Identity(), testing::ParamsFor(GetParam()));
  world.AddBody(testing::Table());  // friction 0.5
  const double L = 0.10;
  const VectorX q0 = testing::ToolDownConfiguration(m, Vector3(0.6, 0.0, L + 0.001));
  world.SetRobotState(q0, VectorX::Zero(q0.size()));
  Isometry3 X_GP = Isometry3::Identity();
  X_GP.translation() = Vector3(0, 0, L);
  BodySpec peg = testing::SquarePeg(0.02, L - 0.02, 0.3, Isometry3::Identity());  // friction 0.3
  peg.X_WO.translation() = Vector3(3, 3, 3);
  world.AttachBody(world.AddBody(peg), "gripper_tool", X_GP);
  const RobotModel& mw = world.robot();
  const AttachedFrame K{mw.LinkIndex("peg"), Isometry3::Identity()};
  TorqueControllerParams p;
  p.translational_stiffness_N_per_m.z() = 0;
  const TorqueController ctrl(p);
  KeypointCommand c;
  c.type = KeypointCommand::Type::kImpedance;
  c.X_WK_ref = CalcLinkPoses(mw, Isometry3::Identity(), world.q())[K.link];
  const double push_N = 10.0, speed = 0.01;
  c.F_K_W = Spatial(Vector3::Zero(), Vector3(0, 0, -push_N));
  const double dt = world.params().time_step_s;
  Vector3 f_contact_W = Vector3::Zero();
  const int steps = 1500, window = 500;
  for (int i = 0; i < steps; ++i) {
    if (i >= 500) {  // settled on the table: drag along +x at 10 mm/s
      c.X_WK_ref.translation().x() += speed * dt;
      c.V_WK_W = Spatial(Vector3::Zero(), Vector3(speed, 0, 0));
    }
    ApplyJointCommand(world, ctrl.Calc(mw, MeasureRobotState(world), K, c, dt), world.q());
    world.Step();
    if (i >= steps - window) {
      // The sensor reading minus the tool side's weight: the contact force on the tool, in W.
      const Isometry3 X_WS = world.CalcLinkPoseFromSim(world.sensor_link());
      const Vector3 f_W = X_WS.linear() * Linear(world.CalcSensorWrench());
      f_contact_W += (f_W - CalcSubtreeMass(mw, world.sensor_link()) * world.params().gravity_W) / window;
    }
  }
  const double mu = 2 * 0.3 * 0.5 / (0.3 + 0.5);  // the combined coefficient, 2ab/(a+b)
  EXPECT_NEAR(f_contact_W.z(), push_N, 0.05 * push_N);         // the table pushes back up
  EXPECT_NEAR(f_contact_W.x(), -mu * push_N, 0.1 * mu * push_N);  // kinetic friction opposes the drag
  EXPECT_NEAR(f_contact_W.y(), 0.0, 0.05 * mu * push_N);
}

// The peak overshoot, relative to the step, of the keypoint after a step of its impedance
// reference — 5 mm along x (`rotation` false) or 2° about x (true) — at the agents' stiff gains
// (3000 N/m, 120 N·s/m; 50 N·m/rad, 3 N·m·s/rad), on the arm with the URDF's reflected rotor
// inertia, gravity off, the controller's damping floor at `damping_ratio` (0: off).
double ImpedanceStepOvershoot(bool rotation, double damping_ratio) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  WorldParams wp;
  wp.gravity_W = Vector3::Zero();
  wp.reflected_inertia_scale = 1.0;
  World world(m, Isometry3::Identity(), wp);
  const VectorX q0 = testing::ToolDownConfiguration(m, Vector3(0.55, 0.0, 0.30));
  world.SetRobotState(q0, VectorX::Zero(q0.size()));
  AttachedFrame K{m.LinkIndex("gripper_tool"), Isometry3::Identity()};
  K.X_LK.translation() = Vector3(0, 0, 0.08);
  TorqueControllerParams p;
  p.gravity_W = Vector3::Zero();
  p.damping_ratio = damping_ratio;
  p.armature_scale = 1.0;
  p.null_space_damping_per_s = damping_ratio > 0 ? 10 : 0;
  const TorqueController ctrl(p);
  const Isometry3 X_WK0 = CalcLinkPoses(m, Isometry3::Identity(), q0)[K.link] * K.X_LK;
  const double step = rotation ? 2 * M_PI / 180 : 0.005;
  KeypointCommand c;
  c.type = KeypointCommand::Type::kImpedance;
  c.X_WK_ref = X_WK0;
  if (rotation) {
    c.X_WK_ref.linear() = Eigen::AngleAxisd(step, Vector3::UnitX()).toRotationMatrix() * X_WK0.linear();
  } else {
    c.X_WK_ref.translation().x() += step;
  }
  double peak = 0;
  for (int i = 0; i < 4000; ++i) {
    const RobotState s = MeasureRobotState(world);
    ApplyJointCommand(world, ctrl.Calc(m, s, K, c, wp.time_step_s), world.q());
    world.Step();
    const Isometry3 X_WK = CalcLinkPoses(m, Isometry3::Identity(), world.q())[K.link] * K.X_LK;
    const double moved = rotation ? RotationToAxisAngle(X_WK.linear() * X_WK0.linear().transpose()).x()
                                  : X_WK.translation().x() - X_WK0.translation().x();
    peak = std::max(peak, moved);
  }
  return peak / step - 1;
}

// With rotors as heavy as the iiwa's, the agents' damping leaves the stiff impedance ringing
// (measured: 12 % overshoot in translation, 44 % in rotation, ζ ≈ 0.25); the damping floor from
// the task-space inertia at ζ = 0.7 brings both below a second-order system's 4.6 % at that ζ
// (2.0 % and 3.5 %: the joints' own damping adds to it).
TEST(ControlInSim, InertiaBasedDampingStopsAHeavyArmsImpedanceRinging) {
  for (bool rotation : {false, true}) {
    const double raw = ImpedanceStepOvershoot(rotation, 0);
    const double floored = ImpedanceStepOvershoot(rotation, 0.7);
    EXPECT_GT(raw, rotation ? 0.35 : 0.10) << (rotation ? "rotation" : "translation");
    EXPECT_LT(floored, 0.046) << (rotation ? "rotation" : "translation");
  }
}

}  // namespace
}  // namespace kpam2::sim
