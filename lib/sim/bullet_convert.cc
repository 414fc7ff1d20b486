#include "sim/bullet_convert.h"

#include <BulletCollision/CollisionShapes/btBoxShape.h>

namespace kpam2::sim {

btQuaternion ToBt(const Quaternion& q) { return btQuaternion(q.x(), q.y(), q.z(), q.w()); }
Quaternion FromBt(const btQuaternion& q) { return Quaternion(q.w(), q.x(), q.y(), q.z()); }

btTransform ToBt(const Isometry3& X) {
  return btTransform(ToBt(Quaternion(X.linear()).normalized()), ToBt(Vector3(X.translation())));
}

Isometry3 FromBt(const btTransform& X) {
  Isometry3 out = Isometry3::Identity();
  const btMatrix3x3& R = X.getBasis();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out.linear()(i, j) = R[i][j];
  out.translation() = FromBt(X.getOrigin());
  return out;
}

int LinkedBulletScalarBytes() {
  // A box of half extents (1, 2, 3) with margin 0: the library computes its AABB. If the library
  // were float while the header says double, the returned doubles would be garbage.
  btBoxShape box(btVector3(1, 2, 3));
  box.setMargin(0);
  btVector3 lo, hi;
  btTransform I;
  I.setIdentity();
  I.setOrigin(btVector3(0.1, 0.2, 0.3));
  box.getAabb(I, lo, hi);
  const bool ok = lo.x() == btScalar(0.1) - 1 && hi.y() == btScalar(0.2) + 2 && hi.z() == btScalar(0.3) + 3;
  return ok ? static_cast<int>(sizeof(btScalar)) : -1;
}

}  // namespace kpam2::sim
