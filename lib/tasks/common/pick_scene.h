// The pick's planning scene (tasks/common/pick.h): what the method perceives of the object as
// static bodies for collision checks, and the check of a joint-space segment against it.
#pragma once

#include <string>
#include <vector>

#include "common/notation.h"
#include "sim/world.h"

namespace kpam2::experiment {

// The first robot–world contact along the joint-space segment, or empty.
std::string SegmentCollision(sim::World& w, const VectorX& q0, const VectorX& q1, const std::vector<std::string>& ignore);

// The perceived object for the planning scene: a static body of small spheres, one at the mean of
// the cloud's points in each voxel (in W; ordered by voxel, so the scene is the same every run).
sim::BodySpec CloudBody(const std::vector<Vector3>& cloud_W);

// The space the perceived object may fill, for the planning scene once it is held: the upright box
// around the cloud and the cloud's shadow on the table (each point dropped to z = 0: the camera
// did not see what is below the object's visible side), turned about z with the detected
// keypoint's frame (its z when the object lies, its x when it stands). Its frame is X_WB.
sim::BodySpec CloudVolumeBody(const std::vector<Vector3>& cloud_W, const Isometry3& X_WK, Isometry3* X_WB);

}  // namespace kpam2::experiment
