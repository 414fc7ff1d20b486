// Pieces shared by the tasks' trial lifecycles (peg_hole_task.cc, wiping_task.cc): the table,
// object instances as simulation bodies, and payload identification from the wrist sensor.
// Internal to kpam2_experiment.
#pragma once

#include "objects/object_instance.h"
#include "robot/robot_model.h"
#include "sim/world.h"

namespace kpam2::experiment {

constexpr double kTableThickness = 0.04;  // the table's top at z = 0 in W (m)

// The table: a static slab whose top is W's z = 0 plane, named "table".
sim::BodySpec TableBody();

// An object instance as a body at X_WO (its collision boxes coloured like its render mesh).
sim::BodySpec FromInstance(const objects::ObjectInstance& o, const Isometry3& X_WO);

// The robot model plus a payload identified from the wrist reading at rest F_rest_S ([τ; f] the
// tool side exerts on the sensor, in S): mass from |f|, centre of mass across the gravity direction
// from τ = r × f; along the tool axis (unobservable from one pose) it is placed halfway to the
// perceived keypoint X_GK_est. g: gravity's magnitude (m/s²).
RobotModel IdentifyPayload(const RobotModel& robot, const VectorX& q, const Vector6& F_rest_S, const Isometry3& X_GK_est,
                           double g);

}  // namespace kpam2::experiment
