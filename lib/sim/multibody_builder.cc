#include "sim/multibody_builder.h"

#include <algorithm>

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <Eigen/Eigenvalues>

#include "common/error.h"
#include "sim/bullet_convert.h"

namespace kpam2::sim {

btCollisionShape* ShapeStore::MakeCompound(const std::vector<Geometry>& geometry, const Isometry3& X_IO) {
  // The AABB tree lets compound–compound contact (a many-box peg in a ring of wall boxes) test
  // only the child pairs whose boxes overlap, instead of all of them.
  auto compound = std::make_unique<btCompoundShape>(/*enableDynamicAabbTree=*/true);
  int n = 0;
  for (const Geometry& g : geometry) {
    std::unique_ptr<btCollisionShape> shape;
    switch (g.shape) {
      case Geometry::Shape::kBox: {
        const Vector3 h = 0.5 * g.size;
        auto box = std::make_unique<btBoxShape>(ToBt(h));
        // Box-box contact is exact (btBoxBoxDetector); the margin only matters against other
        // convex shapes. Keep it well below the smallest half extent.
        box->setMargin(std::min(5e-4, 0.1 * h.minCoeff()));
        shape = std::move(box);
        break;
      }
      case Geometry::Shape::kCylinder: {
        auto cyl = std::make_unique<btCylinderShapeZ>(btVector3(g.radius, g.radius, 0.5 * g.length));
        cyl->setMargin(std::min(5e-4, 0.1 * std::min(g.radius, 0.5 * g.length)));
        shape = std::move(cyl);
        break;
      }
      case Geometry::Shape::kSphere:
        shape = std::make_unique<btSphereShape>(g.radius);
        break;
      case Geometry::Shape::kMesh:
        continue;
    }
    compound->addChildShape(ToBt(X_IO * g.X_LG), shape.get());
    shapes.push_back(std::move(shape));
    ++n;
  }
  if (n == 0) return nullptr;
  // A single primitive at the compound's origin goes in bare: Bullet then uses its dedicated
  // pair algorithms (box-box contact manifolds) instead of the compound path.
  if (n == 1 && (X_IO * geometry[0].X_LG).matrix().isApprox(Eigen::Matrix4d::Identity(), 1e-12))
    return shapes.back().get();
  btCompoundShape* out = compound.get();
  shapes.push_back(std::move(compound));
  return out;
}

btCollisionShape* ShapeStore::MakeDummy() {
  shapes.push_back(std::make_unique<btSphereShape>(1e-3));
  return shapes.back().get();
}

void CalcPrincipalFrame(const SpatialInertia& inertia, Isometry3* X_LI, Vector3* moments) {
  *X_LI = Isometry3::Identity();
  X_LI->translation() = inertia.p_LCm;
  const Matrix3& I = inertia.I_Cm_L;
  const double off = std::abs(I(0, 1)) + std::abs(I(0, 2)) + std::abs(I(1, 2));
  if (off <= 1e-12 * std::max(1e-12, I.trace())) {
    *moments = I.diagonal();
    return;
  }
  Eigen::SelfAdjointEigenSolver<Matrix3> eig(I);
  Matrix3 R = eig.eigenvectors();
  if (R.determinant() < 0) R.col(2) *= -1;
  X_LI->linear() = R;
  *moments = eig.eigenvalues();
}

namespace {
// Mass and moments Bullet gets for a link; massless links that must exist get a token mass.
void BulletMass(const Link& link, double* mass, Vector3* moments, Isometry3* X_LI) {
  CalcPrincipalFrame(link.inertia, X_LI, moments);
  *mass = link.inertia.mass;
  if (*mass <= 0) {
    *mass = 1e-4;
    *moments = Vector3::Constant(1e-8);
  }
  *moments = moments->cwiseMax(1e-9);
}
}  // namespace

BuiltMultiBody BuildMultiBody(const RobotModel& model, const Isometry3& X_WB, double armature_scale) {
  const auto& links = model.links();
  BuiltMultiBody out;
  out.bt_link.assign(links.size(), -2);
  out.X_LI.assign(links.size(), Isometry3::Identity());
  out.has_geometry.assign(links.size(), false);
  // Which links become Bullet links.
  std::vector<int> included;
  for (size_t i = 1; i < links.size(); ++i) {
    const Link& l = links[i];
    bool has_children = false;
    for (size_t j = i + 1; j < links.size(); ++j) has_children |= links[j].parent == static_cast<int>(i);
    const bool frame_only = l.joint_type == JointType::kFixed && l.inertia.mass <= 0 && l.collision.empty() && !has_children;
    if (!frame_only) included.push_back(static_cast<int>(i));
  }
  // Parents of included links must be included (a massless frame with children is kept).
  out.bt_link[0] = -1;
  for (size_t k = 0; k < included.size(); ++k) out.bt_link[included[k]] = static_cast<int>(k);
  out.model_link = included;
  std::vector<std::pair<int, double>> rotor_of;  // (Bullet link of the joint, reflected inertia)
  for (size_t k = 0; k < included.size(); ++k) {
    const Link& l = links[included[k]];
    const double A = armature_scale * l.armature;
    if (l.joint_type != JointType::kFixed && A > 0) rotor_of.emplace_back(static_cast<int>(k), A);
  }

  double base_mass;
  Vector3 base_moments;
  BulletMass(links[0], &base_mass, &base_moments, &out.X_LI[0]);
  out.body = std::make_unique<btMultiBody>(static_cast<int>(included.size() + rotor_of.size()), base_mass,
                                           ToBt(base_moments),
                                           /*fixedBase=*/true, /*canSleep=*/false);
  out.body->setBaseWorldTransform(ToBt(X_WB * out.X_LI[0]));
  for (size_t k = 0; k < included.size(); ++k) {
    const int li = included[k];
    const Link& l = links[li];
    const int parent_bt = out.bt_link[l.parent];
    KPAM2_DEMAND(parent_bt >= -1, "parent of a Bullet link is not in Bullet: " + l.name);
    double mass;
    Vector3 moments;
    BulletMass(l, &mass, &moments, &out.X_LI[li]);
    const Isometry3& X_PIp = out.X_LI[l.parent];
    const Isometry3& X_LIc = out.X_LI[li];
    const Matrix3 R_PbCb = X_PIp.linear().transpose() * l.X_PJ.linear() * X_LIc.linear();
    const btQuaternion rot_parent_to_this = ToBt(Quaternion(Matrix3(R_PbCb.transpose())).normalized());
    const Vector3 parent_com_to_pivot = X_PIp.inverse() * Vector3(l.X_PJ.translation());
    const Vector3 pivot_to_com = X_LIc.linear().transpose() * X_LIc.translation();
    const Vector3 axis = X_LIc.linear().transpose() * l.axis_J;
    switch (l.joint_type) {
      case JointType::kFixed:
        out.body->setupFixed(static_cast<int>(k), mass, ToBt(moments), parent_bt, rot_parent_to_this,
                             ToBt(parent_com_to_pivot), ToBt(pivot_to_com));
        break;
      case JointType::kRevolute:
        out.body->setupRevolute(static_cast<int>(k), mass, ToBt(moments), parent_bt, rot_parent_to_this, ToBt(axis),
                                ToBt(parent_com_to_pivot), ToBt(pivot_to_com), /*disableParentCollision=*/true);
        break;
      case JointType::kPrismatic:
        out.body->setupPrismatic(static_cast<int>(k), mass, ToBt(moments), parent_bt, rot_parent_to_this, ToBt(axis),
                                 ToBt(parent_com_to_pivot), ToBt(pivot_to_com), /*disableParentCollision=*/true);
        break;
    }
    out.has_geometry[li] = !l.collision.empty();
  }
  out.has_geometry[0] = !links[0].collision.empty();
  // The rotors: on the base, at its centre of mass, about its z (a fixed axis: the base does not
  // move), a token mass and the reflected inertia about every axis (only the spin axis counts).
  for (size_t r = 0; r < rotor_of.size(); ++r) {
    const int k = static_cast<int>(included.size() + r);
    const double A = rotor_of[r].second;
    const Link& joint_link = links[included[rotor_of[r].first]];
    if (joint_link.joint_type == JointType::kRevolute) {
      out.body->setupRevolute(k, 1e-4, btVector3(A, A, A), -1, btQuaternion::getIdentity(), btVector3(0, 0, 1),
                              btVector3(0, 0, 0), btVector3(0, 0, 0), /*disableParentCollision=*/true);
    } else {  // a prismatic joint's "rotor" is a slider of mass A
      out.body->setupPrismatic(k, A, btVector3(1e-9, 1e-9, 1e-9), -1, btQuaternion::getIdentity(), btVector3(0, 0, 1),
                               btVector3(0, 0, 0), btVector3(0, 0, 0), /*disableParentCollision=*/true);
    }
    out.rotors.emplace_back(rotor_of[r].first, k);
  }
  out.body->finalizeMultiDof();
  out.body->setLinearDamping(0);
  out.body->setAngularDamping(0);
  out.body->setUseGyroTerm(true);
  out.body->setHasSelfCollision(false);
  return out;
}

}  // namespace kpam2::sim
