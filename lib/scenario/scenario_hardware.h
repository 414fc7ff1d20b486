// The scenario's blocks about the simulator, the robot and the agents: `sim` (the engine and its
// settings), `wrist_sensor` (the force/torque sensor's noise, drift, filter and delay),
// `actuation` (the control period and the command delay) and a method's external `agent` (a
// plug-in or a process). Each records its errors with the file and JSON pointer in `r`. Internal
// to kpam2_scenario.
#pragma once

#include "scenario/json_fields.h"
#include "scenario/scenario.h"

namespace kpam2::experiment {
class TaskFormat;
}

namespace kpam2::experiment::internal {

// The "sim" block: the engine, its step and contact solve, MuJoCo's contact model.
void ReadSim(FieldReader& r, const Json& root, sim::WorldParams* sim);
void ReadWristSensor(FieldReader& r, const Json& root, FtSensorParams* sensor);
// Both periods whole multiples of `time_step_s` (the simulator's step).
void ReadActuation(FieldReader& r, const Json& root, double time_step_s, ActuationSpec* actuation);
void ReadController(FieldReader& r, const Json& root, ControllerSpec* controller);
// Each built-in method's agent parameters (MethodSpec::params): `task`'s defaults with the
// method's "params" over them.
void ReadMethodParams(FieldReader& r, const Json& root, const TaskFormat& task, std::vector<MethodSpec>* methods);
// A method's "agent" object at `ptr`; paths relative to `base_dir`, the scenario's directory.
void ReadExternalAgent(FieldReader& r, const Json& agent, const std::string& ptr, const std::string& base_dir,
                       std::optional<ExternalAgentSpec>* out);

// Defined in scenario.cc: a file path field resolved against base_dir and checked to exist, and
// the resolution alone.
void ReadScenarioFileField(FieldReader& r, const Json& j, const std::string& ptr, const std::string& key,
                           const std::string& base_dir, std::string* path);
std::string ResolveScenarioPath(const std::string& base_dir, const std::string& value);

}  // namespace kpam2::experiment::internal
