// Physical facts about the USB category: the standard plug fits its port the right way round only.
#include <unistd.h>

#include <filesystem>

#include <gtest/gtest.h>

#include "objects/peg_hole.h"
#include "objects/peg_params_json.h"
#include "robot/robot_model.h"
#include "run/runner.h"
#include "scenario/scenario.h"
#include "sim/world.h"
#include "agent/insertion_agent.h"
#include "tasks/insertion/insertion_task.h"

namespace kpam2 {
namespace {

// A directory of its own for this process (tests of two builds may run at once on one machine).
std::string TestDir(const std::string& name) {
  return (std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()))).string();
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

struct Drop {
  double depth_m;   // how deep the plug's tip ended below the port's opening
  double yaw_rad;   // the plug turned about the port axis by this at the end
};

// Drops a USB drive, tip down, from 1 mm above its port, aligned, turned by `yaw` about the axis.
Drop DropPlug(double yaw) {
  const std::string dir = TestDir("kpam2_usb_port_test");
  objects::PegParams p = objects::LoadCatalogPeg(std::string(KPAM2_SOURCE_DIR) + "/objects", "usb_stick_classic", "usb");
  const objects::ObjectInstance plug = objects::MakePeg(p, dir);
  objects::HoleParams hp;
  hp.depth_m = 0.014;
  const objects::ObjectInstance port = objects::MakeHoleFor(plug, hp, dir);
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  sim::World world(m, Isometry3::Identity(), sim::WorldParams{});
  Isometry3 X_WH = Isometry3::Identity();
  X_WH.translation() = Vector3(0.6, -0.3, hp.depth_m + hp.base_m);
  world.AddBody(Body(port, X_WH));
  Isometry3 X_WP = X_WH;  // the plug's frame: tip centre, z out of the tip (down)
  X_WP.linear() = Eigen::AngleAxisd(yaw, Vector3::UnitZ()).toRotationMatrix() *
                  Eigen::AngleAxisd(M_PI, Vector3::UnitX()).toRotationMatrix();
  X_WP.translation() += Vector3(0, 0, 0.001);
  const int body = world.AddBody(Body(plug, X_WP));
  for (int i = 0; i < 1500; ++i) world.Step();
  const Isometry3 X_HP = X_WH.inverse() * world.BodyPose(body);
  return {-X_HP.translation().z(), std::atan2(X_HP.linear()(1, 0), X_HP.linear()(0, 0))};
}

TEST(UsbPort, ThePlugGoesInTheRightWayRoundUntilTheHousingMeetsThePort) {
  const Drop d = DropPlug(0.0);
  EXPECT_NEAR(d.depth_m, objects::kUsbShellLengthM, 0.0003);  // housing face on the port face
}

TEST(UsbPort, TurnedOverTheTonguesMeetAndThePlugStaysOut) {
  const Drop d = DropPlug(M_PI);
  EXPECT_NEAR(d.depth_m, objects::kUsbWrongWayDepthM, 0.0005);  // plug tongue on the port tongue
  EXPECT_GT(std::abs(d.yaw_rad), M_PI / 2);
}

TEST(UsbPort, PlugsHaveTheStandardShellWhateverTheHousing) {
  const std::string objects_dir = std::string(KPAM2_SOURCE_DIR) + "/objects";
  const auto names = objects::ListCatalogPegs(objects_dir, "usb");
  ASSERT_GE(names.size(), 8u);
  for (const std::string& name : names) {
    const objects::ObjectInstance plug = objects::BuildPeg(objects::LoadCatalogPeg(objects_dir, name, "usb"));
    EXPECT_EQ(plug.category, "usb_plug") << name;
    EXPECT_NEAR(plug.parameters.at("extent_x_m"), objects::kUsbShellWidthM, 1e-12) << name;
    EXPECT_NEAR(plug.parameters.at("extent_y_m"), objects::kUsbShellDepthM, 1e-12) << name;
    EXPECT_GT(plug.inertia.mass, 0.002) << name;
  }
}

// A closed-loop trial of a catalog drive into its port (14 mm deep) at (x, y) turned by yaw,
// the port perceived at X_WH · error. Built in place: the setup points at the plug and the port.
struct PortTrial {
  objects::ObjectInstance plug, port;
  RobotModel robot = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  experiment::PegHoleTrialSetup s;
  PortTrial(const std::string& drive, double x, double y, double yaw, const Isometry3& error) {
    const std::string dir = TestDir("kpam2_usb_port_test");
    plug = objects::MakePeg(objects::LoadCatalogPeg(std::string(KPAM2_SOURCE_DIR) + "/objects", drive, "usb"), dir);
    objects::HoleParams hp;
    hp.depth_m = 0.014;
    port = objects::MakeHoleFor(plug, hp, dir);
    s.peg = &plug;
    s.hole = &port;
    s.X_GO = plug.X_OG_nominal.inverse();
    s.X_GK_est = s.X_GO * plug.keypoints.at("peg_end");
    s.X_WH.linear() = Eigen::AngleAxisd(yaw, Vector3::UnitZ()).toRotationMatrix();
    s.X_WH.translation() = Vector3(x, y, hp.depth_m + hp.base_m);
    s.X_WH_est = s.X_WH * error;
    s.success_depth_m = 0.008;
    s.clearance_m = 0.0002;
  }
  PortTrial(const PortTrial&) = delete;
  experiment::PegHoleOutcome Run() const {
    InsertionAgent closed;
    return experiment::RunPegHoleTrial(robot, s, closed);
  }
};

// A keyring drive with a tee housing, its port perceived 1 mm off and 1° tilted (five times the
// clearance): the closed loop probes, stays at the port's face, and never presses the arm into a
// force-limit stop. (An earlier agent, when every probe's slide ran away, went to the nominal
// frame's identity pose — the plug upside down — and swung the arm into a stop above the port.)
TEST(UsbPort, TheClosedLoopStaysAtThePortWhenThePortIsPerceivedOff) {
  Isometry3 error = Isometry3::Identity();
  error.translation() = Vector3(-0.0008, 0.0006, 0);
  error.linear() = Eigen::AngleAxisd(1.0 * M_PI / 180, Vector3::UnitX()).toRotationMatrix();
  const PortTrial t("usb_keyring_tee", 0.56, -0.12, 0.5, error);
  const experiment::PegHoleOutcome a = t.Run();
  EXPECT_NE(a.failure, experiment::Failure::kForceLimit) << a.detail;
  EXPECT_GT(a.final_depth_m, -0.005) << experiment::ToString(a.failure);  // at the port's face or in it
  EXPECT_LT(a.peak_force_N, 20.0);
}

// The port perceived 9 mm off across the tilt's lead direction: the slide passes beside it and no
// probe around where it began drops in. The straightening that follows holds the drive where it
// is, instead of pushing it on over the port's face.
TEST(UsbPort, WhereNoProbeDropsInTheDriveIsHeldNotPushedAway) {
  Isometry3 error = Isometry3::Identity();
  error.translation() = 0.009 * Vector3(-1, 1, 0).normalized();  // across the lead (1, 1, 0)
  const PortTrial t("usb_stick_classic", 0.58, 0.1, -0.3, error);
  const experiment::PegHoleOutcome a = t.Run();
  EXPECT_FALSE(a.success);
  EXPECT_EQ(a.last_phase, "insert") << experiment::ToString(a.failure);  // it did straighten
  // About the 9 mm it was perceived off across (9.2 mm); pushed on along the lead it ended 13.4 mm
  // from the port.
  EXPECT_LT(a.final_lateral_m, 0.011) << a.final_lateral_m;
}

}  // namespace
}  // namespace kpam2
