// The one place where Bullet and Eigen types meet (quaternion order, btScalar precision).
// Internal to lib/sim/.
#pragma once

#include <LinearMath/btTransform.h>

#include "common/notation.h"

namespace kpam2::sim {

static_assert(sizeof(btScalar) == sizeof(double),
              "kpam2 must be built against Bullet's double-precision build (bullet-float64)");

inline btVector3 ToBt(const Vector3& v) { return btVector3(v.x(), v.y(), v.z()); }
inline Vector3 FromBt(const btVector3& v) { return Vector3(v.x(), v.y(), v.z()); }
// Eigen stores (x, y, z, w) but constructs from (w, x, y, z); Bullet constructs from (x, y, z, w).
btQuaternion ToBt(const Quaternion& q);
Quaternion FromBt(const btQuaternion& q);
btTransform ToBt(const Isometry3& X);
Isometry3 FromBt(const btTransform& X);

// Width of btScalar in the Bullet library actually linked (not the header): 8 for float64.
// Measured through library behaviour, so a header/library precision mismatch shows up.
int LinkedBulletScalarBytes();

}  // namespace kpam2::sim
