#include "objects/section.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "test_util.h"
#include "objects/peg_hole.h"

namespace kpam2::objects {
namespace {

using Eigen::Vector2d;

// Box corners may lie outside the polygon by no more than this (m).
constexpr double kOutsideTolerance = 1e-9;
// Random points closer than this to the boundary are not judged (rounding of the box edges).
constexpr double kBoundaryBand = 1e-9;

struct Coverage {
  int judged = 0;
  int uncovered = 0;              // inside the polygon, in no box
  double worst_uncovered = 0;     // largest distance of an uncovered point from its nearest vertex
  int outside_but_boxed = 0;      // in a box, outside the polygon
};

double NearestVertex(const Polygon2& poly, const Vector2d& p) {
  double d = 1e300;
  for (const Vector2d& v : poly) d = std::min(d, (p - v).norm());
  return d;
}

// Samples the polygon's bounding box (seeded) and compares "inside the polygon" with "inside some
// box".
Coverage Check(const SectionShape& shape, int samples = 40000, unsigned seed = 7) {
  const Polygon2 poly = ToPolygon(shape);
  const std::vector<SectionBox> boxes = Decompose(shape);
  Eigen::AlignedBox2d bb;
  for (const Vector2d& v : poly) bb.extend(v);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(bb.min().x() - 1e-3, bb.max().x() + 1e-3);
  std::uniform_real_distribution<double> uy(bb.min().y() - 1e-3, bb.max().y() + 1e-3);
  Coverage c;
  for (int i = 0; i < samples; ++i) {
    const Vector2d p(ux(rng), uy(rng));
    const double sd = SignedDistance(poly, p);
    if (std::abs(sd) < kBoundaryBand) continue;
    ++c.judged;
    bool boxed = false;
    for (const SectionBox& b : boxes) boxed = boxed || Contains(b, p, 1e-12);
    if (sd < 0 && !boxed) {
      ++c.uncovered;
      c.worst_uncovered = std::max(c.worst_uncovered, NearestVertex(poly, p));
    }
    if (sd > 0 && boxed) ++c.outside_but_boxed;
  }
  return c;
}

double WorstCornerOutside(const SectionShape& shape) {
  const Polygon2 poly = ToPolygon(shape);
  double worst = -1e300;
  for (const SectionBox& b : Decompose(shape)) {
    for (const Vector2d& q : Corners(b)) worst = std::max(worst, SignedDistance(poly, q));
  }
  return worst;
}

TEST(Section, PolygonsHaveTheirFirstFacetNormalAlongX) {
  for (int n = 3; n <= 8; ++n) {
    const Polygon2 p = ToPolygon(RegularSection(n, 0.01));
    ASSERT_EQ(static_cast<int>(p.size()), n);
    EXPECT_TRUE(IsConvexCcw(p));
    EXPECT_NEAR(FacetNormal(p, 0).x(), 1.0, 1e-15) << n;
    EXPECT_NEAR(FacetNormal(p, 0).dot(p[0]), 0.01, 1e-15);  // apothem
    EXPECT_NEAR(Area(p), n * 0.01 * 0.01 * std::tan(M_PI / n), 1e-15);
  }
  const Polygon2 r = ToPolygon(RectangleSection(0.024, 0.012));
  EXPECT_NEAR(FacetNormal(r, 0).x(), 1.0, 1e-15);
  EXPECT_NEAR(Extent(r, Vector2d::UnitX())[1] - Extent(r, Vector2d::UnitX())[0], 0.024, 1e-15);
  EXPECT_NEAR(Extent(r, Vector2d::UnitY())[1] - Extent(r, Vector2d::UnitY())[0], 0.012, 1e-15);
}

// Squares, rectangles, even polygons, round sections and odd polygons with ≥ 5 sides: the boxes
// are exactly the polygon.
TEST(Section, DecompositionsAreExact) {
  std::vector<std::pair<std::string, SectionShape>> shapes = {
      {"square", RegularSection(4, 0.010)},
      {"rectangle", RectangleSection(0.030, 0.016)},
      {"round8", RegularSection(RoundFacetCount(0.008), 0.004)},
      {"round30", RegularSection(RoundFacetCount(0.030), 0.015)},
  };
  for (int n = 4; n <= 8; ++n) shapes.push_back({"n" + std::to_string(n), RegularSection(n, 0.009)});
  SectionShape moved = RegularSection(6, 0.012);
  moved.center = Vector2d(0.013, -0.004);
  moved.rotation_rad = 0.3;
  shapes.push_back({"moved hexagon", moved});
  for (const auto& [name, shape] : shapes) {
    const Coverage c = Check(shape);
    EXPECT_GT(c.judged, 30000) << name;
    EXPECT_EQ(c.uncovered, 0) << name << " (worst " << c.worst_uncovered << " m from a vertex)";
    EXPECT_EQ(c.outside_but_boxed, 0) << name;
    EXPECT_LE(WorstCornerOutside(shape), kOutsideTolerance) << name;
  }
}

TEST(Section, EvenPolygonsAreBarsBetweenOppositeFacets) {
  for (int n : {6, 8, 20, 40}) {
    const double a = 0.01, s = 2 * a * std::tan(M_PI / n);
    const std::vector<SectionBox> bars = Decompose(RegularSection(n, a));
    ASSERT_EQ(static_cast<int>(bars.size()), n / 2);
    const Polygon2 poly = ToPolygon(RegularSection(n, a));
    for (size_t k = 0; k < bars.size(); ++k) {
      EXPECT_NEAR(bars[k].size.x(), 2 * a, 1e-15);
      EXPECT_NEAR(bars[k].size.y(), s, 1e-15);
      EXPECT_NEAR(bars[k].angle_rad, 2 * M_PI * k / n, 1e-15);
      // Its corners are polygon vertices.
      for (const Vector2d& q : Corners(bars[k])) EXPECT_LT(NearestVertex(poly, q), 1e-15);
    }
  }
  EXPECT_EQ(Decompose(RegularSection(4, 0.01)).size(), 1u);
}

TEST(Section, OddPolygonsAreFacetBoxesReachingTheCentre) {
  for (int n : {5, 7}) {
    const double a = 0.009, s = 2 * a * std::tan(M_PI / n);
    const std::vector<SectionBox> boxes = Decompose(RegularSection(n, a));
    ASSERT_EQ(static_cast<int>(boxes.size()), n);
    for (int k = 0; k < n; ++k) {
      EXPECT_NEAR(boxes[k].size.x(), a, 1e-12);  // depth: facet to centre
      EXPECT_NEAR(boxes[k].size.y(), s, 1e-12);  // the facet's width
      EXPECT_NEAR(std::remainder(boxes[k].angle_rad - 2 * M_PI * k / n, 2 * M_PI), 0, 1e-12);
    }
  }
}

// The triangle's staircase: inside, covering all but corners of at most 0.5 mm at the vertices.
TEST(Section, TriangleStaircaseTruncatesOnlyTheVertices) {
  EXPECT_LE(kStaircaseMaxVertexTruncationM, 0.0005 + 1e-15);
  for (double a : {0.004, 0.008, 0.015}) {
    const SectionShape tri = RegularSection(3, a);
    const Coverage c = Check(tri, 200000);
    EXPECT_EQ(c.outside_but_boxed, 0) << a;
    EXPECT_LE(WorstCornerOutside(tri), kOutsideTolerance) << a;
    EXPECT_GT(c.uncovered, 0) << "the truncation should be real";
    EXPECT_LE(c.worst_uncovered, kStaircaseMaxVertexTruncationM + 1e-9) << a;
    EXPECT_GT(c.worst_uncovered, 0.5 * kStaircaseMaxVertexTruncationM) << "the bound should be tight";
    // A few boxes per facet: τ, 3τ, 9τ, … up to the apothem.
    const size_t boxes = Decompose(tri).size();
    EXPECT_GE(boxes, 3u * 3);
    EXPECT_LE(boxes, 3u * 4);
  }
}

TEST(Section, RoundFacetCountKeepsTheFacetsWithinAQuarterOfTheClearance) {
  for (double w = 0.008; w <= 0.030 + 1e-12; w += 0.001) {
    const int n = RoundFacetCount(w);
    EXPECT_EQ(n % 2, 0);
    EXPECT_GE(n, 16);
    EXPECT_LE(n, 40);
    const double a = w / 2;
    EXPECT_LT(a / std::cos(M_PI / n) - a, kRoundDesignClearanceM / 4) << w;
    if (n > 16) {
      EXPECT_GE(a / std::cos(M_PI / (n - 2)) - a, kRoundDesignClearanceM / 4) << "not the smallest";
    }
  }
  EXPECT_EQ(RoundFacetCount(0.030), 40);
}

TEST(Section, OffsetMovesEveryFacetByTheSameDistance) {
  const Polygon2 p = {{0.01, -0.004}, {0.012, 0.006}, {-0.002, 0.011}, {-0.009, 0.001}, {-0.003, -0.008}};
  ASSERT_TRUE(IsConvexCcw(p));
  const Polygon2 q = OffsetPolygon(p, 1e-4);
  for (int k = 0; k < 5; ++k) {
    EXPECT_NEAR(FacetNormal(q, k).dot(FacetNormal(p, k)), 1.0, 1e-14);
    EXPECT_NEAR(FacetNormal(p, k).dot(q[k] - p[k]), 1e-4, 1e-15);
  }
  EXPECT_THROW(OffsetPolygon(p, -0.02), std::invalid_argument);
  EXPECT_NEAR(Offset(RegularSection(6, 0.01), 1e-4).apothem_m, 0.0101, 1e-16);
}

TEST(Section, RecognisesRotatedRegularPolygonsAndRectangles) {
  SectionShape hex = RegularSection(6, 0.0125);
  hex.rotation_rad = 0.2;
  const Polygon2 hull = ConvexHull(ToPolygon(hex), 1e-9);
  const SectionShape r = RecogniseSection(hull, 1e-9);
  EXPECT_EQ(r.kind, SectionShape::Kind::kRegular);
  EXPECT_EQ(r.sides, 6);
  EXPECT_NEAR(r.apothem_m, 0.0125, 1e-12);
  EXPECT_NEAR(r.rotation_rad, 0.2, 1e-12);
  // Noisy collinear points on the facets are dropped.
  Polygon2 dense = ToPolygon(RectangleSection(0.02, 0.01));
  for (int i = 1; i < 10; ++i) dense.push_back(Vector2d(-0.01 + 0.002 * i, 0.005 + 1e-10 * (i % 3)));
  const SectionShape rect = RecogniseSection(ConvexHull(dense, 1e-8), 1e-8);
  EXPECT_EQ(rect.kind, SectionShape::Kind::kRectangle);
  EXPECT_NEAR(rect.width_m, 0.02, 1e-9);
  EXPECT_NEAR(rect.depth_m, 0.01, 1e-9);
  const Polygon2 odd = {{0.01, -0.004}, {0.012, 0.006}, {-0.002, 0.011}, {-0.009, 0.001}, {-0.003, -0.008}};
  EXPECT_EQ(RecogniseSection(odd, 1e-6).kind, SectionShape::Kind::kGeneral);
}

// A general convex polygon without acute vertices: the staircase is exact there too.
TEST(Section, GeneralObtusePolygonStaircaseIsExact) {
  Polygon2 p = ToPolygon(RegularSection(6, 0.01));
  p[1] += Vector2d(0.0008, 0.0005);
  p[4] += Vector2d(-0.0006, 0.0003);
  const SectionShape g = GeneralSection(p);
  const Coverage c = Check(g);
  EXPECT_EQ(c.uncovered, 0) << c.worst_uncovered;
  EXPECT_EQ(c.outside_but_boxed, 0);
  EXPECT_LE(WorstCornerOutside(g), kOutsideTolerance);
}

}  // namespace
}  // namespace kpam2::objects
