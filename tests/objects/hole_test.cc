#include <cmath>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "test_util.h"
#include "objects/peg_hole.h"
#include "objects/section.h"
#include "render/mesh.h"

namespace kpam2::objects {
namespace {

using Eigen::Vector2d;

constexpr double kIntrusionTolerance = 1e-9;  // m

PegParams Peg(const std::string& name, Section section, int sides, double width_m, double chamfer_m = 0) {
  PegParams p;
  p.name = name;
  p.section = section;
  p.sides = sides;
  p.width_m = width_m;
  p.chamfer_m = chamfer_m;
  p.handle_size_m = Vector3(0.03, 0.02, 0.04);
  return p;
}

std::vector<PegParams> Pegs() {
  return {Peg("square", Section::kSquare, 4, 0.020), Peg("rect", Section::kRectangle, 4, 0.024),
          Peg("tri", Section::kPolygon, 3, 0.016),   Peg("pent", Section::kPolygon, 5, 0.018),
          Peg("hex", Section::kPolygon, 6, 0.025),   Peg("oct", Section::kPolygon, 8, 0.028),
          Peg("round8", Section::kRound, 0, 0.008),  Peg("round30", Section::kRound, 0, 0.030, 0.002)};
}

double TopZ(const Geometry& g) { return g.X_LG.translation().z() + 0.5 * g.size.z(); }
double BottomZ(const Geometry& g) { return g.X_LG.translation().z() - 0.5 * g.size.z(); }

// Points on the boundary of the box's xy rectangle: corners and `per_edge` points on each edge.
std::vector<Vector2d> Outline(const Geometry& g, int per_edge = 50) {
  std::vector<Vector2d> out;
  const Vector3 h = 0.5 * g.size;
  const Vector2d c[4] = {(g.X_LG * Vector3(h.x(), -h.y(), 0)).head<2>(), (g.X_LG * Vector3(h.x(), h.y(), 0)).head<2>(),
                         (g.X_LG * Vector3(-h.x(), h.y(), 0)).head<2>(), (g.X_LG * Vector3(-h.x(), -h.y(), 0)).head<2>()};
  for (int e = 0; e < 4; ++e) {
    for (int i = 0; i <= per_edge; ++i) out.push_back(c[e] + (c[(e + 1) % 4] - c[e]) * i / per_edge);
  }
  return out;
}

bool InBoxXy(const Geometry& g, const Vector2d& p) {
  const Vector3 q = g.X_LG.inverse() * Vector3(p.x(), p.y(), g.X_LG.translation().z());
  return std::abs(q.x()) <= 0.5 * g.size.x() + 1e-12 && std::abs(q.y()) <= 0.5 * g.size.y() + 1e-12;
}

// Distance from the hole's axis to the inner face of the wall box whose normal is u (main layer).
double InnerFace(const ObjectInstance& hole, const Vector2d& u, double z) {
  for (const Geometry& g : hole.collision) {
    if (!(BottomZ(g) < z && TopZ(g) > z)) continue;
    const Vector2d n = g.X_LG.linear().col(0).head<2>();
    if ((n - u).norm() < 1e-12) return u.dot(g.X_LG.translation().head<2>()) - 0.5 * g.size.x();
  }
  return NAN;
}

TEST(Hole, WidthAcrossFlatsIsThePegWidthPlusTheClearance) {
  const std::string dir = testing::FreshTestDir();
  HoleParams hp;
  hp.clearance_m = 0.0002;
  for (const PegParams& p : {Peg("square", Section::kSquare, 4, 0.020), Peg("hex", Section::kPolygon, 6, 0.025),
                             Peg("round", Section::kRound, 0, 0.030)}) {
    const ObjectInstance peg = MakePeg(p, dir);
    const ObjectInstance hole = MakeHoleFor(peg, hp, dir);
    const double z = -0.5 * hp.depth_m;
    const double across = InnerFace(hole, Vector2d::UnitX(), z) + InnerFace(hole, -Vector2d::UnitX(), z);
    EXPECT_NEAR(across, p.width_m + hp.clearance_m, 1e-15) << p.name;
    // Every facet of the opening: at the peg's apothem + clearance/2.
    const int n = static_cast<int>(peg.section_xy.size());
    for (int k = 0; k < n; ++k) {
      const Vector2d u = FacetNormal(peg.section_xy, k);
      EXPECT_NEAR(InnerFace(hole, u, z), p.width_m / 2 + hp.clearance_m / 2, 1e-15) << p.name << " facet " << k;
    }
    EXPECT_EQ(hole.section_xy.size(), peg.section_xy.size()) << "the peg's own facet count";
  }
}

// Nothing intrudes into the opening, at any height, for any section, with and without chamfer.
TEST(Hole, NoBoxIntrudesIntoTheOpening) {
  const std::string dir = testing::FreshTestDir();
  for (double chamfer : {0.0, 0.0015}) {
    HoleParams hp;
    hp.chamfer_m = chamfer;
    for (const PegParams& p : Pegs()) {
      const ObjectInstance hole = MakeHoleFor(MakePeg(p, dir), hp, dir);
      const Polygon2& opening = hole.section_xy;
      for (const Geometry& g : hole.collision) {
        ASSERT_EQ(g.shape, Geometry::Shape::kBox);
        if (TopZ(g) <= -hp.depth_m + 1e-15) continue;  // the floor, below the hole
        double worst = 1e300;
        for (const Vector2d& q : Outline(g)) worst = std::min(worst, SignedDistance(opening, q));
        EXPECT_GE(worst, -kIntrusionTolerance) << p.name << " chamfer " << chamfer;
      }
    }
  }
}

// The wall boxes close a ring: every point of the mitred band of width wall_m around the opening
// is in some wall box.
TEST(Hole, WallsCloseTheRing) {
  const std::string dir = testing::FreshTestDir();
  HoleParams hp;
  std::mt19937 rng(11);
  for (const PegParams& p : Pegs()) {
    const ObjectInstance hole = MakeHoleFor(MakePeg(p, dir), hp, dir);
    const Polygon2& opening = hole.section_xy;
    const double r = 0.06;
    std::uniform_real_distribution<double> u(-r, r);
    int judged = 0, gaps = 0;
    for (int i = 0; i < 40000; ++i) {
      const Vector2d q(u(rng), u(rng));
      const double sd = SignedDistance(opening, q);
      if (!(sd > 1e-9 && sd < hp.wall_m - 1e-9)) continue;
      ++judged;
      bool covered = false;
      for (const Geometry& g : hole.collision) {
        if (BottomZ(g) < -0.5 * hp.depth_m && TopZ(g) > -0.5 * hp.depth_m) covered = covered || InBoxXy(g, q);
      }
      gaps += !covered;
    }
    EXPECT_GT(judged, 1000) << p.name;
    EXPECT_EQ(gaps, 0) << p.name;
  }
}

TEST(Hole, LayoutFloorChamferAndFiles) {
  const std::string dir = testing::FreshTestDir();
  HoleParams hp;
  hp.chamfer_m = 0.001;
  hp.depth_m = 0.030;
  hp.base_m = 0.010;
  const ObjectInstance peg = MakePeg(Peg("square", Section::kSquare, 4, 0.020), dir);
  const ObjectInstance hole = MakeHoleFor(peg, hp, dir);
  EXPECT_EQ(hole.category, "hole");
  EXPECT_EQ(hole.name, "square_hole");
  EXPECT_EQ(hole.inertia.mass, 0);
  double top = -1, bottom = 1;
  for (const Geometry& g : hole.collision) {
    top = std::max(top, TopZ(g));
    bottom = std::min(bottom, BottomZ(g));
  }
  EXPECT_NEAR(top, 0, 1e-15);
  EXPECT_NEAR(bottom, -0.040, 1e-15);
  // 4 walls, 4 chamfer layers of 4, a floor.
  ASSERT_EQ(hole.collision.size(), 4u + 16u + 1u);
  // The entry: grown by the full chamfer at the top, by a quarter of it in the lowest step.
  EXPECT_NEAR(InnerFace(hole, Vector2d::UnitX(), -0.0001), 0.0101 + 0.001, 1e-15);
  EXPECT_NEAR(InnerFace(hole, Vector2d::UnitX(), -0.0009), 0.0101 + 0.00025, 1e-15);
  EXPECT_NEAR(InnerFace(hole, Vector2d::UnitX(), -0.002), 0.0101, 1e-15);
  // Files.
  EXPECT_EQ(hole.render_mesh_path, dir + "/square_hole.obj");
  EXPECT_FALSE(render::LoadMesh(hole.render_mesh_path).empty());
  const auto keypoints = LoadKeypointFile(dir + "/square_hole.keypoints.json");
  EXPECT_TRUE(keypoints.at("hole_top").isApprox(Isometry3::Identity()));
  // The peg fits: each of its body boxes is inside the opening by at least clearance/2.
  for (const Geometry& g : peg.collision) {
    if (BottomZ(g) < -peg.parameters.at("length_m") - 1e-12) continue;  // handle
    for (const Vector2d& q : Outline(g, 1)) EXPECT_LE(SignedDistance(hole.section_xy, q), -hp.clearance_m / 2 + 1e-15);
  }
}

TEST(Hole, RejectsBadParametersAndDegenerateSections) {
  const std::string dir = testing::FreshTestDir();
  const ObjectInstance peg = MakePeg(Peg("square", Section::kSquare, 4, 0.020), dir);
  HoleParams hp;
  hp.clearance_m = 0;
  EXPECT_THROW(MakeHoleFor(peg, hp, dir), std::invalid_argument);
  hp.clearance_m = -1e-4;
  EXPECT_THROW(MakeHoleFor(peg, hp, dir), std::invalid_argument);
  hp = HoleParams();
  hp.chamfer_m = hp.depth_m;
  EXPECT_THROW(MakeHoleFor(peg, hp, dir), std::invalid_argument);
  hp = HoleParams();
  hp.wall_m = 0;
  EXPECT_THROW(MakeHoleFor(peg, hp, dir), std::invalid_argument);
  ObjectInstance flat = peg;
  flat.section_xy = {{0, 0}, {0.01, 0}, {0.02, 0}};
  EXPECT_THROW(MakeHoleFor(flat, HoleParams(), dir), std::invalid_argument);
  flat.section_xy.clear();
  EXPECT_THROW(MakeHoleFor(flat, HoleParams(), dir), std::invalid_argument);
  ObjectInstance clockwise = peg;
  std::reverse(clockwise.section_xy.begin(), clockwise.section_xy.end());
  EXPECT_THROW(MakeHoleFor(clockwise, HoleParams(), dir), std::invalid_argument);
}

// The opening sits at hole_top as the section sits at peg_end.
TEST(Hole, OpeningIsExpressedInThePegEndFrame) {
  const std::string dir = testing::FreshTestDir();
  ObjectInstance peg = MakePeg(Peg("square", Section::kSquare, 4, 0.020), dir);
  Isometry3 X_OPegEnd = Isometry3::Identity();
  X_OPegEnd.translate(Vector3(0.002, -0.001, 0));
  X_OPegEnd.rotate(Eigen::AngleAxisd(M_PI / 2, Vector3::UnitZ()));
  peg.keypoints["peg_end"] = X_OPegEnd;
  const ObjectInstance hole = MakeHoleFor(peg, HoleParams(), dir);
  for (const Vector2d& p : peg.section_xy) {
    const Vector2d p_K = (X_OPegEnd.inverse() * Vector3(p.x(), p.y(), 0)).head<2>();
    // Inserted (R_HK = Rx(π)) the point is at (x, −y) in H: 0.1 mm inside the opening.
    EXPECT_NEAR(SignedDistance(hole.section_xy, Vector2d(p_K.x(), -p_K.y())), -0.0001, 1e-15);
  }
  peg.keypoints["peg_end"].rotate(Eigen::AngleAxisd(0.1, Vector3::UnitX()));
  EXPECT_THROW(MakeHoleFor(peg, HoleParams(), dir), std::invalid_argument);
}

// BuildPeg and BuildHoleFor (used to check a scenario before a run) give what MakePeg and
// MakeHoleFor give, and write nothing.
TEST(Hole, BuildWithoutFilesEqualsMake) {
  const std::string dir = testing::FreshTestDir();
  HoleParams hp;
  hp.chamfer_m = 0.001;
  for (const PegParams& p : Pegs()) {
    const ObjectInstance made = MakePeg(p, dir + "/made");
    const ObjectInstance built = BuildPeg(p);
    EXPECT_TRUE(built.render_mesh_path.empty());
    EXPECT_EQ(built.parameters, made.parameters) << p.name;
    ASSERT_EQ(built.collision.size(), made.collision.size()) << p.name;
    for (size_t i = 0; i < built.collision.size(); ++i) {
      EXPECT_EQ(built.collision[i].size, made.collision[i].size) << p.name;
      EXPECT_TRUE(built.collision[i].X_LG.isApprox(made.collision[i].X_LG, 0)) << p.name;
    }
    const ObjectInstance hole_made = MakeHoleFor(made, hp, dir + "/made");
    const ObjectInstance hole_built = BuildHoleFor(built, hp);
    EXPECT_TRUE(hole_built.render_mesh_path.empty());
    EXPECT_EQ(hole_built.parameters, hole_made.parameters) << p.name;
    EXPECT_EQ(hole_built.section_xy, hole_made.section_xy) << p.name;
    ASSERT_EQ(hole_built.collision.size(), hole_made.collision.size()) << p.name;
  }
  HoleParams too_deep_chamfer = hp;
  too_deep_chamfer.chamfer_m = hp.depth_m;
  EXPECT_THROW(BuildHoleFor(BuildPeg(Pegs()[0]), too_deep_chamfer), std::invalid_argument);
  // Only MakePeg and MakeHoleFor wrote files.
  size_t files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 4 * Pegs().size());
}

}  // namespace
}  // namespace kpam2::objects
