// The immutable robot model: a kinematic tree of links and joints loaded from URDF (urdfdom).
// Per-trial state (q, v) lives outside it. A grasped object becomes part of the model through
// WithAttachedBody (paper Sec. II-E: "the object can be regarded as part of the robot").
#pragma once

#include <string>
#include <vector>

#include "common/notation.h"

namespace kpam2 {

enum class JointType { kFixed, kRevolute, kPrismatic };

// Collision or visual geometry of a link, in the link frame L.
struct Geometry {
  enum class Shape { kBox, kCylinder, kSphere, kMesh };
  Shape shape = Shape::kBox;
  Vector3 size = Vector3::Zero();   // kBox: full side lengths (m)
  double radius = 0;                // kCylinder, kSphere (m)
  double length = 0;                // kCylinder, along the geometry's z (m)
  std::string mesh_path;            // kMesh: absolute path
  Vector3 mesh_scale = Vector3::Ones();
  Isometry3 X_LG = Isometry3::Identity();  // pose of the geometry in its link frame
  Eigen::Vector4d rgba{0.7, 0.7, 0.7, 1.0};
};

// Mass properties of a link.
struct SpatialInertia {
  double mass = 0;                       // kg
  Vector3 p_LCm = Vector3::Zero();       // centre of mass in link frame L (m)
  Matrix3 I_Cm_L = Matrix3::Zero();      // rotational inertia about Cm, expressed in L (kg·m²)
};

struct Link {
  std::string name;
  int parent = -1;            // index of the parent link; -1 for the root (base)
  // The joint from the parent to this link (unused for the root).
  std::string joint_name;
  JointType joint_type = JointType::kFixed;
  Isometry3 X_PJ = Isometry3::Identity();  // joint frame J in parent link frame P; L = J at q = 0
  Vector3 axis_J = Vector3::UnitZ();       // unit joint axis in J (= in L)
  double q_lower = 0, q_upper = 0;         // position limits (rad or m)
  double v_max = 0;                        // velocity limit (rad/s or m/s)
  double effort_max = 0;                   // torque/force limit (N·m or N)
  // Reflected rotor inertia (armature) of the joint's actuator, kg·m² (kg for prismatic): it acts
  // on this joint's own acceleration only (rotor_inertia · gear_ratio², from the URDF's
  // <transmission>, robot/urdf_transmissions.h). 0: none.
  double armature = 0;
  // The joint's own losses, from the URDF's <dynamics damping friction>: viscous damping
  // (N·m·s/rad or N·s/m) and Coulomb friction (N·m or N) of the joint and its drive. 0: none.
  double damping = 0, friction = 0;
  int q_index = -1;                        // index into q of the joint; -1 when fixed
  SpatialInertia inertia;
  std::vector<Geometry> collision;
  std::vector<Geometry> visual;
};

class RobotModel {
 public:
  // Loads a URDF. Throws InputError naming the file and the offending element when the file is
  // missing or unreadable, is not a URDF, names an unknown link, lacks an inertial or has zero
  // mass on a moving link, or uses a joint type other than fixed/revolute/continuous/prismatic.
  static RobotModel LoadUrdf(const std::string& path);

  // A copy of this model with one more link rigidly fixed to `parent_link` at X_PO.
  // Precondition: `parent_link` exists and `name` is new.
  RobotModel WithAttachedBody(const std::string& parent_link, const std::string& name,
                              const Isometry3& X_PO, const SpatialInertia& inertia,
                              std::vector<Geometry> collision, std::vector<Geometry> visual) const;

  const std::string& name() const { return name_; }
  const std::string& source() const { return source_; }
  // Links in topological order: a parent always comes before its children; 0 is the root.
  const std::vector<Link>& links() const { return links_; }
  int num_positions() const { return num_positions_; }
  // Index of the link named `name`; throws std::out_of_range when there is none.
  int LinkIndex(const std::string& name) const;
  bool HasLink(const std::string& name) const;
  // Index of the link whose parent joint is named `joint_name`; throws when there is none.
  int ChildLinkOfJoint(const std::string& joint_name) const;
  // q indices of the moving joints on the path root → `link`, root first.
  std::vector<int> ChainPositions(int link) const;
  // True when `link` is `ancestor` or lies below it.
  bool IsInSubtree(int link, int ancestor) const;
  // Position, velocity and effort limits of all moving joints, indexed by q.
  VectorX PositionLower() const;
  VectorX PositionUpper() const;
  VectorX VelocityLimit() const;
  VectorX EffortLimit() const;

 private:
  std::string name_;
  std::string source_;
  std::vector<Link> links_;
  int num_positions_ = 0;
};

// The frames and joints of the kpam2 arm that the rest of the code refers to by role.
struct ArmFrames {
  std::string tool_link = "gripper_tool";        // G, the gripper tool frame
  std::string sensor_joint = "wrist_ft_joint";   // the F/T sensor sits across this fixed joint
  std::vector<std::string> finger_joints{"gripper_left_finger_joint", "gripper_right_finger_joint"};
};

// Default arm: objects/robots/iiwa7.urdf in the source tree.
std::string DefaultRobotUrdfPath();

}  // namespace kpam2
