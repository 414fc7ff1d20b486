// The eraser generator and catalog, and the whiteboard: geometry, mass, keypoints, grasp.
#include "objects/eraser.h"

#include <cmath>
#include <filesystem>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "objects/peg_params_json.h"
#include "render/mesh.h"
#include "test_util.h"

namespace kpam2::objects {
namespace {

const std::string kObjects = std::string(KPAM2_SOURCE_DIR) + "/objects";

EraserParams Block() {
  EraserParams p;
  p.name = "block";
  p.length_m = 0.100;
  p.width_m = 0.040;
  p.pad_thickness_m = 0.008;
  p.body_height_m = 0.030;
  p.density_kg_m3 = 600;
  return p;
}

// Lowest and highest z of the collision boxes (O).
std::pair<double, double> ZRange(const ObjectInstance& o) {
  double lo = 1e9, hi = -1e9;
  for (const Geometry& g : o.collision) {
    lo = std::min(lo, g.X_LG.translation().z() - 0.5 * g.size.z());
    hi = std::max(hi, g.X_LG.translation().z() + 0.5 * g.size.z());
  }
  return {lo, hi};
}

TEST(Eraser, BlockMassCentreAndInertiaAreTheBox) {
  const ObjectInstance e = BuildEraser(Block());
  const double h = 0.038;  // pad + body
  EXPECT_NEAR(e.inertia.mass, 600 * 0.100 * 0.040 * h, 1e-12);
  EXPECT_NEAR((e.inertia.p_LCm - Vector3(0, 0, -h / 2)).norm(), 0, 1e-12);
  const double m = e.inertia.mass;
  EXPECT_NEAR(e.inertia.I_Cm_L(0, 0), m / 12 * (0.040 * 0.040 + h * h), 1e-12);
  EXPECT_NEAR(e.inertia.I_Cm_L(2, 2), m / 12 * (0.100 * 0.100 + 0.040 * 0.040), 1e-12);
}

TEST(Eraser, PadCentreIsTheFaceCentreWithTheNormalOutOfThePad) {
  const ObjectInstance e = BuildEraser(Block());
  ASSERT_EQ(e.keypoints.count("pad_center"), 1u);
  EXPECT_TRUE(e.keypoints.at("pad_center").isApprox(Isometry3::Identity()));
  const auto [lo, hi] = ZRange(e);
  EXPECT_NEAR(hi, 0.0, 1e-15);  // the pad face at z = 0, the eraser behind it
  EXPECT_NEAR(lo, -0.038, 1e-15);
  EXPECT_DOUBLE_EQ(e.parameters.at("pad_width_m"), 0.040);
  EXPECT_DOUBLE_EQ(e.parameters.at("pad_length_m"), 0.100);
}

TEST(Eraser, GraspKeepsTheFingertipsAboveThePadAndClosesAcrossTheHandle) {
  for (const std::string& name : ListCatalogPegs(kObjects, "erasers")) {
    SCOPED_TRACE(name);
    const ObjectInstance e = BuildEraser(LoadCatalogEraser(kObjects, name));
    const Isometry3& X_OG = e.X_OG_nominal;
    EXPECT_TRUE(X_OG.linear().col(2).isApprox(Vector3::UnitZ()));  // G's z towards the pad
    const double tip_height = -(X_OG.translation().z() + kFingerReachM);
    EXPECT_GE(tip_height, kMinFingerClearanceM - 1e-12);
    EXPECT_GT(e.grasp_width_m, 0.0);
    // G lies inside the eraser's collision model (the fingers hold material).
    bool inside = false;
    for (const Geometry& g : e.collision) {
      const Vector3 d = (g.X_LG.inverse() * X_OG.translation()).cwiseAbs();
      inside |= (d - 0.5 * g.size).maxCoeff() <= 1e-12;
    }
    EXPECT_TRUE(inside);
  }
}

TEST(Eraser, RoundedEndsAreFacetBoxesInsideTheOutline) {
  EraserParams p = Block();
  p.end_radius_m = 0.020;  // fully round ends (width / 2)
  const ObjectInstance e = BuildEraser(p);
  EXPECT_EQ(e.collision.size(), 1u + 2 * kEraserEndFacets);
  double area = 0;
  for (const Geometry& g : e.collision) {
    area += g.size.x() * g.size.y();
    // Every box corner within the stadium outline.
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        const double x = std::abs(g.X_LG.translation().x() + 0.5 * sx * g.size.x());
        const double y = std::abs(0.5 * sy * g.size.y());
        const double core = 0.030;
        const double excess = x > core ? std::hypot(x - core, y) - 0.020 : y - 0.020;
        EXPECT_LE(excess, 0.004);  // a facet's corner pokes out by less than the facet step's sagitta
      }
    }
  }
  const double exact = 0.060 * 0.040 + M_PI * 0.020 * 0.020;
  EXPECT_NEAR(area, exact, 0.03 * exact);
  EXPECT_LT(BuildEraser(p).inertia.mass, BuildEraser(Block()).inertia.mass);
}

TEST(Eraser, CatalogHasEightOrMoreDifferentBuildableErasers) {
  const auto names = ListCatalogPegs(kObjects, "erasers");
  EXPECT_GE(names.size(), 8u);
  const std::string dir = testing::FreshTestDir();
  std::set<std::pair<double, double>> footprints;
  for (const auto& n : names) {
    const ObjectInstance e = MakeEraser(LoadCatalogEraser(kObjects, n), dir);
    EXPECT_TRUE(std::filesystem::exists(e.render_mesh_path));
    EXPECT_FALSE(render::LoadMesh(e.render_mesh_path).vertices.empty());
    footprints.insert({e.parameters.at("pad_length_m"), e.parameters.at("pad_width_m")});
  }
  EXPECT_EQ(footprints.size(), names.size());
}

TEST(Eraser, BadParametersNameTheirKey) {
  InputErrors errors;
  EraserParamsFromJson(nlohmann::json::parse(R"({"length_mm": "long", "handle": "hook", "colour": 1})"), "f.json",
                       "/params", errors);
  ASSERT_EQ(errors.size(), 3u);
  std::set<std::string> where;
  for (const auto& e : errors.errors()) where.insert(e.where());
  EXPECT_EQ(where, (std::set<std::string>{"/params/length_mm", "/params/handle", "/params/colour"}));

  InputErrors range;
  EraserParamsFromJson(nlohmann::json::parse(R"({"width_mm": 90})"), "f.json", "/params", range);
  ASSERT_EQ(range.size(), 1u);
  EXPECT_EQ(range.errors()[0].where(), "/params");
  EXPECT_NE(std::string(range.errors()[0].what()).find("width"), std::string::npos);

  InputErrors low;  // a block too low to be held by its sides without the fingers near the board
  EraserParamsFromJson(nlohmann::json::parse(R"({"pad_thickness_mm": 5, "body_height_mm": 10, "handle": "none"})"),
                       "f.json", "/params", low);
  EXPECT_EQ(low.size(), 1u);
}

TEST(Whiteboard, FrameRisesAlongTheStripAndTheSurfaceIsAtZero) {
  WhiteboardParams p;
  const ObjectInstance b = BuildWhiteboard(p);
  EXPECT_EQ(b.inertia.mass, 0.0);
  ASSERT_EQ(b.collision.size(), 2u);
  const Geometry& slab = b.collision[0];
  const Geometry& rim = b.collision[1];
  EXPECT_NEAR(slab.X_LG.translation().z() + 0.5 * slab.size.z(), 0.0, 1e-15);
  EXPECT_NEAR(slab.X_LG.translation().y() + 0.5 * slab.size.y(), 0.0, 1e-15);  // up to the frame's face
  EXPECT_NEAR(rim.X_LG.translation().y() - 0.5 * rim.size.y(), 0.0, 1e-15);    // the frame's inner face at y = 0
  EXPECT_NEAR(rim.X_LG.translation().z() + 0.5 * rim.size.z(), p.rim_height_m, 1e-15);
  // The strip lies on the slab with the margin at both ends.
  EXPECT_NEAR(slab.X_LG.translation().x() - 0.5 * slab.size.x(), -p.margin_m, 1e-15);
  EXPECT_NEAR(slab.X_LG.translation().x() + 0.5 * slab.size.x(), p.strip_length_m + p.margin_m, 1e-15);
}

}  // namespace
}  // namespace kpam2::objects
