// Cross-sections of prismatic objects (pegs, hole openings) and their exact decompositions into
// rectangles, which become the collision boxes (Bullet's box-box contact is exact; convex hulls jam
// or float at sub-millimetre clearance — DESIGN.md). Internal to kpam2_objects.
//
// Everything lives in a section plane: the xy plane of the object frame O, metres. Polygons are
// convex and counter-clockwise; facet k runs from vertex k to vertex k+1 and has outward unit
// normal n_k and offset h_k (the polygon is { p : n_k·p ≤ h_k for all k }).
#pragma once

#include <vector>

#include <Eigen/Core>

namespace kpam2::objects {

using Polygon2 = std::vector<Eigen::Vector2d>;

// A rectangle in the section plane: centre, angle of its local x axis from the plane's x axis
// (rad, counter-clockwise) and full side lengths along its local x and y (m).
struct SectionBox {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double angle_rad = 0;
  Eigen::Vector2d size = Eigen::Vector2d::Zero();
};
// The four corners of `box`, counter-clockwise.
std::vector<Eigen::Vector2d> Corners(const SectionBox& box);
// True if p lies in `box` grown by `tol` on every side.
bool Contains(const SectionBox& box, const Eigen::Vector2d& p, double tol = 0);

// A section shape. kRectangle: `width_m` along the rotated x, `depth_m` along the rotated y.
// kRegular: `sides` facets at distance `apothem_m` from the centre, facet 0's normal at
// `rotation_rad` from x. kGeneral: any convex counter-clockwise `polygon`. All centred at `center`.
struct SectionShape {
  enum class Kind { kRectangle, kRegular, kGeneral };
  Kind kind = Kind::kRegular;
  int sides = 4;
  double apothem_m = 0.01;
  double width_m = 0, depth_m = 0;
  double rotation_rad = 0;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Polygon2 polygon;
};
SectionShape RegularSection(int sides, double apothem_m);
SectionShape RectangleSection(double width_m, double depth_m);
SectionShape GeneralSection(const Polygon2& polygon);

// The shape's polygon, counter-clockwise, facet 0 first (facet 0 of a rectangle is its +x side).
Polygon2 ToPolygon(const SectionShape& shape);
// The shape with every facet moved outward by `delta_m` (inward when negative): the same facet
// count and normals. Throws std::invalid_argument if a facet would vanish.
SectionShape Offset(const SectionShape& shape, double delta_m);

// Outer layer of the staircase used for acute vertices (the triangle): vertices are truncated by at
// most 2/3 of it, i.e. 0.5 mm.
constexpr double kStaircaseOuterLayerM = 0.00075;
constexpr double kStaircaseMaxVertexTruncationM = 2.0 / 3.0 * kStaircaseOuterLayerM;

// Rectangles whose union is the shape (exactly, except at acute vertices: see section.cc):
//  - kRectangle: the rectangle.
//  - kRegular, even sides: sides/2 bars between opposite facets (one for the square).
//  - kRegular, odd sides, and kGeneral: per facet, a staircase of rectangles with the outer one on
//    the facet, reaching to the centre (one rectangle per facet for regular polygons with ≥ 5
//    sides; for the triangle the outer layer truncates each vertex by ≤ kStaircaseMaxVertexTruncationM).
// Every rectangle lies inside the polygon.
std::vector<SectionBox> Decompose(const SectionShape& shape);

// Polygon utilities.
double SignedDistance(const Polygon2& polygon, const Eigen::Vector2d& p);  // max_k n_k·p − h_k (< 0 inside)
Eigen::Vector2d FacetNormal(const Polygon2& polygon, int k);
double Area(const Polygon2& polygon);
Eigen::Vector2d Centroid(const Polygon2& polygon);
// True if counter-clockwise, convex (every turn strictly left by more than `tol` · edge lengths)
// and with at least three vertices.
bool IsConvexCcw(const Polygon2& polygon, double tol = 1e-12);
// Every facet moved outward by delta (inward when negative); throws std::invalid_argument if a
// facet vanishes or the polygon is not convex.
Polygon2 OffsetPolygon(const Polygon2& polygon, double delta_m);
// Convex hull of points, counter-clockwise, with vertices closer than `tol` to the line through
// their neighbours removed.
Polygon2 ConvexHull(std::vector<Eigen::Vector2d> points, double tol);
// Recognises a rectangle or a regular polygon: vertex positions within `tol` of the ideal shape
// (its facet 0 chosen as the facet whose normal is nearest +x). Otherwise kGeneral.
SectionShape RecogniseSection(const Polygon2& polygon, double tol);
// Extent of the polygon along the unit direction u: [min u·p, max u·p].
Eigen::Vector2d Extent(const Polygon2& polygon, const Eigen::Vector2d& u);

}  // namespace kpam2::objects
