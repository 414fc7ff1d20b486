// The scenario's `start` block (the pick from the table, with its camera views) and the check
// across `start` and the task (scenario.cc reads the rest; the tasks read their own blocks).
// Each records its errors with the file and JSON pointer in `r`.
// Internal to kpam2_scenario.
#pragma once

#include <string>
#include <vector>

#include "scenario/json_fields.h"
#include "scenario/scenario.h"
#include "scenario/task_format.h"

namespace kpam2::experiment::internal {

// Bounds shared by the scenario's readers.
inline const Bounds kPlacementMm{-2000, 2000};
inline const Bounds kYawDeg{-180, 180};
inline const Bounds kPositionSigmaMm{0, 50};
inline const Bounds kOrientationSigmaDeg{0, 45};

// `views` of a camera block at `ptr` (1 to 8 {azimuth_deg, elevation_deg}); absent: unchanged.
void ReadViews(FieldReader& r, const Json& camera, const std::string& ptr, std::vector<CameraView>* views);
void ReadStart(FieldReader& r, const Json& root, StartSpec* start);
// "lying" only for a task whose objects can lie (TaskFormat::objects_can_lie), and then with the
// oracle detector.
void CheckStartFaces(FieldReader& r, const TaskFormats& tasks, const std::string& task, const StartSpec& start);

}  // namespace kpam2::experiment::internal
