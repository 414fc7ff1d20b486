#include "viz/world_scene.h"

#include "common/error.h"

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

// The triangles of `mesh` whose normal, turned by R_WM, points up (`up`) or not (!up). The part
// keeps the mesh's `closed`, so that the two parts together rasterise exactly the triangles the
// whole would (the depth camera's images do not change).
std::shared_ptr<render::TriangleMesh> FacingUp(const render::TriangleMesh& mesh, const Eigen::Matrix3d& R_WM, bool up) {
  auto part = std::make_shared<render::TriangleMesh>();
  part->closed = mesh.closed;
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const uint32_t* tri = &mesh.indices[t];
    const Eigen::Vector3f n_M = (mesh.vertices[tri[1]] - mesh.vertices[tri[0]]).cross(mesh.vertices[tri[2]] - mesh.vertices[tri[0]]);
    const bool is_up = (R_WM * n_M.cast<double>().normalized()).z() > 0.99;
    if (is_up != up) continue;
    for (int i = 0; i < 3; ++i) {
      part->indices.push_back(static_cast<uint32_t>(part->vertices.size()));
      part->vertices.push_back(mesh.vertices[tri[i]]);
      part->normals.push_back(mesh.normals[tri[i]]);
    }
  }
  return part;
}

}  // namespace

WorldScene::WorldScene(const sim::World& world) {
  KPAM2_DEMAND(world.num_bodies() <= kRobotLinkSegmentIdBase, "more bodies than segmentation ids below the robot's");
  const RobotModel& m = world.robot();
  for (size_t l = 0; l < m.links().size(); ++l) {
    const Link& link = m.links()[l];
    const auto& geoms = link.visual.empty() ? link.collision : link.visual;
    for (const Geometry& g : geoms) {
      // Painted metal, a little glossier than the objects.
      items_.push_back({static_cast<int>(l), -1, g.X_LG, MeshOf(g), g.rgba.head<3>().cast<float>(), 0.45f, 48});
    }
  }
  for (int b = 0; b < world.num_bodies(); ++b) {
    if (world.IsAttached(b)) continue;
    const sim::BodySpec& spec = world.BodySpecOf(b);
    const auto& geoms = spec.visual.empty() ? spec.collision : spec.visual;
    const bool table = world.BodyName(b) == "table";
    for (const Geometry& g : geoms) {
      const Eigen::Vector3f rgb = g.rgba.head<3>().cast<float>();
      if (!table) {
        items_.push_back({-1, b, g.X_LG, MeshOf(g), rgb, 0.35f, 40});
        continue;
      }
      // Matte wood: the top receives the shadows, the sides are the darker edge.
      const std::shared_ptr<render::TriangleMesh> mesh = MeshOf(g);
      const Isometry3 X_WG = world.BodyPose(b) * g.X_LG;
      items_.push_back({-1, b, g.X_LG, FacingUp(*mesh, X_WG.linear(), true), rgb, 0.06f, 8, true});
      items_.push_back({-1, b, g.X_LG, FacingUp(*mesh, X_WG.linear(), false), 0.62f * rgb, 0.06f, 8, false, false});
      for (const Eigen::Vector3f& p_GV : mesh->vertices) table_top_z_W_ = std::max(table_top_z_W_, (X_WG * p_GV.cast<double>()).z());
    }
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
    r.specular = it.specular;
    r.shininess = it.shininess;
    r.shadow_receiver = it.shadow_receiver;
    r.casts_shadow = it.casts_shadow;
    if (it.robot_link >= 0) {
      r.X_WM = X_WL[it.robot_link] * it.X_LG;
      r.segmentation_id = RobotLinkSegmentId(it.robot_link);
    } else {
      r.X_WM = world.BodyPose(it.body) * it.X_LG;
      r.segmentation_id = BodySegmentId(it.body);
    }
    scene.items.push_back(r);
  }
  return scene;
}

Isometry3 DefaultWorkspaceCamera(const Vector3& p_WTarget) {
  return render::LookAt(p_WTarget + Vector3(0.9, -1.1, 0.55), p_WTarget, Vector3::UnitZ());
}

}  // namespace kpam2::viz
