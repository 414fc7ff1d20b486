// Platform benchmarks: one simulation step of arm + grasped peg + hole (free motion and in
// contact), the keypoint Jacobian, and eq. (1) / eq. (2) controller calls.
#include <benchmark/benchmark.h>

#include "control/torque_controller.h"
#include "control/velocity_controller.h"
#include "robot/kinematics.h"
#include "sim/robot_io.h"
#include "sim/world.h"

namespace kpam2 {
namespace {

Geometry Box(const Vector3& size, const Vector3& c) {
  Geometry g;
  g.size = size;
  g.X_LG.translation() = c;
  return g;
}

constexpr double kSide = 0.02, kClear = 0.0002, kDepth = 0.03, kLen = 0.1;

// Arm with a 20 mm peg in the gripper above a 0.2 mm-clearance box hole; `in_hole` starts the
// peg tip 5 mm inside the hole and pushes it down under impedance control (contact every step).
struct Setup {
  std::unique_ptr<sim::World> world;
  AttachedFrame K;
  KeypointCommand cmd;
  TorqueController ctrl;

  explicit Setup(bool in_hole, int iterations) {
    const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
    sim::WorldParams p;
    p.solver_iterations = iterations;
    world = std::make_unique<sim::World>(m, Isometry3::Identity(), p);
    sim::BodySpec table;
    table.name = "table";
    table.collision = {Box(Vector3(1.4, 1.6, 0.04), Vector3(0.4, 0, -0.02))};
    world->AddBody(table);
    const Vector3 hole_top(0.6, 0.0, 0.05);
    sim::BodySpec hole;
    hole.name = "hole";
    const double w = kSide + kClear, wall = 0.02;
    hole.collision = {Box(Vector3(wall, w + 2 * wall, kDepth), Vector3(+(w + wall) / 2, 0, -kDepth / 2)),
                      Box(Vector3(wall, w + 2 * wall, kDepth), Vector3(-(w + wall) / 2, 0, -kDepth / 2)),
                      Box(Vector3(w, wall, kDepth), Vector3(0, +(w + wall) / 2, -kDepth / 2)),
                      Box(Vector3(w, wall, kDepth), Vector3(0, -(w + wall) / 2, -kDepth / 2)),
                      Box(Vector3(w + 2 * wall, w + 2 * wall, 0.01), Vector3(0, 0, -kDepth - 0.005))};
    hole.X_WO.translation() = hole_top;
    world->AddBody(hole);
    sim::BodySpec peg;
    peg.name = "peg";
    peg.collision = {Box(Vector3(kSide, kSide, kLen), Vector3(0, 0, -kLen / 2))};
    peg.inertia.mass = 0.1;
    peg.inertia.p_LCm = Vector3(0, 0, -kLen / 2);
    peg.inertia.I_Cm_L = Vector3(1e-4, 1e-4, 1e-5).asDiagonal();
    peg.X_WO.translation() = Vector3(3, 3, 3);
    const int id = world->AddBody(peg);
    Isometry3 X_GK = Isometry3::Identity();
    X_GK.translation() = Vector3(0, 0, kLen - 0.02);
    world->AttachBody(id, "gripper_tool", X_GK);
    const RobotModel& mw = world->robot();
    K = {mw.LinkIndex("gripper_tool"), X_GK};
    Isometry3 X_WK = Isometry3::Identity();
    X_WK.linear() = Eigen::AngleAxisd(M_PI, Vector3::UnitX()).toRotationMatrix();
    // In the hole: the tip 1 mm above the hole floor, pressed onto it with 5 N.
    X_WK.translation() = hole_top + Vector3(0, 0, in_hole ? -kDepth + 0.001 : 0.05);
    VectorX seed = VectorX::Zero(mw.num_positions());
    seed[1] = 0.5;
    seed[3] = -1.6;
    seed[5] = 1.0;
    world->SetRobotState(SolveInverseKinematics(mw, Isometry3::Identity(), K.link, K.X_LK, X_WK, seed).q,
                         VectorX::Zero(mw.num_positions()));
    cmd.type = KeypointCommand::Type::kImpedance;
    cmd.X_WK_ref = X_WK;
    if (in_hole) cmd.F_K_W = Spatial(Vector3::Zero(), Vector3(0, 0, -5));
  }

  void ControlAndStep() {
    const JointCommand c = ctrl.Calc(world->robot(), sim::MeasureRobotState(*world), K, cmd, 1e-3);
    sim::ApplyJointCommand(*world, c, world->q());
    world->Step();
  }
};

void BM_StepFree(benchmark::State& state) {
  Setup s(false, static_cast<int>(state.range(0)));
  for (auto _ : state) s.world->Step();
  state.counters["steps/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_StepFree)->Arg(20);

void BM_StepInContact(benchmark::State& state) {
  Setup s(true, static_cast<int>(state.range(0)));
  for (int i = 0; i < 300; ++i) s.ControlAndStep();  // settle onto the hole floor under 5 N
  // Then hold every joint still with velocity motors: the preloaded contact stays, and each
  // iteration is one bare world step.
  const int n = s.world->robot().num_positions();
  s.world->SetJointModes(std::vector<JointMode>(n, JointMode::kVelocity));
  s.world->SetJointCommand(VectorX::Zero(n));
  for (auto _ : state) s.world->Step();
  state.counters["steps/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["contacts"] = static_cast<double>(s.world->Contacts().size());
}
BENCHMARK(BM_StepInContact)->Arg(10)->Arg(20)->Arg(50);

void BM_ControlAndStepInContact(benchmark::State& state) {
  Setup s(true, 20);
  for (int i = 0; i < 300; ++i) s.ControlAndStep();
  for (auto _ : state) s.ControlAndStep();
  state.counters["steps/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ControlAndStepInContact);

void BM_KeypointJacobian(benchmark::State& state) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  VectorX q = VectorX::Constant(m.num_positions(), 0.3);
  const int tool = m.LinkIndex("gripper_tool");
  for (auto _ : state) {
    const auto X_WL = CalcLinkPoses(m, Isometry3::Identity(), q);
    benchmark::DoNotOptimize(CalcFrameJacobian(m, X_WL, tool, Vector3(0, 0, 0.08), Matrix3::Identity()));
  }
}
BENCHMARK(BM_KeypointJacobian);

void BM_VelocityControllerEq1(benchmark::State& state) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  RobotState s;
  s.q = VectorX::Constant(m.num_positions(), 0.3);
  s.v = VectorX::Zero(m.num_positions());
  s.X_WL = CalcLinkPoses(m, Isometry3::Identity(), s.q);
  const AttachedFrame K{m.LinkIndex("gripper_tool"), Isometry3::Identity()};
  KeypointCommand c;
  c.V_WK_W << 0, 0, 0.1, 0.01, 0, -0.01;
  const VelocityController ctrl;
  for (auto _ : state) benchmark::DoNotOptimize(ctrl.Calc(m, s, K, c, 1e-3));
}
BENCHMARK(BM_VelocityControllerEq1);

}  // namespace
}  // namespace kpam2

BENCHMARK_MAIN();
