// `kpam2 demo` and `kpam2 robot`: the platform at work before any task exists. The demo grasps a
// peg (object attachment), reads the wrist sensor at rest and at the keypoint (the virtual sensor
// of Sec. II-C), moves the keypoint with a twist through eq. (1), presses it on the table with a
// wrench through eq. (2), and renders the start and end.
#include <cstdio>
#include <filesystem>

#include "cli/commands.h"
#include "control/torque_controller.h"
#include "control/velocity_controller.h"
#include "perception/kinematic_tracker.h"
#include "render/renderer.h"
#include "robot/kinematics.h"
#include "sim/robot_io.h"
#include "sim/world.h"
#include "viz/world_scene.h"

namespace kpam2::cli {
namespace {

Geometry Box(const Vector3& size, const Vector3& center, const Eigen::Vector4d& rgba) {
  Geometry g;
  g.shape = Geometry::Shape::kBox;
  g.size = size;
  g.X_LG.translation() = center;
  g.rgba = rgba;
  return g;
}

void RenderTo(render::OsmesaContext& ctx, const sim::World& world, const Vector3& target, const std::string& path) {
  const viz::WorldScene scene(world);
  const auto intr = render::CameraIntrinsics::FromVerticalFov(640, 480, 45 * M_PI / 180);
  const auto out = render::Render(ctx, scene.Calc(world), viz::DefaultWorkspaceCamera(target), intr, {true, false, false});
  render::WritePng(out.rgb, path);
}

}  // namespace

int RunRobotInfo(const std::string& urdf) {
  const RobotModel m = RobotModel::LoadUrdf(urdf);
  std::printf("robot %s: %zu links, %d moving joints\n", m.name().c_str(), m.links().size(), m.num_positions());
  for (const Link& l : m.links()) {
    if (l.q_index < 0) continue;
    std::printf("  q[%d] %-28s [%8.3f, %8.3f]  v_max %.3f  effort %.1f\n", l.q_index, l.joint_name.c_str(), l.q_lower,
                l.q_upper, l.v_max, l.effort_max);
  }
  return 0;
}

int RunDemo(const DemoOptions& o) {
  const RobotModel model = RobotModel::LoadUrdf(o.urdf);
  std::filesystem::create_directories(o.out_dir);
  sim::World world(model, Isometry3::Identity(), sim::WorldParams{});
  sim::BodySpec table;
  table.name = "table";
  table.collision = {Box(Vector3(1.4, 1.6, 0.04), Vector3(0.4, 0, -0.02), {0.55, 0.42, 0.30, 1})};
  table.friction = 0.5;
  world.AddBody(table);

  // A 20 mm square peg, 100 mm long, 0.15 kg, held 20 mm inside the fingers: K at its tip.
  const double L = 0.10, side = 0.02, mass = 0.15;
  sim::BodySpec peg;
  peg.name = "peg";
  peg.collision = {Box(Vector3(side, side, L), Vector3(0, 0, -L / 2), {0.15, 0.45, 0.85, 1})};
  peg.inertia.mass = mass;
  peg.inertia.p_LCm = Vector3(0, 0, -L / 2);
  peg.inertia.I_Cm_L = (mass / 12 * Vector3(side * side + L * L, side * side + L * L, 2 * side * side)).asDiagonal();
  peg.X_WO.translation() = Vector3(0, 1, 1);
  const int peg_id = world.AddBody(peg);
  Isometry3 X_GK = Isometry3::Identity();  // peg tip keypoint in the tool frame (tip z out of the tip = tool z)
  X_GK.translation() = Vector3(0, 0, L - 0.02);
  world.AttachBody(peg_id, "gripper_tool", X_GK);  // the peg frame is at its tip: X_GO = X_GK

  // Start: tool pointing down, the tip 8 cm above the table.
  const RobotModel& m = world.robot();
  const int tool = m.LinkIndex("gripper_tool");
  Isometry3 X_WK_start = Isometry3::Identity();
  X_WK_start.linear() = Eigen::AngleAxisd(M_PI, Vector3::UnitX()).toRotationMatrix();
  X_WK_start.translation() = Vector3(0.6, 0.0, 0.08);
  VectorX seed = VectorX::Zero(m.num_positions());
  seed[1] = 0.5;
  seed[3] = -1.6;
  seed[5] = 1.0;
  const IkResult ik = SolveInverseKinematics(m, Isometry3::Identity(), tool, X_GK, X_WK_start, seed);
  world.SetRobotState(ik.q, VectorX::Zero(m.num_positions()));
  const KinematicKeypointTracker perception(tool, world.sensor_link(), "peg_end", X_GK, {});
  const AttachedFrame K{tool, X_GK};
  const double dt = world.params().time_step_s;

  render::OsmesaContext ctx(640, 480);
  RenderTo(ctx, world, Vector3(0.5, 0, 0.3), o.out_dir + "/demo_start.png");

  auto sense = [&]() {
    SensorReadings r;
    r.time_s = world.time_s();
    r.robot = sim::MeasureRobotState(world);
    r.F_S_S = world.CalcSensorWrench();
    return perception.Calc(m, r);
  };
  std::printf("%-34s %9s %9s %9s %9s\n", "phase", "t [s]", "z_K [mm]", "f_K,z [N]", "f_S,z [N]");
  auto report = [&](const char* phase) {
    const PerceivedKeypoints p = sense();
    std::printf("%-34s %9.3f %9.2f %9.3f %9.3f\n", phase, world.time_s(), 1e3 * p.keypoints[0].X_WK.translation().z(),
                p.F_K_K[5], world.CalcSensorWrench()[5]);
  };

  // 1. Hold still (eq. 1 with a zero twist): the sensor reads the weight of the tool side.
  const VelocityController vel;
  KeypointCommand hold;
  for (int i = 0; i < 300; ++i) {
    sim::ApplyJointCommand(world, vel.Calc(m, sim::MeasureRobotState(world), K, hold, dt), world.q());  // fingers held where they are
    world.Step();
  }
  report("hold (eq. 1, zero twist)");
  // 2. Descend at 20 mm/s with a keypoint twist until 10 mm above the table.
  KeypointCommand down;
  down.V_WK_W = Spatial(Vector3::Zero(), Vector3(0, 0, -0.02));
  while (sense().keypoints[0].X_WK.translation().z() > 0.01) {
    sim::ApplyJointCommand(world, vel.Calc(m, sim::MeasureRobotState(world), K, down, dt), world.q());  // fingers held where they are
    world.Step();
  }
  report("descend (eq. 1, twist -20 mm/s)");
  // 3. Press with 8 N through eq. (2): impedance laterally, force along z.
  TorqueControllerParams tp;
  tp.translational_stiffness_N_per_m.z() = 0;
  tp.translational_damping_Ns_per_m.z() = 60;
  const TorqueController torque(tp);
  KeypointCommand press;
  press.type = KeypointCommand::Type::kImpedance;
  press.X_WK_ref = sense().keypoints[0].X_WK;
  press.F_K_W = Spatial(Vector3::Zero(), Vector3(0, 0, -8.0));
  for (int i = 0; i < 1500; ++i) {
    sim::ApplyJointCommand(world, torque.Calc(m, sim::MeasureRobotState(world), K, press, dt), world.q());  // fingers held where they are
    world.Step();
  }
  report("press 8 N (eq. 2, impedance)");
  double table_N = 0;
  for (const sim::Contact& c : world.Contacts())
    if (c.body_a == "table" || c.body_b == "table") table_N += c.normal_force_N;
  std::printf("contact force on the table: %.3f N (commanded 8 N); tool-side weight %.3f N\n", table_N,
              CalcSubtreeMass(m, world.sensor_link()) * 9.81);
  RenderTo(ctx, world, Vector3(0.5, 0, 0.3), o.out_dir + "/demo_end.png");
  std::printf("renders: %s/demo_start.png, %s/demo_end.png\n", o.out_dir.c_str(), o.out_dir.c_str());
  return 0;
}

}  // namespace kpam2::cli
