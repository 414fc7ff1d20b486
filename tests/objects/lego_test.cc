// LEGO bricks and baseplates at LEGO dimensions (objects/lego.h): the geometry that decides the fit.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "objects/lego.h"

namespace kpam2::objects {
namespace {

BrickParams Brick(int x, int y) {
  BrickParams p;
  p.name = "b" + std::to_string(x) + "x" + std::to_string(y);
  p.studs_x = x;
  p.studs_y = y;
  return p;
}

// The extent of a collision box along O's x and y (boxes here are axis-aligned about z).
Eigen::Vector2d BoxHalf(const Geometry& g) {
  const Eigen::Matrix3d R = g.X_LG.linear().cwiseAbs();
  return (R * (0.5 * g.size)).head<2>();
}

TEST(Lego, TwoByFourHasLegoDimensionsAndAMassLikeTheRealOne) {
  const ObjectInstance b = BuildBrick(Brick(4, 2), LegoFitParams{});
  EXPECT_NEAR(b.parameters.at("length_m"), 0.0318, 1e-12);  // 4 · 8 mm − 2 · 0.1 mm
  EXPECT_NEAR(b.parameters.at("width_m"), 0.0158, 1e-12);
  EXPECT_GT(b.inertia.mass, 0.0015);  // a real 2 × 4 brick weighs 2.3 g
  EXPECT_LT(b.inertia.mass, 0.0035);
  EXPECT_EQ(b.collision.size(), 5u + 3u * 4u);  // skirt, top, three tubes of four bars
  EXPECT_NEAR(b.grasp_width_m, 0.0158, 1e-12);  // across the short side
  EXPECT_TRUE(b.keypoints.count("brick_bottom"));
  // The fingertips (15 mm beyond G) end 4 mm above the bottom: G is 19 mm behind it.
  EXPECT_NEAR(b.X_OG_nominal.translation().z(), -0.019, 1e-12);
}

TEST(Lego, EveryLocatingSurfaceStandsHalfTheClearanceOffTheStuds) {
  LegoFitParams fit;
  fit.clearance_m = 0.0002;
  const ObjectInstance b = BuildBrick(Brick(4, 2), fit);
  // The skirt's inner faces: the +x wall starts at the outermost stud (x = 12 mm, r = 2.4 mm) + 0.1 mm.
  const Geometry& wall = b.collision[0];
  EXPECT_NEAR(wall.X_LG.translation().x() - BoxHalf(wall).x(), 0.012 + 0.0024 + 0.0001, 1e-9);
  const Geometry& side = b.collision[2];  // +y wall: stud at y = 4 mm
  EXPECT_NEAR(side.X_LG.translation().y() - BoxHalf(side).y(), 0.004 + 0.0024 + 0.0001, 1e-9);
  // A tube's flat on the diagonal to its stud: |(4, 4)| mm − 2.4 mm − 0.1 mm.
  EXPECT_NEAR(b.parameters.at("post_apothem_m"), std::sqrt(2.0) * 0.004 - 0.0024 - 0.0001, 1e-12);
  // 1 × N: pins between two studs, 4 mm − 2.4 mm − 0.1 mm.
  EXPECT_NEAR(BuildBrick(Brick(4, 1), fit).parameters.at("post_apothem_m"), 0.004 - 0.0024 - 0.0001, 1e-12);
}

TEST(Lego, TheBaseplateHasTheBricksStudsAndAMarginAroundThem) {
  LegoFitParams fit;
  fit.margin_studs = 1;
  const ObjectInstance b = BuildBrick(Brick(3, 2), fit);
  const ObjectInstance plate = BuildBaseplateFor(b, fit);
  // Plate + (3 + 2) × (2 + 2) studs of 4 bars, 4 cap bars and 8 lead-in faces.
  EXPECT_EQ(plate.collision.size(), 1u + 5u * 4u * 16u);
  EXPECT_DOUBLE_EQ(plate.parameters.at("top_z_m"), kLegoPlateThicknessM);
  EXPECT_EQ(plate.inertia.mass, 0.0);
  // Every stud reaches 1.7 mm above the plate, none higher.
  double top = 0;
  for (const Geometry& g : plate.collision) {
    const Eigen::Matrix3d R = g.X_LG.linear().cwiseAbs();
    top = std::max(top, g.X_LG.translation().z() + (R * (0.5 * g.size)).z());
  }
  EXPECT_NEAR(top, kLegoStudHeightM, 1e-9);
}

TEST(Lego, TheCatalogHasNineBricksThatAllBuildWithTheirBaseplates) {
  const std::string dir = std::string(KPAM2_SOURCE_DIR) + "/objects";
  int built = 0;
  for (const char* name : {"brick_1x2", "brick_1x3", "brick_1x4", "brick_1x6", "brick_2x2", "brick_2x3", "brick_2x4",
                           "brick_2x6", "brick_2x8"}) {
    const BrickParams p = LoadCatalogBrick(dir, name);
    const ObjectInstance b = BuildBrick(p, LegoFitParams{});
    EXPECT_NO_THROW(BuildBaseplateFor(b, LegoFitParams{})) << name;
    ++built;
  }
  EXPECT_EQ(built, 9);
}

TEST(Lego, BadBrickParamsNameTheirPointer) {
  InputErrors errors;
  BrickParamsFromJson(nlohmann::json::parse(R"({"studs": [2, 3], "rgba": [1, 0, 0], "extra": 1})"), "f.json", "/params",
                      errors);
  ASSERT_EQ(errors.size(), 3u);
  std::string all;
  for (const auto& e : errors.errors()) all += e.where() + " ";
  EXPECT_NE(all.find("/params/studs"), std::string::npos) << all;
  EXPECT_NE(all.find("/params/rgba"), std::string::npos) << all;
  EXPECT_NE(all.find("/params/extra"), std::string::npos) << all;
  EXPECT_THROW(BuildBrick(Brick(9, 2), LegoFitParams{}), std::invalid_argument);
}

}  // namespace
}  // namespace kpam2::objects
