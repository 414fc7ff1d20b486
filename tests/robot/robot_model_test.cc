#include "robot/robot_model.h"

#include <gtest/gtest.h>

#include "common/error.h"

namespace kpam2 {
namespace {

const std::string kData = KPAM2_TEST_DATA;

TEST(RobotModel, LoadsTheIiwa7WithItsPublishedLimits) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  EXPECT_EQ(m.num_positions(), 9);  // 7 arm joints + 2 fingers
  const std::vector<int> chain = m.ChainPositions(m.LinkIndex(ArmFrames{}.tool_link));
  ASSERT_EQ(chain.size(), 7u);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(chain[i], i);
  // LBR iiwa 7 R800: A1 ±170°, A2 ±120°, A7 ±175°; A1 176 N·m, A7 40 N·m; A1 98°/s.
  EXPECT_NEAR(m.PositionUpper()[0], 170 * M_PI / 180, 1e-5);
  EXPECT_NEAR(m.PositionLower()[1], -120 * M_PI / 180, 1e-5);
  EXPECT_NEAR(m.PositionUpper()[6], 175 * M_PI / 180, 1e-5);
  EXPECT_DOUBLE_EQ(m.EffortLimit()[0], 176);
  EXPECT_DOUBLE_EQ(m.EffortLimit()[6], 40);
  EXPECT_NEAR(m.VelocityLimit()[0], 98 * M_PI / 180, 1e-5);
  // Parents precede children.
  for (size_t i = 1; i < m.links().size(); ++i) EXPECT_LT(m.links()[i].parent, static_cast<int>(i));
  EXPECT_TRUE(m.IsInSubtree(m.LinkIndex("gripper_tool"), m.ChildLinkOfJoint("wrist_ft_joint")));
  EXPECT_FALSE(m.IsInSubtree(m.LinkIndex("iiwa_link_7"), m.ChildLinkOfJoint("wrist_ft_joint")));
}

TEST(RobotModel, AttachedBodyBecomesAFixedLinkOfTheTool) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  SpatialInertia inertia;
  inertia.mass = 0.5;
  Isometry3 X_GO = Isometry3::Identity();
  X_GO.translation() = Vector3(0, 0, 0.02);
  const RobotModel with = m.WithAttachedBody("gripper_tool", "peg", X_GO, inertia, {}, {});
  EXPECT_EQ(with.num_positions(), m.num_positions());
  EXPECT_EQ(with.links().size(), m.links().size() + 1);
  const int peg = with.LinkIndex("peg");
  EXPECT_EQ(with.links()[peg].parent, with.LinkIndex("gripper_tool"));
  EXPECT_EQ(with.ChainPositions(peg).size(), 7u);
}

void ExpectInputError(const std::string& file, const std::string& where_part, const std::string& what_part) {
  try {
    RobotModel::LoadUrdf(file);
    FAIL() << "no error for " << file;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file);
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
    EXPECT_NE(e.where().find(where_part), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(what_part), std::string::npos) << e.what();
  }
}

TEST(RobotModel, BadUrdfsNameTheFileAndElement) {
  ExpectInputError(kData + "/urdf/does_not_exist.urdf", "", "cannot open");
  ExpectInputError(kData + "/urdf/not_xml.urdf", "", "not an XML");
  ExpectInputError(kData + "/urdf/unknown_parent.urdf", "joint[@name='j1']/parent", "unknown link 'nowhere'");
  ExpectInputError(kData + "/urdf/missing_inertial.urdf", "link[@name='arm']/inertial", "no <inertial>");
  ExpectInputError(kData + "/urdf/zero_mass.urdf", "link[@name='arm']/inertial/mass", "zero");
  ExpectInputError(kData + "/urdf/bad_rotor_inertia.urdf", "transmission[@name='t1']/actuator/drake:rotor_inertia/@value",
                   "finite number >= 0");
  ExpectInputError(kData + "/urdf/bad_gear_ratio.urdf", "transmission[@name='t1']/actuator/drake:gear_ratio/@value",
                   "finite number > 0, got \"lots\"");
  ExpectInputError(kData + "/urdf/rotor_unknown_joint.urdf", "/robot/transmission", "unknown joint 'j9'");
  ExpectInputError(kData + "/urdf/bad_joint_damping.urdf", "joint[@name='j1']/dynamics/@damping", "number >= 0");
}

TEST(RobotModel, TheIiwa7sTransmissionsGiveEveryArmJointItsReflectedInertia) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  int with = 0;
  for (const Link& l : m.links()) {
    if (l.joint_name.rfind("iiwa_joint_", 0) == 0) {
      EXPECT_NEAR(l.armature, 0.0001321 * 160.0 * 160.0, 1e-12) << l.joint_name;  // rotor · ratio²
      ++with;
    } else {
      EXPECT_EQ(l.armature, 0) << l.joint_name;  // the fingers and fixed frames have none
    }
  }
  EXPECT_EQ(with, 7);
}

}  // namespace
}  // namespace kpam2
