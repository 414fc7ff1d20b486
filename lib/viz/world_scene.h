// Turns a simulated World into a render Scene: the arm's visual geometry (with attached bodies)
// and every free or static body, at the poses Bullet has them. Meshes are built once.
#pragma once

#include <memory>
#include <vector>

#include "render/renderer.h"
#include "sim/world.h"

namespace kpam2::viz {

// The segmentation ids of a WorldScene's render items, defined here and nowhere else: a free or
// static body's pixels read its body id, a robot link's (with whatever is attached to it)
// 1000 + its link index. Body ids stay below 1000.
constexpr int kRobotLinkSegmentIdBase = 1000;
constexpr int BodySegmentId(int body) { return body; }
constexpr int RobotLinkSegmentId(int link) { return kRobotLinkSegmentIdBase + link; }

class WorldScene {
 public:
  // Builds meshes for everything in `world` now. Bodies added or attached later need a new one.
  // A body named "table" is split into its top (the drop shadows' receiver, see
  // render::PhotoStyle) and its sides, drawn darker so that its edge reads as an edge.
  explicit WorldScene(const sim::World& world);
  // The scene at the world's current state. Segmentation ids: RobotLinkSegmentId(link) for robot
  // links, BodySegmentId(body) for bodies. Materials: painted metal for the arm, satin
  // plastic/metal for the objects, matte wood for the table.
  render::Scene Calc(const sim::World& world) const;
  // Height in W (metres) of the table's top, where shadows fall; 0 without a table.
  double table_top_z_W() const { return table_top_z_W_; }

 private:
  struct Item {
    int robot_link = -1;   // ≥ 0: a robot link's geometry
    int body = -1;         // ≥ 0: a free/static body's geometry
    Isometry3 X_LG;        // geometry in its link/body frame
    std::shared_ptr<render::TriangleMesh> mesh;
    Eigen::Vector3f rgb;
    float specular = 0.3f;
    float shininess = 32;
    bool shadow_receiver = false;
    bool casts_shadow = true;
  };
  std::vector<Item> items_;
  double table_top_z_W_ = 0;
};

// A camera that sees the arm's workspace in front of the base from the front-left, lab style.
Isometry3 DefaultWorkspaceCamera(const Vector3& p_WTarget);

}  // namespace kpam2::viz
