// Object instances of a category (paper Sec. II-A, Fig. 1 top row, Fig. 3): a collision model of
// convex primitives, a render mesh, mass properties and oriented keypoints in the object frame O.
// Model data: immutable once generated or loaded.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "common/notation.h"
#include "robot/robot_model.h"

namespace kpam2::objects {

struct ObjectInstance {
  std::string name;
  std::string category;                      // "peg", "hole", …
  std::vector<Geometry> collision;           // convex primitives (boxes) in O
  std::string render_mesh_path;              // OBJ (or any assimp format) in O, metres; may be empty
  Eigen::Vector4d rgba{0.8, 0.8, 0.8, 1.0};  // render colour
  SpatialInertia inertia;                    // mass 0 for fixtures
  // Oriented keypoints by name: X_OK, the pose of keypoint K in O. (Not named X_OK: that is a
  // POSIX macro from <unistd.h>.)
  std::map<std::string, Isometry3> keypoints;
  // Where a parallel-jaw gripper holds it (pegs): the nominal tool frame G in O, z the approach
  // direction (from the gripper into the handle), x the closing direction of the fingers.
  Isometry3 X_OG_nominal = Isometry3::Identity();
  double grasp_width_m = 0;                  // opening across the fingers at the grasp
  // Pegs: the insertable cross-section, a convex polygon in O's xy plane, counter-clockwise (m);
  // the hole generator builds its opening from it.
  std::vector<Eigen::Vector2d> section_xy;
  std::map<std::string, double> parameters;  // what generated it, SI units, for the records
};

// Keypoint annotation files (JSON):
//   {"object": "peg_square_20", "frame": "O",
//    "keypoints": {"peg_end": {"position_m": [x, y, z], "quaternion_wxyz": [w, x, y, z]}}}
// Throws InputError naming the file and JSON pointer on a malformed file.
std::map<std::string, Isometry3> LoadKeypointFile(const std::string& path);
void WriteKeypointFile(const std::string& object_name, const std::map<std::string, Isometry3>& keypoints,
                       const std::string& path);

}  // namespace kpam2::objects
