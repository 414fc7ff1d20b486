#include "tasks/common/pick_scene.h"

#include <array>
#include <cmath>
#include <map>
#include <utility>

namespace kpam2::experiment {
namespace {

constexpr double kTransitClearanceM = 0.002;
constexpr int kPathSamples = 24;            // collision checks per path segment
constexpr double kSceneVoxelM = 0.003;      // the perceived object in the planning scene: one sphere per voxel …
constexpr double kSceneSphereM = 0.0015;    //     of this radius (a point's neighbours overlap)

}  // namespace

// The first robot–world contact along the joint-space segment, or empty.
std::string SegmentCollision(sim::World& w, const VectorX& q0, const VectorX& q1, const std::vector<std::string>& ignore) {
  for (int i = 0; i <= kPathSamples; ++i) {
    const VectorX q = q0 + (double(i) / kPathSamples) * (q1 - q0);
    const auto hits = w.RobotCollisions(q, kTransitClearanceM, ignore);
    if (!hits.empty()) return hits.front().body_a + " against " + hits.front().body_b;
  }
  return "";
}

// The perceived object for the planning scene: a static body of small spheres, one at the mean of
// the cloud's points in each voxel (in W; ordered by voxel, so the scene is the same every run).
sim::BodySpec CloudBody(const std::vector<Vector3>& cloud_W) {
  std::map<std::array<long, 3>, std::pair<Vector3, int>> voxels;
  for (const Vector3& p : cloud_W) {
    const std::array<long, 3> key{std::lround(std::floor(p.x() / kSceneVoxelM)), std::lround(std::floor(p.y() / kSceneVoxelM)),
                                  std::lround(std::floor(p.z() / kSceneVoxelM))};
    auto& [sum, n] = voxels[key];
    if (n == 0) sum.setZero();
    sum += p;
    ++n;
  }
  sim::BodySpec b;
  b.name = "perceived_object";
  for (const auto& [key, v] : voxels) {
    Geometry g;
    g.shape = Geometry::Shape::kSphere;
    g.radius = kSceneSphereM;
    g.X_LG.translation() = v.first / v.second;
    b.collision.push_back(g);
  }
  return b;
}

// The space the perceived object may fill, for the planning scene once it is held: the upright box
// around the cloud and the cloud's shadow on the table (each point dropped to z = 0: the camera
// did not see what is below the object's visible side), turned about z with the detected
// keypoint's frame (its z when the object lies, its x when it stands). Its frame is X_WB.
sim::BodySpec CloudVolumeBody(const std::vector<Vector3>& cloud_W, const Isometry3& X_WK, Isometry3* X_WB) {
  const Vector3 z_K = X_WK.linear().col(2), x_K = X_WK.linear().col(0);
  Vector3 d = Vector3(z_K.x(), z_K.y(), 0).norm() > 0.5 ? Vector3(z_K.x(), z_K.y(), 0) : Vector3(x_K.x(), x_K.y(), 0);
  if (d.norm() < 1e-6) d = Vector3::UnitX();
  X_WB->setIdentity();
  X_WB->linear() << d.normalized(), Vector3::UnitZ().cross(d.normalized()), Vector3::UnitZ();
  const Isometry3 X_BW = X_WB->inverse();
  Vector3 lo = Vector3::Constant(1e9), hi = Vector3::Constant(-1e9);
  for (const Vector3& p : cloud_W) {
    for (const Vector3& q : {p, Vector3(p.x(), p.y(), 0.0)}) {
      const Vector3 q_B = X_BW * q;
      lo = lo.cwiseMin(q_B), hi = hi.cwiseMax(q_B);
    }
  }
  sim::BodySpec b;
  b.name = "perceived_object_volume";
  b.X_WO = *X_WB;
  Geometry g;
  g.shape = Geometry::Shape::kBox;
  g.size = (hi - lo).cwiseMax(Vector3::Constant(1e-4));
  g.X_LG.translation() = 0.5 * (lo + hi);
  b.collision.push_back(g);
  return b;
}

}  // namespace kpam2::experiment
