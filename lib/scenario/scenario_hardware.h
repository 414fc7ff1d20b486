// The scenario's blocks about the robot's hardware: `wrist_sensor` (the force/torque sensor's
// noise, drift, filter and delay) and `actuation` (the control period and the command delay).
// Each records its errors with the file and JSON pointer in `r`. Internal to kpam2_scenario.
#pragma once

#include "scenario/json_fields.h"
#include "scenario/scenario.h"

namespace kpam2::experiment::internal {

void ReadWristSensor(FieldReader& r, const Json& root, FtSensorParams* sensor);
// Both periods whole multiples of `time_step_s` (the simulator's step).
void ReadActuation(FieldReader& r, const Json& root, double time_step_s, ActuationSpec* actuation);

}  // namespace kpam2::experiment::internal
