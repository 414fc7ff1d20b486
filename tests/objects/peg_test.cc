#include <cmath>

#include <gtest/gtest.h>

#include "test_util.h"
#include "objects/peg_hole.h"
#include "objects/section.h"
#include "render/mesh.h"

namespace kpam2::objects {
namespace {

using Eigen::Vector2d;

PegParams SquarePeg() {
  PegParams p;
  p.name = "sq20";
  p.section = Section::kSquare;
  p.width_m = 0.020;
  p.length_m = 0.080;
  p.handle = HandleShape::kBox;
  p.handle_size_m = Vector3(0.030, 0.020, 0.040);
  p.handle_offset_m = 0.005;
  p.density_kg_m3 = 1240;
  return p;
}

// A solid box's mass properties: mass, centre and inertia about its centre (axis-aligned).
struct BoxPart {
  double mass;
  Vector3 center;
  Vector3 size;
};

Matrix3 CompositeInertia(const std::vector<BoxPart>& parts, Vector3* com, double* mass) {
  *mass = 0;
  *com = Vector3::Zero();
  for (const auto& b : parts) {
    *mass += b.mass;
    *com += b.mass * b.center;
  }
  *com /= *mass;
  Matrix3 I = Matrix3::Zero();
  for (const auto& b : parts) {
    const Vector3 s2 = b.size.cwiseAbs2();
    I += b.mass / 12 * Vector3(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y()).asDiagonal().toDenseMatrix();
    const Vector3 d = b.center - *com;
    I += b.mass * (d.squaredNorm() * Matrix3::Identity() - d * d.transpose());
  }
  return I;
}

double TopZ(const Geometry& g) { return g.X_LG.translation().z() + 0.5 * g.size.z(); }
double BottomZ(const Geometry& g) { return g.X_LG.translation().z() - 0.5 * g.size.z(); }

std::vector<Vector2d> CornersXy(const Geometry& g) {
  std::vector<Vector2d> out;
  for (int sx : {-1, 1}) {
    for (int sy : {-1, 1}) out.push_back((g.X_LG * Vector3(sx * 0.5 * g.size.x(), sy * 0.5 * g.size.y(), 0)).head<2>());
  }
  return out;
}

TEST(Peg, SquarePegMassIsDensityTimesItsVolume) {
  const PegParams p = SquarePeg();
  const ObjectInstance peg = MakePeg(p, testing::FreshTestDir());
  const double rho = p.density_kg_m3, w = p.width_m, L = p.length_m;
  const Vector3 hs = p.handle_size_m;
  const std::vector<BoxPart> parts = {
      {rho * w * w * L, Vector3(0, 0, -L / 2), Vector3(w, w, L)},
      {rho * hs.prod(), Vector3(p.handle_offset_m, 0, -L - hs.z() / 2), hs},
  };
  Vector3 com;
  double mass;
  const Matrix3 I = CompositeInertia(parts, &com, &mass);
  EXPECT_NEAR(peg.inertia.mass / (rho * (w * w * L + hs.prod())), 1.0, 1e-9);
  EXPECT_NEAR(peg.inertia.mass / mass, 1.0, 1e-9);
  EXPECT_LT((peg.inertia.p_LCm - com).norm(), 1e-12);
  EXPECT_LT((peg.inertia.I_Cm_L - I).norm() / I.norm(), 1e-9);
  EXPECT_DOUBLE_EQ(peg.parameters.at("mass_kg"), peg.inertia.mass);
  EXPECT_EQ(peg.category, "peg");
  for (const Geometry& g : peg.collision) EXPECT_EQ(g.shape, Geometry::Shape::kBox);
  ASSERT_EQ(peg.collision.size(), 2u);  // the prism and the handle
}

TEST(Peg, ChamferIsAFrustumInMassAndAStackInsideItInCollision) {
  PegParams p = SquarePeg();
  p.chamfer_m = 0.002;
  p.handle_offset_m = 0;
  const ObjectInstance peg = MakePeg(p, testing::FreshTestDir());
  const double w = p.width_m, L = p.length_m, c = p.chamfer_m, t = w - 2 * c;
  const double frustum = c / 3 * (w * w + t * t + w * t);
  const double volume = w * w * (L - c) + frustum + p.handle_size_m.prod();
  EXPECT_NEAR(peg.inertia.mass / (p.density_kg_m3 * volume), 1.0, 1e-9);
  EXPECT_EQ(ChamferLayerCount(c), 4);
  ASSERT_EQ(peg.collision.size(), 1u + 4u + 1u);
  // The tip layer: the section inset by the full chamfer at z = 0.
  double tip_extent = 0;
  for (const Geometry& g : peg.collision) {
    if (std::abs(TopZ(g)) < 1e-15) tip_extent = g.size.x();
  }
  EXPECT_NEAR(tip_extent, t, 1e-15);
  // Every layer lies inside the 45° frustum: at its top z1 the frustum is inset by c + z1.
  const Polygon2 section = peg.section_xy;
  for (const Geometry& g : peg.collision) {
    const double z1 = TopZ(g);
    if (z1 < -L + 1e-12) continue;  // handle
    const double inset = z1 > -c ? c + z1 : 0;
    for (const Vector2d& q : CornersXy(g)) EXPECT_LE(SignedDistance(section, q), -inset + 1e-12) << z1;
  }
}

TEST(Peg, TipIsAtTheOriginAndTheHandleBehind) {
  const PegParams p = SquarePeg();
  const ObjectInstance peg = MakePeg(p, testing::FreshTestDir());
  double top = -1, bottom = 1;
  for (const Geometry& g : peg.collision) {
    top = std::max(top, TopZ(g));
    bottom = std::min(bottom, BottomZ(g));
  }
  EXPECT_NEAR(top, 0, 1e-15);
  EXPECT_NEAR(bottom, -p.length_m - p.handle_size_m.z(), 1e-15);
  EXPECT_TRUE(peg.keypoints.at("peg_end").isApprox(Isometry3::Identity()));
}

TEST(Peg, RenderMeshRoundTripsThroughAssimpWithTheExpectedBounds) {
  const PegParams p = SquarePeg();
  const std::string dir = testing::FreshTestDir();
  const ObjectInstance peg = MakePeg(p, dir);
  EXPECT_EQ(peg.render_mesh_path, dir + "/sq20.obj");
  const render::TriangleMesh mesh = render::LoadMesh(peg.render_mesh_path);
  const Eigen::AlignedBox3f bb = render::BoundingBox(mesh);
  const double hx = p.handle_size_m.x() / 2, off = p.handle_offset_m;
  const Eigen::Vector3f lo(std::min(-0.010, off - hx), -0.010, -p.length_m - p.handle_size_m.z());
  const Eigen::Vector3f hi(std::max(0.010, off + hx), 0.010, 0);
  EXPECT_LT((bb.min() - lo).norm(), 1e-6) << bb.min().transpose();
  EXPECT_LT((bb.max() - hi).norm(), 1e-6) << bb.max().transpose();
  EXPECT_EQ(mesh.num_triangles(), 2u * 12u);  // two boxes
}

TEST(Peg, KeypointFileHoldsPegEndAndTheHandleGrasp) {
  const std::string dir = testing::FreshTestDir();
  const ObjectInstance peg = MakePeg(SquarePeg(), dir);
  const auto keypoints = LoadKeypointFile(dir + "/sq20.keypoints.json");
  ASSERT_EQ(keypoints.size(), 2u);
  EXPECT_TRUE(keypoints.at("peg_end").isApprox(Isometry3::Identity(), 1e-15));
  EXPECT_LT((keypoints.at("handle").matrix() - peg.X_OG_nominal.matrix()).norm(), 1e-15);
}

// G's z is O's +z (the gripper behind the handle, the tip ahead), x across the thinner side.
TEST(Peg, GraspFramesPerHandleShape) {
  const std::string dir = testing::FreshTestDir();
  PegParams p = SquarePeg();
  {
    const ObjectInstance peg = MakePeg(p, dir);  // box 30 × 20: closes along O's y
    EXPECT_NEAR(peg.grasp_width_m, 0.020, 1e-15);
    // Its centre would put the fingertips (15 mm beyond G) 5 mm short of the peg: G is 3 mm behind
    // it, 8 mm short.
    EXPECT_LT((peg.X_OG_nominal.translation() - Vector3(0.005, 0, -0.080 - 0.023)).norm(), 1e-15);
    EXPECT_LT((peg.X_OG_nominal.linear().col(2) - Vector3::UnitZ()).norm(), 1e-15);
    EXPECT_LT((peg.X_OG_nominal.linear().col(0) - Vector3::UnitY()).norm(), 1e-15);
  }
  p.name = "cyl";
  p.handle = HandleShape::kCylinder;
  p.handle_size_m = Vector3(0.016, 0.016, 0.030);
  {
    const ObjectInstance peg = MakePeg(p, dir);
    EXPECT_NEAR(peg.grasp_width_m, 0.016, 1e-15);
    EXPECT_TRUE(peg.X_OG_nominal.linear().isApprox(Matrix3::Identity()));
    EXPECT_NEAR(peg.X_OG_nominal.translation().z(), -0.080 - 0.023, 1e-15);  // as the box's
    // The 16-facet handle as 8 bars, its flats at x = off ± 8 mm.
    EXPECT_EQ(peg.collision.size(), 1u + 8u);
    double x_max = -1;
    for (size_t i = 1; i < peg.collision.size(); ++i) {
      for (const Vector2d& q : CornersXy(peg.collision[i])) x_max = std::max(x_max, q.x());
    }
    EXPECT_NEAR(x_max, 0.005 + 0.008, 1e-12);
  }
  p.name = "tee";
  p.handle = HandleShape::kTee;
  p.handle_size_m = Vector3(0.060, 0.014, 0.045);
  {
    const ObjectInstance peg = MakePeg(p, dir);
    EXPECT_NEAR(peg.grasp_width_m, 0.014, 1e-15);
    EXPECT_LT((peg.X_OG_nominal.translation() - Vector3(0.005, 0, -0.080 - 0.045 + 0.007)).norm(), 1e-15);
    EXPECT_LT((peg.X_OG_nominal.linear().col(0) - Vector3::UnitY()).norm(), 1e-15);
    const double stem = 0.031, bar = 0.014;
    EXPECT_NEAR(peg.inertia.mass / (p.density_kg_m3 * (0.02 * 0.02 * 0.08 + bar * bar * stem + 0.06 * bar * bar)), 1, 1e-9);
  }
  p.name = "hex_bare";
  p.section = Section::kPolygon;
  p.sides = 6;
  p.width_m = 0.012;
  p.handle = HandleShape::kNone;
  {
    const ObjectInstance peg = MakePeg(p, dir);
    EXPECT_NEAR(peg.grasp_width_m, 0.012, 1e-15);  // across the flats at ±x
    EXPECT_TRUE(peg.X_OG_nominal.linear().isApprox(Matrix3::Identity()));
    EXPECT_NEAR(peg.X_OG_nominal.translation().z(), -0.080 + kNoHandleGraspInsetM, 1e-15);
    EXPECT_EQ(peg.collision.size(), 3u);
  }
}

TEST(Peg, SectionsUseTheirDecompositions) {
  const std::string dir = testing::FreshTestDir();
  PegParams p = SquarePeg();
  p.handle_offset_m = 0;
  p.section = Section::kRound;
  p.width_m = 0.030;
  p.name = "round";
  ObjectInstance round = MakePeg(p, dir);
  EXPECT_EQ(round.section_xy.size(), 40u);
  EXPECT_EQ(round.parameters.at("sides"), 40);
  EXPECT_EQ(round.parameters.at("body_collision_boxes"), 20);
  p.section = Section::kPolygon;
  p.sides = 3;
  p.width_m = 0.016;
  p.name = "tri";
  const ObjectInstance tri = MakePeg(p, dir);
  EXPECT_EQ(tri.section_xy.size(), 3u);
  EXPECT_DOUBLE_EQ(tri.parameters.at("vertex_truncation_m"), kStaircaseMaxVertexTruncationM);
  // Mass from the exact triangle, not the truncated boxes.
  const double area = 3 * 0.008 * 0.008 * std::sqrt(3.0);
  EXPECT_NEAR(tri.inertia.mass / (p.density_kg_m3 * (area * 0.08 + p.handle_size_m.prod())), 1, 1e-9);
  p.section = Section::kRectangle;
  p.width_m = 0.024;
  p.depth_m = 0.012;
  p.name = "rect";
  const ObjectInstance rect = MakePeg(p, dir);
  EXPECT_NEAR(rect.parameters.at("extent_x_m"), 0.024, 1e-15);
  EXPECT_NEAR(rect.parameters.at("extent_y_m"), 0.012, 1e-15);
  // Distinct colours per section type.
  EXPECT_FALSE(round.rgba.isApprox(tri.rgba));
  EXPECT_FALSE(rect.rgba.isApprox(tri.rgba));
  EXPECT_FALSE(rect.rgba.isApprox(MakePeg(SquarePeg(), dir).rgba));
}

TEST(Peg, OutOfRangeParametersThrow) {
  const std::string dir = testing::FreshTestDir();
  auto bad = [&](auto edit, const std::string& key) {
    PegParams p = SquarePeg();
    edit(p);
    EXPECT_THROW(MakePeg(p, dir), std::invalid_argument) << key;
    bool named = false;
    for (const auto& pr : CheckPegParams(p)) named = named || pr.key == key;
    EXPECT_TRUE(named || key == "name") << key;
  };
  bad([](PegParams& p) { p.width_m = 0.0079; }, "width_mm");
  bad([](PegParams& p) { p.width_m = 0.031; }, "width_mm");
  bad([](PegParams& p) { p.length_m = 0.039; }, "length_mm");
  bad([](PegParams& p) { p.length_m = 0.151; }, "length_mm");
  bad([](PegParams& p) { p.section = Section::kPolygon; p.sides = 9; }, "sides");
  bad([](PegParams& p) { p.section = Section::kPolygon; p.sides = 2; }, "sides");
  bad([](PegParams& p) { p.chamfer_m = 0.005; }, "chamfer_mm");
  bad([](PegParams& p) { p.chamfer_m = -0.001; }, "chamfer_mm");
  bad([](PegParams& p) { p.handle_size_m.z() = 0.081; }, "handle_size_mm");
  bad([](PegParams& p) { p.handle_size_m.x() = 0; }, "handle_size_mm");
  bad([](PegParams& p) { p.handle = HandleShape::kCylinder; }, "handle_size_mm");  // 30 ≠ 20
  bad([](PegParams& p) { p.handle_offset_m = 0.030; }, "handle_offset_mm");      // not attached
  bad([](PegParams& p) { p.density_kg_m3 = 0; }, "density_kg_m3");
  bad([](PegParams& p) { p.name = "a/b"; }, "name");
  bad([](PegParams& p) { p.name = ""; }, "name");
  PegParams edge = SquarePeg();
  edge.width_m = 0.008;
  edge.length_m = 0.150;
  edge.handle_offset_m = 0;
  EXPECT_TRUE(CheckPegParams(edge).empty());
}

}  // namespace
}  // namespace kpam2::objects
