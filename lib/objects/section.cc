#include "objects/section.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

namespace kpam2::objects {
namespace {

using Eigen::Vector2d;

double Cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }
Vector2d Rotate(const Vector2d& p, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * p.x() - s * p.y(), s * p.x() + c * p.y()};
}
Vector2d UnitAt(double angle) { return {std::cos(angle), std::sin(angle)}; }
double FacetOffset(const Polygon2& polygon, int k) { return FacetNormal(polygon, k).dot(polygon[k]); }

// An interval [lo, hi] along a facet's tangent.
struct Interval {
  double lo, hi;
};

// Per-facet staircase of rectangles, for odd regular polygons and general convex polygons.
//
// Facet k runs from v_k along the unit tangent t over length L; n is its outward normal. A point
// at tangent coordinate s and depth d (inward from the facet) is v_k + s t − d n. The facet's
// sector is the triangle (c, v_k, v_k+1) with c the centre at depth hc; the sectors of all facets
// tile the polygon, so covering each sector covers the polygon. At depth d the sector spans
// SectorChord(d) and the polygon PolyChord(d) ⊇ SectorChord(d).
//
// A layer between depths d0 < d1 is the rectangle [depths d0..d1] × (PolyChord(d0) ∩ PolyChord(d1)).
//  - Inside: the polygon is convex, so its chord at any depth in [d0, d1] contains the intersection
//    of the chords at the two ends (the chord's ends are a convex and a concave function of d).
//  - Covering its part of the sector: the sector chord shrinks with depth, so it is covered if
//    PolyChord(d0) ∩ PolyChord(d1) ⊇ SectorChord(d0), i.e. PolyChord(d1) ⊇ SectorChord(d0); the
//    depths satisfying this form an interval containing d0, and d1 is taken as its far end (found
//    by bisection), capped at hc.
// Where both vertex angles are ≥ 90° — every regular polygon with ≥ 4 sides — the first layer
// reaches the centre: one rectangle of the facet's width and depth hc (for a regular polygon
// inside because hc = a ≥ s/2). At an acute vertex (the triangle) no layer starting on the facet
// can cover the sector's corner; the outer layer is then kStaircaseOuterLayerM thick and
// truncates the vertex. For the regular triangle (apothem a, side s = 2√3 a) PolyChord(d) has
// half-width s/2 − d/√3 and the sector chord s/2 − s d/(2a), so layer [d0, d1] covers iff d1 ≤ 3 d0:
// depths 0, τ, 3τ, 9τ, … (τ the outer layer), and the uncovered corner of the outer layer is a
// triangle with vertex at the polygon's vertex and its far point at distance (2/3)τ from it.
std::vector<SectionBox> Staircase(const Polygon2& polygon, const Vector2d& c) {
  constexpr int kMaxLayers = 8;
  const int n = static_cast<int>(polygon.size());
  std::vector<SectionBox> boxes;
  for (int k = 0; k < n; ++k) {
    const Vector2d& v = polygon[k];
    const Vector2d e = polygon[(k + 1) % n] - v;
    const double length = e.norm();
    const Vector2d t = e / length;
    const Vector2d nk = FacetNormal(polygon, k);
    const double hc = nk.dot(v - c);
    const double sc = t.dot(c - v);
    const double tol = 1e-13 * length;
    auto sector_chord = [&](double d) {
      return Interval{sc * d / hc, length + (sc - length) * d / hc};
    };
    auto poly_chord = [&](double d) {
      Interval r{-1e300, 1e300};
      const Vector2d base = v - d * nk;
      for (int j = 0; j < n; ++j) {
        if (j == k) continue;
        const Vector2d nj = FacetNormal(polygon, j);
        const double a = nj.dot(t), b = FacetOffset(polygon, j) - nj.dot(base);
        if (a > 1e-15) r.hi = std::min(r.hi, b / a);
        if (a < -1e-15) r.lo = std::max(r.lo, b / a);
      }
      return r;
    };
    auto covers = [&](double d, const Interval& need) {
      const Interval have = poly_chord(d);
      return have.lo <= need.lo + tol && have.hi >= need.hi - tol;
    };
    double d0 = 0;
    for (int layer = 0; d0 < hc && layer < kMaxLayers; ++layer) {
      double d1 = hc;
      const Interval need = sector_chord(d0);
      if (layer + 1 < kMaxLayers && !covers(hc, need)) {
        double lo = d0, hi = hc;
        for (int it = 0; it < 200; ++it) {
          const double mid = 0.5 * (lo + hi);
          (covers(mid, need) ? lo : hi) = mid;
        }
        d1 = lo;
        if (d1 < d0 + 0.5 * kStaircaseOuterLayerM) d1 = std::min(hc, d0 + kStaircaseOuterLayerM);
      }
      const Interval a = poly_chord(d0), b = poly_chord(d1);
      const double s_lo = std::max({a.lo, b.lo, 0.0}), s_hi = std::min({a.hi, b.hi, length});
      SectionBox box;
      box.center = v + 0.5 * (s_lo + s_hi) * t - 0.5 * (d0 + d1) * nk;
      box.angle_rad = std::atan2(nk.y(), nk.x());
      box.size = Vector2d(d1 - d0, s_hi - s_lo);
      boxes.push_back(box);
      d0 = d1;
    }
  }
  return boxes;
}

}  // namespace

std::vector<Vector2d> Corners(const SectionBox& box) {
  std::vector<Vector2d> out;
  const Vector2d h = 0.5 * box.size;
  for (const Vector2d& q : {Vector2d(h.x(), -h.y()), Vector2d(h.x(), h.y()), Vector2d(-h.x(), h.y()),
                            Vector2d(-h.x(), -h.y())}) {
    out.push_back(box.center + Rotate(q, box.angle_rad));
  }
  return out;
}

bool Contains(const SectionBox& box, const Vector2d& p, double tol) {
  const Vector2d q = Rotate(p - box.center, -box.angle_rad);
  return std::abs(q.x()) <= 0.5 * box.size.x() + tol && std::abs(q.y()) <= 0.5 * box.size.y() + tol;
}

SectionShape RegularSection(int sides, double apothem_m) {
  if (sides < 3 || !(apothem_m > 0)) throw std::invalid_argument("RegularSection: need ≥ 3 sides and a positive apothem");
  SectionShape s;
  s.kind = SectionShape::Kind::kRegular;
  s.sides = sides;
  s.apothem_m = apothem_m;
  return s;
}

SectionShape RectangleSection(double width_m, double depth_m) {
  if (!(width_m > 0) || !(depth_m > 0)) throw std::invalid_argument("RectangleSection: sizes must be positive");
  SectionShape s;
  s.kind = SectionShape::Kind::kRectangle;
  s.sides = 4;
  s.width_m = width_m;
  s.depth_m = depth_m;
  return s;
}

SectionShape GeneralSection(const Polygon2& polygon) {
  if (!IsConvexCcw(polygon)) throw std::invalid_argument("GeneralSection: polygon is not convex and counter-clockwise");
  SectionShape s;
  s.kind = SectionShape::Kind::kGeneral;
  s.sides = static_cast<int>(polygon.size());
  s.polygon = polygon;
  s.center = Centroid(polygon);
  return s;
}

Polygon2 ToPolygon(const SectionShape& shape) {
  Polygon2 local;
  switch (shape.kind) {
    case SectionShape::Kind::kGeneral:
      return shape.polygon;
    case SectionShape::Kind::kRectangle: {
      const double w = 0.5 * shape.width_m, d = 0.5 * shape.depth_m;
      local = {{w, -d}, {w, d}, {-w, d}, {-w, -d}};
      break;
    }
    case SectionShape::Kind::kRegular: {
      const int n = shape.sides;
      const double radius = shape.apothem_m / std::cos(M_PI / n);
      for (int j = 0; j < n; ++j) local.push_back(radius * UnitAt((2 * j - 1) * M_PI / n));
      break;
    }
  }
  for (Vector2d& p : local) p = shape.center + Rotate(p, shape.rotation_rad);
  return local;
}

SectionShape Offset(const SectionShape& shape, double delta_m) {
  SectionShape s = shape;
  switch (shape.kind) {
    case SectionShape::Kind::kRegular:
      s.apothem_m += delta_m;
      if (!(s.apothem_m > 0)) throw std::invalid_argument("Offset: the polygon vanishes");
      break;
    case SectionShape::Kind::kRectangle:
      s.width_m += 2 * delta_m;
      s.depth_m += 2 * delta_m;
      if (!(s.width_m > 0) || !(s.depth_m > 0)) throw std::invalid_argument("Offset: the rectangle vanishes");
      break;
    case SectionShape::Kind::kGeneral:
      s.polygon = OffsetPolygon(shape.polygon, delta_m);
      s.center = Centroid(s.polygon);
      break;
  }
  return s;
}

std::vector<SectionBox> Decompose(const SectionShape& shape) {
  switch (shape.kind) {
    case SectionShape::Kind::kRectangle:
      return {SectionBox{shape.center, shape.rotation_rad, Vector2d(shape.width_m, shape.depth_m)}};
    case SectionShape::Kind::kRegular: {
      const int n = shape.sides;
      const double a = shape.apothem_m;
      if (n == 4) return {SectionBox{shape.center, shape.rotation_rad, Vector2d(2 * a, 2 * a)}};
      if (n % 2 == 0) {
        // Bars between opposite facets k and k + n/2: width s = 2 a tan(π/n) across, 2a along the
        // normal of facet k. Proof of exactness (for the tests and the README):
        //  - A bar's four corners ±a n_k ± (s/2) t_k are the end points of facets k and k + n/2,
        //    i.e. polygon vertices, so the bar (their convex hull) lies inside the polygon.
        //  - A polygon point p at angle β ≤ π/n from its nearest facet normal ±n_k satisfies
        //    |p| cos β = |n_k·p| ≤ a, so |t_k·p| = |p| sin β ≤ a tan β ≤ a tan(π/n) = s/2: p is
        //    in bar k. Hence the union of the n/2 bars is the polygon.
        const double s = 2 * a * std::tan(M_PI / n);
        std::vector<SectionBox> bars;
        for (int k = 0; k < n / 2; ++k) {
          bars.push_back({shape.center, shape.rotation_rad + 2 * M_PI * k / n, Vector2d(2 * a, s)});
        }
        return bars;
      }
      // Odd: facet boxes of width s and depth a to the centre (Staircase: one layer each for n ≥ 5,
      // inside because a ≥ s/2; covering because each covers its facet's sector).
      return Staircase(ToPolygon(shape), shape.center);
    }
    case SectionShape::Kind::kGeneral:
      return Staircase(shape.polygon, Centroid(shape.polygon));
  }
  return {};
}

Vector2d FacetNormal(const Polygon2& polygon, int k) {
  const Vector2d e = polygon[(k + 1) % polygon.size()] - polygon[k];
  return Vector2d(e.y(), -e.x()).normalized();
}

double SignedDistance(const Polygon2& polygon, const Vector2d& p) {
  double d = -1e300;
  for (int k = 0; k < static_cast<int>(polygon.size()); ++k) {
    d = std::max(d, FacetNormal(polygon, k).dot(p - polygon[k]));
  }
  return d;
}

double Area(const Polygon2& polygon) {
  double a = 0;
  for (size_t k = 0; k < polygon.size(); ++k) a += Cross(polygon[k], polygon[(k + 1) % polygon.size()]);
  return 0.5 * a;
}

Vector2d Centroid(const Polygon2& polygon) {
  // Relative to the first vertex, for precision far from the origin.
  const Vector2d o = polygon.front();
  Vector2d sum = Vector2d::Zero();
  double a2 = 0;
  for (size_t k = 0; k < polygon.size(); ++k) {
    const Vector2d p = polygon[k] - o, q = polygon[(k + 1) % polygon.size()] - o;
    const double w = Cross(p, q);
    a2 += w;
    sum += w * (p + q);
  }
  return o + sum / (3 * a2);
}

bool IsConvexCcw(const Polygon2& polygon, double tol) {
  const size_t n = polygon.size();
  if (n < 3) return false;
  for (size_t k = 0; k < n; ++k) {
    const Vector2d e0 = polygon[(k + 1) % n] - polygon[k];
    const Vector2d e1 = polygon[(k + 2) % n] - polygon[(k + 1) % n];
    const double l0 = e0.norm(), l1 = e1.norm();
    if (!(l0 > 0) || !(l1 > 0) || !(Cross(e0, e1) > tol * l0 * l1)) return false;
  }
  return Area(polygon) > 0;
}

Polygon2 OffsetPolygon(const Polygon2& polygon, double delta_m) {
  if (!IsConvexCcw(polygon)) throw std::invalid_argument("OffsetPolygon: polygon is not convex and counter-clockwise");
  const int n = static_cast<int>(polygon.size());
  Polygon2 out(n);
  for (int k = 0; k < n; ++k) {
    // Vertex k is where facets k−1 and k meet.
    const int j = (k + n - 1) % n;
    const Vector2d nj = FacetNormal(polygon, j), nk = FacetNormal(polygon, k);
    Eigen::Matrix2d m;
    m << nj.transpose(), nk.transpose();
    const Vector2d rhs(delta_m, delta_m);
    out[k] = polygon[k] + m.inverse() * rhs;  // the shift of the vertex, solved about the old one
  }
  for (int k = 0; k < n; ++k) {
    const Vector2d before = polygon[(k + 1) % n] - polygon[k];
    const Vector2d after = out[(k + 1) % n] - out[k];
    if (!(before.dot(after) > 0)) throw std::invalid_argument("OffsetPolygon: facet " + std::to_string(k) + " vanishes");
  }
  return out;
}

Polygon2 ConvexHull(std::vector<Vector2d> points, double tol) {
  std::sort(points.begin(), points.end(), [](const Vector2d& a, const Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return points;
  Polygon2 hull(2 * points.size());
  size_t k = 0;
  for (size_t i = 0; i < points.size(); ++i) {  // lower chain
    while (k >= 2 && Cross(hull[k - 1] - hull[k - 2], points[i] - hull[k - 2]) <= 0) --k;
    hull[k++] = points[i];
  }
  for (size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {  // upper chain
    while (k >= lower && Cross(hull[k - 1] - hull[k - 2], points[i] - hull[k - 2]) <= 0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  // Drop vertices within tol of the chord of their neighbours (float noise on a straight facet).
  bool changed = true;
  while (changed && hull.size() > 3) {
    changed = false;
    for (size_t i = 0; i < hull.size() && hull.size() > 3; ++i) {
      const Vector2d& a = hull[(i + hull.size() - 1) % hull.size()];
      const Vector2d& b = hull[(i + 1) % hull.size()];
      const double dist = std::abs(Cross(b - a, hull[i] - a)) / (b - a).norm();
      if (dist < tol) {
        hull.erase(hull.begin() + static_cast<long>(i));
        changed = true;
      }
    }
  }
  return hull;
}

SectionShape RecogniseSection(const Polygon2& polygon, double tol) {
  if (!IsConvexCcw(polygon)) throw std::invalid_argument("RecogniseSection: polygon is not convex and counter-clockwise");
  const int n = static_cast<int>(polygon.size());
  // Facet 0: the one whose normal is nearest +x.
  int first = 0;
  for (int k = 1; k < n; ++k) {
    if (FacetNormal(polygon, k).x() > FacetNormal(polygon, first).x()) first = k;
  }
  Polygon2 p(n);
  for (int k = 0; k < n; ++k) p[k] = polygon[(first + k) % n];
  const Vector2d n0 = FacetNormal(p, 0);
  const double rotation = std::atan2(n0.y(), n0.x());
  const Vector2d c = Centroid(p);
  auto matches = [&](const SectionShape& s) {
    const Polygon2 ideal = ToPolygon(s);
    for (int k = 0; k < n; ++k) {
      if ((ideal[k] - p[k]).norm() > tol) return false;
    }
    return true;
  };
  if (n == 4) {
    SectionShape r = RectangleSection(0.5 * ((p[2] - p[1]).norm() + (p[0] - p[3]).norm()),
                                      0.5 * ((p[1] - p[0]).norm() + (p[3] - p[2]).norm()));
    r.rotation_rad = rotation;
    r.center = c;
    if (matches(r)) return r;
  }
  double apothem = 0;
  for (int k = 0; k < n; ++k) apothem += FacetNormal(p, k).dot(p[k] - c) / n;
  SectionShape s = RegularSection(n, apothem);
  s.rotation_rad = rotation;
  s.center = c;
  if (matches(s)) return s;
  return GeneralSection(p);
}

Vector2d Extent(const Polygon2& polygon, const Vector2d& u) {
  Vector2d e(1e300, -1e300);
  for (const Vector2d& p : polygon) {
    e[0] = std::min(e[0], u.dot(p));
    e[1] = std::max(e[1], u.dot(p));
  }
  return e;
}

}  // namespace kpam2::objects
