// Builds Bullet collision shapes and a btMultiBody from a RobotModel. Internal to lib/sim/.
//
// Frames: Bullet places each body at its inertial frame I (origin at the centre of mass, axes the
// principal axes). X_LI is kept per link so that URDF link frames can be recovered.
#pragma once

#include <memory>
#include <vector>

#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>

#include "common/notation.h"
#include "robot/robot_model.h"

namespace kpam2::sim {

// Owns collision shapes (Bullet's compound shapes do not own their children).
struct ShapeStore {
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  // A compound of the given primitives, each placed at X_IO * X_OG in the compound frame I.
  // Meshes are skipped (collision must be convex primitives). Returns nullptr for no geometry,
  // the bare primitive when there is one at the origin of I.
  btCollisionShape* MakeCompound(const std::vector<Geometry>& geometry, const Isometry3& X_IO);
  btCollisionShape* MakeDummy();  // a small sphere for colliders that must exist but never touch
};

// Principal inertial frame X_LI and principal moments of a spatial inertia (I in L).
void CalcPrincipalFrame(const SpatialInertia& inertia, Isometry3* X_LI, Vector3* moments);

// The multibody and its book-keeping. Links that are massless, fixed and without collision
// geometry (pure frames) are not Bullet links: bt_link[l] = -2 for them; -1 is Bullet's base.
struct BuiltMultiBody {
  std::unique_ptr<btMultiBody> body;
  std::vector<int> bt_link;           // model link → Bullet link index (-1 base, -2 absent)
  std::vector<int> model_link;        // Bullet link index → model link
  std::vector<Isometry3> X_LI;        // per model link: Bullet frame in link frame
  std::vector<bool> has_geometry;     // per model link: collider really collides
  // Reflected rotor inertia: per joint with armature, a rotor link after the model's links, on
  // the fixed base (so that its kinetic energy is ½·A·q̇², acting on that joint's acceleration
  // only), spinning about a fixed axis with moment A; the world couples its velocity to the
  // joint's with a gear constraint. (Bullet link of the joint, Bullet link of its rotor.)
  std::vector<std::pair<int, int>> rotors;
};

// armature_scale: the fraction of each joint's Link::armature the rotors get (0: no rotors).
BuiltMultiBody BuildMultiBody(const RobotModel& model, const Isometry3& X_WB, double armature_scale = 0);

}  // namespace kpam2::sim
