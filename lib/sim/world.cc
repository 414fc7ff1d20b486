#include "sim/world.h"

#include <algorithm>
#include <cmath>
#include <mutex>

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyGearConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include "common/error.h"
#include "robot/kinematics.h"
#include "sim/bullet_convert.h"
#include "sim/multibody_builder.h"

namespace kpam2::sim {
namespace {

constexpr int kOwnerRobot = 1;
constexpr int kOwnerBody = 2;
constexpr int kGroupSolid = 1;
constexpr int kGroupGhost = 2;

// Bullet multiplies the friction coefficients by default; use 2ab/(a+b) so that equal
// coefficients give that coefficient. A pure function: safe to install from any thread.
btScalar CombineFriction(const btCollisionObject* a, const btCollisionObject* b) {
  const btScalar fa = a->getFriction(), fb = b->getFriction();
  return (fa + fb) > 0 ? 2 * fa * fb / (fa + fb) : 0;
}

struct BodyState {
  BodySpec spec;
  Isometry3 X_OI = Isometry3::Identity();  // Bullet frame in O
  std::unique_ptr<btRigidBody> rigid;      // null once attached
  bool attached = false;
  int attached_link = -1;
};

}  // namespace

struct World::Impl {
  WorldParams params;
  RobotModel robot;
  Isometry3 X_WB;
  std::string sensor_joint;
  int sensor_link = -1;
  double time = 0;

  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  ShapeStore shapes;

  BuiltMultiBody mb;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  // Per q index. Motors are in the solver only while their joint is motor-driven, limit
  // constraints only while the joint is within kLimitActivation of a limit: idle constraints
  // still cost solver rows every iteration.
  std::vector<std::unique_ptr<btMultiBodyJointMotor>> motors;
  std::vector<std::unique_ptr<btMultiBodyJointLimitConstraint>> limits;
  std::vector<std::unique_ptr<btMultiBodyGearConstraint>> gears;  // joint ↔ its rotor (mb.rotors)
  std::vector<bool> motor_active, limit_active;
  VectorX applied_torque;      // per q: what addJointTorque gave the joint this step
  VectorX v_before_step;       // per q: the joint velocities before the last step
  bool stepped = false;        // a step since the state was last set
  static constexpr double kLimitActivation = 0.05;  // rad or m
  static constexpr int kRotorInnerIterations = 5;
  std::vector<int> q_bt_link;                                      // q index → Bullet link
  std::vector<BodyState> bodies;

  std::vector<JointMode> modes;
  VectorX command;
  VectorX v_max;  // joint velocity limits, by q index

  // Tool-subtree bookkeeping for the sensor.
  std::vector<int> tool_links;          // model links below the sensor, with mass
  std::vector<Vector6> tool_V_prev;     // V_WCm_W of each at the previous step
  bool have_prev = false;
  Vector6 F_S_S = Vector6::Zero();
  Vector6 contact_W = Vector6::Zero();
  double max_penetration = 0;

  Impl(const RobotModel& r, const Isometry3& X, const WorldParams& p, const std::string& sj)
      : params(p), robot(r), X_WB(X), sensor_joint(sj) {
    static std::once_flag friction_once;  // Bullet's callback is a process-wide pointer
    std::call_once(friction_once, [] { gCalculateCombinedFrictionCallback = &CombineFriction; });
    world = std::make_unique<btMultiBodyDynamicsWorld>(&dispatcher, &broadphase, &solver, &config);
    world->setGravity(ToBt(params.gravity_W));
    btContactSolverInfo& info = world->getSolverInfo();
    info.m_numIterations = params.solver_iterations;
    info.m_leastSquaresResidualThreshold = params.solver_residual_threshold;
    info.m_linearSlop = params.contact_slop_m;
    info.m_erp2 = params.contact_erp;
    info.m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;
    info.m_timeStep = params.time_step_s;
    modes.assign(robot.num_positions(), JointMode::kPosition);
    command = VectorX::Zero(robot.num_positions());
    BuildRobot(VectorX::Zero(robot.num_positions()), VectorX::Zero(robot.num_positions()));
  }

  ~Impl() {
    TearDownRobot();
    for (auto& b : bodies)
      if (b.rigid) world->removeRigidBody(b.rigid.get());
  }

  void TearDownRobot() {
    if (!mb.body) return;
    for (size_t i = 0; i < motors.size(); ++i)
      if (motor_active[i]) world->removeMultiBodyConstraint(motors[i].get());
    for (size_t i = 0; i < limits.size(); ++i)
      if (limit_active[i]) world->removeMultiBodyConstraint(limits[i].get());
    for (auto& g : gears) world->removeMultiBodyConstraint(g.get());
    for (auto& c : colliders) world->removeCollisionObject(c.get());
    world->removeMultiBody(mb.body.get());
    gears.clear();
    motors.clear();
    limits.clear();
    colliders.clear();
    mb.body.reset();
  }

  void AddCollider(int bt_link, int model_link) {
    const Link& l = robot.links()[model_link];
    auto col = std::make_unique<btMultiBodyLinkCollider>(mb.body.get(), bt_link);
    btCollisionShape* shape = shapes.MakeCompound(l.collision, mb.X_LI[model_link].inverse());
    const bool ghost = shape == nullptr;
    if (ghost) shape = shapes.MakeDummy();  // a link without a collider loses its motor
    col->setCollisionShape(shape);
    double mu = params.robot_friction;
    for (const auto& b : bodies)
      if (b.attached && b.attached_link == model_link) mu = b.spec.friction;
    col->setFriction(params.friction_scale * mu);
    col->setRestitution(0);
    // The fixed base is static: no contact rows against the table it stands on.
    if (bt_link < 0) col->setCollisionFlags(col->getCollisionFlags() | btCollisionObject::CF_STATIC_OBJECT);
    col->setUserIndex(kOwnerRobot);
    col->setUserIndex2(model_link);
    world->addCollisionObject(col.get(), ghost ? kGroupGhost : kGroupSolid, ghost ? 0 : kGroupSolid);
    if (bt_link < 0)
      mb.body->setBaseCollider(col.get());
    else
      mb.body->getLink(bt_link).m_collider = col.get();
    colliders.push_back(std::move(col));
  }

  void BuildRobot(const VectorX& q, const VectorX& v) {
    TearDownRobot();
    mb = BuildMultiBody(robot, X_WB, params.reflected_inertia_scale);
    world->addMultiBody(mb.body.get());
    // Each rotor turns with its joint: the row q̇_joint − q̇_rotor = 0 (gear ratio −1), no position
    // correction (the rotor's angle means nothing), an impulse bound far above any joint's. The
    // joint's link is the constraint's first body: its collider puts the row in the arm's island.
    for (const auto& [joint, rotor] : mb.rotors) {
      auto g = std::make_unique<btMultiBodyGearConstraint>(mb.body.get(), joint, mb.body.get(), rotor, btVector3(0, 0, 0),
                                                          btVector3(0, 0, 0), btMatrix3x3::getIdentity(),
                                                          btMatrix3x3::getIdentity());
      g->setGearRatio(-1);
      g->setErp(0);
      g->setMaxAppliedImpulse(1e6);
      world->addMultiBodyConstraint(g.get());
      gears.push_back(std::move(g));
    }
    // The gear rows couple through the arm's whole mass matrix: a few inner sweeps per iteration
    // solve them to well under 1 % (20 iterations of one sweep leave a few % on the first step).
    if (!mb.rotors.empty()) world->getSolverInfo().m_numNonContactInnerIterations = kRotorInnerIterations;
    AddCollider(-1, 0);
    for (size_t k = 0; k < mb.model_link.size(); ++k) AddCollider(static_cast<int>(k), mb.model_link[k]);
    const auto& links = robot.links();
    q_bt_link.assign(robot.num_positions(), -1);
    motors.clear();
    motors.resize(robot.num_positions());
    limits.clear();
    limits.resize(robot.num_positions());
    motor_active.assign(robot.num_positions(), false);
    limit_active.assign(robot.num_positions(), false);
    for (size_t i = 0; i < links.size(); ++i) {
      const Link& l = links[i];
      if (l.q_index < 0) continue;
      const int bt = mb.bt_link[i];
      q_bt_link[l.q_index] = bt;
      motors[l.q_index] = std::make_unique<btMultiBodyJointMotor>(mb.body.get(), bt, 0.0, 0.0);
      if (l.q_upper - l.q_lower < 1e6)
        limits[l.q_index] = std::make_unique<btMultiBodyJointLimitConstraint>(mb.body.get(), bt, l.q_lower, l.q_upper);
    }
    sensor_link = robot.ChildLinkOfJoint(sensor_joint);
    v_max = robot.VelocityLimit();
    tool_links.clear();
    for (size_t i = 0; i < links.size(); ++i)
      if (robot.IsInSubtree(static_cast<int>(i), sensor_link) && links[i].inertia.mass > 0)
        tool_links.push_back(static_cast<int>(i));
    tool_V_prev.assign(tool_links.size(), Vector6::Zero());
    have_prev = false;
    SetState(q, v);
  }

  void SetState(const VectorX& q, const VectorX& v) {
    for (int i = 0; i < robot.num_positions(); ++i) {
      mb.body->setJointPos(q_bt_link[i], q[i]);
      mb.body->setJointVel(q_bt_link[i], v[i]);
    }
    for (const auto& [joint, rotor] : mb.rotors) mb.body->setJointVel(rotor, mb.body->getJointVel(joint));
    stepped = false;
    btAlignedObjectArray<btQuaternion> w2l;
    btAlignedObjectArray<btVector3> origin;
    mb.body->forwardKinematics(w2l, origin);
    mb.body->updateCollisionObjectWorldTransforms(w2l, origin);
    have_prev = false;
  }

  VectorX Q() const {
    VectorX q(robot.num_positions());
    for (int i = 0; i < robot.num_positions(); ++i) q[i] = mb.body->getJointPos(q_bt_link[i]);
    return q;
  }
  VectorX V() const {
    VectorX v(robot.num_positions());
    for (int i = 0; i < robot.num_positions(); ++i) v[i] = mb.body->getJointVel(q_bt_link[i]);
    return v;
  }

  // The joint's damping and Coulomb friction as simulated (the URDF's, scaled).
  double Damping(const Link& l) const { return params.joint_dynamics_scale * l.damping; }
  double Friction(const Link& l) const { return params.joint_dynamics_scale * l.friction; }
  bool HasLosses(const Link& l) const { return Damping(l) > 0 || Friction(l) > 0; }

  // Puts motors and limit constraints in or out of the solver for this step.
  void UpdateActiveConstraints() {
    const auto& links = robot.links();
    for (size_t i = 0; i < links.size(); ++i) {
      const Link& l = links[i];
      if (l.q_index < 0) continue;
      const int qi = l.q_index;
      // A torque-driven joint with losses keeps its motor as the loss element (ApplyCommands).
      const bool want_motor = modes[qi] != JointMode::kTorque || HasLosses(l);
      if (want_motor != motor_active[qi]) {
        if (want_motor)
          world->addMultiBodyConstraint(motors[qi].get());
        else
          world->removeMultiBodyConstraint(motors[qi].get());
        motor_active[qi] = want_motor;
      }
      if (!limits[qi]) continue;
      const double q = mb.body->getJointPos(q_bt_link[qi]);
      const bool want_limit = q < l.q_lower + kLimitActivation || q > l.q_upper - kLimitActivation;
      if (want_limit != limit_active[qi]) {
        if (want_limit)
          world->addMultiBodyConstraint(limits[qi].get());
        else
          world->removeMultiBodyConstraint(limits[qi].get());
        limit_active[qi] = want_limit;
      }
    }
  }

  void ApplyCommands() {
    UpdateActiveConstraints();
    mb.body->clearForcesAndTorques();
    applied_torque.setZero(robot.num_positions());  // no allocation once sized
    const double dt = params.time_step_s;
    const auto& links = robot.links();
    // Motor-driven joints get the model's gravity torque as feedforward, as a robot's own joint
    // servo does; the motor constraint then only has to correct the remaining error, which the
    // iterative solver does to a far smaller residual.
    bool any_motor = false;
    for (JointMode mode : modes) any_motor |= mode != JointMode::kTorque;
    VectorX g_ff;
    if (any_motor) g_ff = CalcGravityCompensation(robot, CalcLinkPoses(robot, X_WB, Q()), params.gravity_W);
    for (size_t i = 0; i < links.size(); ++i) {
      const Link& l = links[i];
      if (l.q_index < 0) continue;
      const int qi = l.q_index;
      btMultiBodyJointMotor* motor = motors[qi].get();
      const double c = command[qi];
      switch (modes[qi]) {
        case JointMode::kTorque:
          applied_torque[qi] = std::clamp(c, -l.effort_max, l.effort_max);
          mb.body->addJointTorque(q_bt_link[qi], applied_torque[qi]);
          if (HasLosses(l)) {
            // Bullet's multibody has no joint losses (btMultiBodyLink::m_jointDamping is unused): a
            // velocity motor towards rest, its impulse bounded by Coulomb friction plus the viscous
            // term at this speed. It never does more than stop the joint: stiction, and stable
            // however light the link.
            const double v = mb.body->getJointVel(q_bt_link[qi]);
            motor->setMaxAppliedImpulse((Friction(l) + Damping(l) * std::abs(v)) * dt);
            motor->setVelocityTarget(0.0, 1.0);
          }
          break;
        case JointMode::kVelocity:
          mb.body->addJointTorque(q_bt_link[qi], g_ff[qi]);
          applied_torque[qi] = g_ff[qi];
          motor->setMaxAppliedImpulse(l.effort_max * dt);
          motor->setVelocityTarget(std::clamp(c, -l.v_max, l.v_max), 1.0);
          break;
        case JointMode::kPosition: {
          constexpr double kPositionGain = 20.0;  // 1/s: velocity per unit position error
          const double q = mb.body->getJointPos(q_bt_link[qi]);
          mb.body->addJointTorque(q_bt_link[qi], g_ff[qi]);
          applied_torque[qi] = g_ff[qi];
          motor->setMaxAppliedImpulse(l.effort_max * dt);
          motor->setVelocityTarget(std::clamp(kPositionGain * (c - q), -l.v_max, l.v_max), 1.0);
          break;
        }
      }
    }
  }

  // The last step's link-side joint torques, when asked: torque added + motor impulse, less the
  // rotor's A·q̈. A limit stop acts on the link, not through the drive: the sensor does not see it.
  VectorX SensedTorques() const {
    if (!stepped) return VectorX::Zero(robot.num_positions());
    const double dt = params.time_step_s;
    const VectorX qdd = (V() - v_before_step) / dt;
    VectorX tau = applied_torque;
    for (const Link& l : robot.links()) {
      const int qi = l.q_index;
      if (qi < 0) continue;
      if (motor_active[qi]) tau[qi] += motors[qi]->getAppliedImpulse(0) / dt;
      tau[qi] -= params.reflected_inertia_scale * l.armature * qdd[qi] * !mb.rotors.empty();
    }
    return tau;
  }

  // Spatial velocities of the tool links' centres of mass, from our kinematics and Bullet's q̇.
  std::vector<Vector6> ToolComVelocities(const std::vector<Isometry3>& X_WL, const VectorX& v) const {
    std::vector<Vector6> out;
    out.reserve(tool_links.size());
    for (int l : tool_links) {
      const Matrix6X J = CalcFrameJacobian(robot, X_WL, l, robot.links()[l].inertia.p_LCm, Matrix3::Identity());
      out.push_back(J * v);
    }
    return out;
  }

  void ProcessContactsAndSensor() {
    const double dt = params.time_step_s;
    const VectorX q = Q(), v = V();
    const std::vector<Isometry3> X_WL = CalcLinkPoses(robot, X_WB, q);
    const Isometry3& X_WS = X_WL[sensor_link];
    const Vector3 p_WS = X_WS.translation();
    Vector3 f_W = Vector3::Zero(), tau_W = Vector3::Zero();  // about S, in W
    max_penetration = 0;
    const int n = dispatcher.getNumManifolds();
    for (int m = 0; m < n; ++m) {
      const btPersistentManifold* man = dispatcher.getManifoldByIndexInternal(m);
      const btCollisionObject* a = man->getBody0();
      const btCollisionObject* b = man->getBody1();
      const bool a_tool = a->getUserIndex() == kOwnerRobot && robot.IsInSubtree(a->getUserIndex2(), sensor_link);
      const bool b_tool = b->getUserIndex() == kOwnerRobot && robot.IsInSubtree(b->getUserIndex2(), sensor_link);
      for (int j = 0; j < man->getNumContacts(); ++j) {
        const btManifoldPoint& pt = man->getContactPoint(j);
        max_penetration = std::max(max_penetration, -static_cast<double>(pt.getDistance()));
        if (a_tool == b_tool) continue;
        // Impulse applied to body 0 (a).
        const Vector3 imp_a = FromBt(pt.m_normalWorldOnB * pt.m_appliedImpulse +
                                     pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1 +
                                     pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2);
        const Vector3 f_on_tool = (a_tool ? imp_a : Vector3(-imp_a)) / dt;
        const Vector3 p = FromBt(a_tool ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB());
        f_W += f_on_tool;
        tau_W += (p - p_WS).cross(f_on_tool);
      }
    }
    contact_W = Spatial(tau_W, f_W);
    // Gravity minus inertial forces of each tool link.
    const std::vector<Vector6> V_now = ToolComVelocities(X_WL, v);
    for (size_t k = 0; k < tool_links.size(); ++k) {
      const Link& l = robot.links()[tool_links[k]];
      const Vector3 p_WCm = X_WL[tool_links[k]] * l.inertia.p_LCm;
      const Matrix3 R = X_WL[tool_links[k]].linear();
      const Matrix3 I_W = R * l.inertia.I_Cm_L * R.transpose();
      Vector6 A = Vector6::Zero();
      if (have_prev) A = (V_now[k] - tool_V_prev[k]) / dt;
      const Vector3 w = Angular(V_now[k]);
      const Vector3 f = l.inertia.mass * (params.gravity_W - Linear(A));
      f_W += f;
      tau_W += (p_WCm - p_WS).cross(f) - (I_W * Angular(A) + w.cross(I_W * w));
    }
    tool_V_prev = V_now;
    have_prev = true;
    const Matrix3 R_SW = X_WS.linear().transpose();
    F_S_S = Spatial(R_SW * tau_W, R_SW * f_W);
  }

  void CheckDivergence() const {
    const VectorX q = Q(), v = V();
    if (!q.allFinite() || !v.allFinite())
      throw SimulationDiverged(DivergenceReason::kNotFinite, "robot state is not finite");
    for (int i = 0; i < v.size(); ++i)
      if (std::abs(v[i]) > 10 * v_max[i] + 1.0)
        throw SimulationDiverged(DivergenceReason::kSpeed, "joint " + std::to_string(i) + " velocity exploded");
    for (const auto& b : bodies) {
      if (!b.rigid) continue;
      const Vector3 vel = FromBt(b.rigid->getLinearVelocity());
      const Vector3 p = FromBt(b.rigid->getWorldTransform().getOrigin());
      if (!vel.allFinite() || !p.allFinite())
        throw SimulationDiverged(DivergenceReason::kNotFinite, "body " + b.spec.name + " state is not finite");
      if (vel.norm() > params.max_link_speed_mps)
        throw SimulationDiverged(DivergenceReason::kSpeed, "body " + b.spec.name + " speed exploded");
    }
    if (max_penetration > params.max_penetration_m)
      throw SimulationDiverged(DivergenceReason::kPenetration,
                               "interpenetration " + std::to_string(max_penetration * 1e3) + " mm");
  }
};

World::World(const RobotModel& robot, const Isometry3& X_WB, const WorldParams& params, const std::string& sensor_joint)
    : impl_(std::make_unique<Impl>(robot, X_WB, params, sensor_joint)) {}

World::~World() = default;

int World::AddBody(const BodySpec& spec) {
  Impl& s = *impl_;
  BodyState b;
  b.spec = spec;
  const double mass = spec.inertia.mass;
  Vector3 moments = Vector3::Zero();
  if (mass > 0)
    CalcPrincipalFrame(spec.inertia, &b.X_OI, &moments);
  else if (spec.collision.size() == 1)
    b.X_OI = spec.collision[0].X_LG;  // static: place Bullet's frame on the single primitive
  btCollisionShape* shape = s.shapes.MakeCompound(spec.collision, b.X_OI.inverse());
  if (!shape) throw std::invalid_argument("body " + spec.name + " has no collision geometry");
  btRigidBody::btRigidBodyConstructionInfo ci(mass, nullptr, shape, ToBt(moments));
  ci.m_startWorldTransform = ToBt(spec.X_WO * b.X_OI);
  ci.m_friction = s.params.friction_scale * spec.friction;
  ci.m_restitution = 0;
  ci.m_linearDamping = 0;
  ci.m_angularDamping = 0;
  b.rigid = std::make_unique<btRigidBody>(ci);
  b.rigid->setActivationState(DISABLE_DEACTIVATION);
  b.rigid->setUserIndex(kOwnerBody);
  b.rigid->setUserIndex2(static_cast<int>(s.bodies.size()));
  s.world->addRigidBody(b.rigid.get(), kGroupSolid, kGroupSolid);
  s.bodies.push_back(std::move(b));
  return static_cast<int>(s.bodies.size()) - 1;
}

void World::AttachBody(int body, const std::string& parent_link, const Isometry3& X_PO) {
  Impl& s = *impl_;
  BodyState& b = s.bodies.at(body);
  KPAM2_DEMAND(!b.attached, "body attached twice: " + b.spec.name);
  const VectorX q = s.Q(), v = s.V();
  s.world->removeRigidBody(b.rigid.get());
  b.rigid.reset();
  s.robot = s.robot.WithAttachedBody(parent_link, b.spec.name, X_PO, b.spec.inertia, b.spec.collision, b.spec.visual);
  b.attached = true;
  b.attached_link = s.robot.LinkIndex(b.spec.name);
  s.BuildRobot(q, v);
}

const RobotModel& World::robot() const { return impl_->robot; }
const Isometry3& World::X_WB() const { return impl_->X_WB; }
const WorldParams& World::params() const { return impl_->params; }

void World::SetRobotState(const VectorX& q, const VectorX& v) {
  KPAM2_DEMAND(q.size() == impl_->robot.num_positions() && v.size() == q.size(), "state size");
  impl_->SetState(q, v);
}

void World::SetJointModes(const std::vector<JointMode>& modes) {
  KPAM2_DEMAND(static_cast<int>(modes.size()) == impl_->robot.num_positions(), "modes size");
  impl_->modes = modes;
}

void World::SetJointCommand(const VectorX& command) {
  KPAM2_DEMAND(command.size() == impl_->robot.num_positions(), "command size");
  impl_->command = command;
}

void World::SetBodyPose(int body, const Isometry3& X_WO) {
  BodyState& b = impl_->bodies.at(body);
  KPAM2_DEMAND(b.rigid != nullptr, "cannot place an attached body");
  b.rigid->setWorldTransform(ToBt(X_WO * b.X_OI));
  b.rigid->setLinearVelocity(btVector3(0, 0, 0));
  b.rigid->setAngularVelocity(btVector3(0, 0, 0));
}

void World::Step() {
  Impl& s = *impl_;
  s.v_before_step.resize(s.robot.num_positions());  // no allocation once sized
  for (int i = 0; i < s.robot.num_positions(); ++i) s.v_before_step[i] = s.mb.body->getJointVel(s.q_bt_link[i]);
  s.ApplyCommands();
  if (!s.params.persistent_contacts) {
    btDispatcher& dispatcher = *s.world->getDispatcher();
    for (int m = 0; m < dispatcher.getNumManifolds(); ++m) dispatcher.getManifoldByIndexInternal(m)->clearManifold();
  }
  s.world->stepSimulation(s.params.time_step_s, 0, s.params.time_step_s);
  s.time += s.params.time_step_s;
  s.stepped = true;
  s.ProcessContactsAndSensor();
  s.CheckDivergence();
}

double World::time_s() const { return impl_->time; }
VectorX World::JointTorquesSensed() const { return impl_->SensedTorques(); }
VectorX World::q() const { return impl_->Q(); }
VectorX World::v() const { return impl_->V(); }

Isometry3 World::CalcLinkPoseFromSim(int link) const {
  const Impl& s = *impl_;
  const auto& links = s.robot.links();
  const int bt = s.mb.bt_link.at(link);
  if (bt == -2) {  // a pure frame: its parent's pose times the fixed joint
    return CalcLinkPoseFromSim(links[link].parent) * links[link].X_PJ;
  }
  const btTransform X_WI = bt == -1 ? s.mb.body->getBaseWorldTransform() : s.mb.body->getLink(bt).m_cachedWorldTransform;
  return FromBt(X_WI) * s.mb.X_LI[link].inverse();
}

Isometry3 World::BodyPose(int body) const {
  const Impl& s = *impl_;
  const BodyState& b = s.bodies.at(body);
  if (b.attached) return CalcLinkPoseFromSim(b.attached_link);
  return FromBt(b.rigid->getWorldTransform()) * b.X_OI.inverse();
}

Vector6 World::BodyVelocity(int body) const {
  const BodyState& b = impl_->bodies.at(body);
  if (b.attached) {
    const auto X_WL = CalcLinkPoses(impl_->robot, impl_->X_WB, impl_->Q());
    return CalcFrameJacobian(impl_->robot, X_WL, b.attached_link, Vector3::Zero(), Matrix3::Identity()) * impl_->V();
  }
  const Vector3 w = FromBt(b.rigid->getAngularVelocity());
  const Vector3 v_com = FromBt(b.rigid->getLinearVelocity());
  const Vector3 p_W_com_to_origin = BodyPose(body).translation() - FromBt(b.rigid->getWorldTransform().getOrigin());
  return Spatial(w, v_com + w.cross(p_W_com_to_origin));
}

const std::string& World::BodyName(int body) const { return impl_->bodies.at(body).spec.name; }
const BodySpec& World::BodySpecOf(int body) const { return impl_->bodies.at(body).spec; }
int World::num_bodies() const { return static_cast<int>(impl_->bodies.size()); }
bool World::IsAttached(int body) const { return impl_->bodies.at(body).attached; }
Vector6 World::CalcSensorWrench() const { return impl_->F_S_S; }
Vector6 World::tool_contact_wrench_W() const { return impl_->contact_W; }
int World::sensor_link() const { return impl_->sensor_link; }
double World::last_max_penetration_m() const { return impl_->max_penetration; }

std::vector<Contact> World::RobotCollisions(const VectorX& q, double clearance_m, const std::vector<std::string>& ignore) {
  Impl& s = *impl_;
  const VectorX q0 = s.Q(), v0 = s.V();
  s.SetState(q, VectorX::Zero(q.size()));
  btDispatcher& dispatcher = *s.world->getDispatcher();
  for (int m = 0; m < dispatcher.getNumManifolds(); ++m) dispatcher.getManifoldByIndexInternal(m)->clearManifold();
  s.world->performDiscreteCollisionDetection();
  std::vector<Contact> out;
  for (const Contact& c : Contacts()) {
    const bool a_robot = s.robot.HasLink(c.body_a), b_robot = s.robot.HasLink(c.body_b);
    if (a_robot == b_robot || c.distance_m >= clearance_m) continue;
    Contact r = c;
    if (b_robot) std::swap(r.body_a, r.body_b);
    // Links that no joint moves (the base on its table) touch what they stand on by design.
    bool moves = false;
    for (int l = s.robot.LinkIndex(r.body_a); l >= 0 && !moves; l = s.robot.links()[l].parent)
      moves = s.robot.links()[l].q_index >= 0;
    if (!moves) continue;
    if (std::find(ignore.begin(), ignore.end(), r.body_b) != ignore.end()) continue;
    out.push_back(r);
  }
  for (int m = 0; m < dispatcher.getNumManifolds(); ++m) dispatcher.getManifoldByIndexInternal(m)->clearManifold();
  s.SetState(q0, v0);
  return out;
}

std::vector<Contact> World::Contacts() const {
  const Impl& s = *impl_;
  auto name_of = [&](const btCollisionObject* o) -> std::string {
    if (o->getUserIndex() == kOwnerRobot) return s.robot.links()[o->getUserIndex2()].name;
    return s.bodies[o->getUserIndex2()].spec.name;
  };
  std::vector<Contact> out;
  const int n = s.dispatcher.getNumManifolds();
  for (int m = 0; m < n; ++m) {
    const btPersistentManifold* man = s.dispatcher.getManifoldByIndexInternal(m);
    for (int j = 0; j < man->getNumContacts(); ++j) {
      const btManifoldPoint& pt = man->getContactPoint(j);
      Contact c;
      c.body_a = name_of(man->getBody0());
      c.body_b = name_of(man->getBody1());
      c.p_W = FromBt(pt.getPositionWorldOnB());
      c.n_W = FromBt(pt.m_normalWorldOnB);
      c.distance_m = pt.getDistance();
      c.normal_force_N = pt.m_appliedImpulse / s.params.time_step_s;
      out.push_back(c);
    }
  }
  return out;
}

}  // namespace kpam2::sim
