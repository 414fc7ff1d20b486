// The simulation's settings (the scenario's "sim" block): plain data, no Bullet, so that the
// scenario format can hold them without linking the simulator (sim/world.h uses them).
#pragma once

#include "common/notation.h"

namespace kpam2::sim {

struct WorldParams {
  double time_step_s = 1e-3;        // fixed step (s)
  int solver_iterations = 20;       // sequential-impulse iterations per step (at most)
  // Stop iterating early once the solver's squared residual falls below this (0: never).
  double solver_residual_threshold = 1e-12;
  double contact_slop_m = 2e-6;     // allowed penetration before the solver pushes back (m)
  double contact_erp = 0.2;         // error reduction of contact constraints (erp2), 0..1
  // Bullet keeps contact points from earlier steps in its manifolds (moved with the bodies, with
  // the normal they had) until they drift past a breaking threshold of about a millimetre. In a
  // 0.2 mm clearance such a stale point acts as a phantom support: a peg edge that touched the lip
  // keeps being held by it after it moved off, and jams. Off (the default), every step's contacts
  // come from the current geometry only.
  bool persistent_contacts = false;
  Vector3 gravity_W{0, 0, -9.81};   // m/s²
  // The fraction of each joint's reflected rotor inertia (RobotModel Link::armature, from the
  // URDF) the simulated arm has: 0 a featherweight arm with no motors, 1 the URDF's.
  double reflected_inertia_scale = 0;
  // The fraction of each joint's viscous damping and Coulomb friction (Link::damping, ::friction,
  // from the URDF's <dynamics>) the simulated joints have while torque-driven: 0 lossless joints,
  // 1 the URDF's. A joint in velocity or position mode is an ideal servo, losses included.
  double joint_dynamics_scale = 0;
  double robot_friction = 0.8;      // friction coefficient of robot links (gripper pads, arm)
  double friction_scale = 1.0;      // every friction coefficient (robot's, bodies') times this

  // Divergence bounds: a step that leaves them throws SimulationDiverged.
  double max_link_speed_mps = 20.0;   // any body point speed proxy: link/body COM speed (m/s)
  double max_penetration_m = 0.01;    // deepest contact penetration allowed (m)
};

}  // namespace kpam2::sim
