// The reflected rotor inertia of each joint, from a URDF's <transmission> elements in the form
// Drake's models use (so that a third party's URDF carries it):
//   <transmission name="…"><joint name="JOINT"/><actuator name="…">
//     <drake:rotor_inertia value="kg·m²"/> <drake:gear_ratio value="N"/> </actuator></transmission>
// The joint's armature is rotor_inertia · N² (N defaults to 1). Internal to RobotModel::LoadUrdf.
#pragma once

#include <map>
#include <string>

namespace kpam2::internal {

// Joint name → reflected inertia (kg·m², or kg for a prismatic joint). Throws InputError naming
// `path` and the element for a value that is not a finite number ≥ 0 (a gear ratio: > 0), or a
// transmission without a <joint name>. Transmissions without drake:rotor_inertia are skipped.
std::map<std::string, double> ReadReflectedInertia(const std::string& path, const std::string& xml);

}  // namespace kpam2::internal
