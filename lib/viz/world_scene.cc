#include "viz/world_scene.h"

namespace kpam2::viz {
namespace {

std::shared_ptr<render::TriangleMesh> MeshOf(const Geometry& g) {
  switch (g.shape) {
    case Geometry::Shape::kBox: return std::make_shared<render::TriangleMesh>(render::MakeBoxMesh(g.size));
    case Geometry::Shape::kCylinder:
      return std::make_shared<render::TriangleMesh>(render::MakeCylinderMesh(g.radius, g.length, 32));
    case Geometry::Shape::kSphere: return std::make_shared<render::TriangleMesh>(render::MakeSphereMesh(g.radius));
    case Geometry::Shape::kMesh:
      return std::make_shared<render::TriangleMesh>(render::LoadMesh(g.mesh_path, g.mesh_scale.x()));
  }
  return nullptr;
}

}  // namespace

WorldScene::WorldScene(const sim::World& world) {
  const RobotModel& m = world.robot();
  for (size_t l = 0; l < m.links().size(); ++l) {
    const Link& link = m.links()[l];
    const auto& geoms = link.visual.empty() ? link.collision : link.visual;
    for (const Geometry& g : geoms)
      items_.push_back({static_cast<int>(l), -1, g.X_LG, MeshOf(g), g.rgba.head<3>().cast<float>()});
  }
  for (int b = 0; b < world.num_bodies(); ++b) {
    if (world.IsAttached(b)) continue;
    const sim::BodySpec& spec = world.BodySpecOf(b);
    const auto& geoms = spec.visual.empty() ? spec.collision : spec.visual;
    for (const Geometry& g : geoms) items_.push_back({-1, b, g.X_LG, MeshOf(g), g.rgba.head<3>().cast<float>()});
  }
}

render::Scene WorldScene::Calc(const sim::World& world) const {
  render::Scene scene;
  const RobotModel& m = world.robot();
  std::vector<Isometry3> X_WL(m.links().size());
  for (size_t l = 0; l < m.links().size(); ++l) X_WL[l] = world.CalcLinkPoseFromSim(static_cast<int>(l));
  for (const Item& it : items_) {
    render::RenderItem r;
    r.mesh = it.mesh.get();
    r.rgb = it.rgb;
    if (it.robot_link >= 0) {
      r.X_WM = X_WL[it.robot_link] * it.X_LG;
      r.segmentation_id = 1000 + it.robot_link;
    } else {
      r.X_WM = world.BodyPose(it.body) * it.X_LG;
      r.segmentation_id = it.body;
    }
    scene.items.push_back(r);
  }
  return scene;
}

Isometry3 DefaultWorkspaceCamera(const Vector3& p_WTarget) {
  return render::LookAt(p_WTarget + Vector3(0.9, -1.1, 0.55), p_WTarget, Vector3::UnitZ());
}

}  // namespace kpam2::viz
