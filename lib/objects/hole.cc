// MakeHoleFor: the hole fixture of the peg-hole category (declared in peg_hole.h).
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "objects/peg_hole.h"
#include "objects/section.h"
#include "objects/solid.h"

namespace kpam2::objects {
namespace {

using Eigen::Vector2d;

const Eigen::Vector4d kHoleColour(0.50, 0.58, 0.68, 1.0);  // grey-blue

// The ring of wall boxes around `opening` over z ∈ [z0, z1] (see MakeHoleFor's contract).
void AddWalls(const Polygon2& opening, double wall_m, double z0, double z1, std::vector<Geometry>* out) {
  const int n = static_cast<int>(opening.size());
  // Overhang past vertex k: wall · tan(φ/2), φ the turn from facet k−1's normal to facet k's.
  std::vector<double> overhang(n);
  for (int k = 0; k < n; ++k) {
    const Vector2d a = FacetNormal(opening, (k + n - 1) % n), b = FacetNormal(opening, k);
    const double phi = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
    overhang[k] = wall_m * std::tan(0.5 * phi);
  }
  for (int k = 0; k < n; ++k) {
    const Vector2d& v = opening[k];
    const Vector2d e = opening[(k + 1) % n] - v;
    const Vector2d t = e.normalized(), nk = FacetNormal(opening, k);
    const double s0 = -overhang[k], s1 = e.norm() + overhang[(k + 1) % n];
    SectionBox b;
    b.center = v + 0.5 * (s0 + s1) * t + 0.5 * wall_m * nk;
    b.angle_rad = std::atan2(nk.y(), nk.x());
    b.size = Vector2d(wall_m, s1 - s0);
    out->push_back(BoxGeometry(b, z0, z1, kHoleColour));
  }
}

}  // namespace

ObjectInstance BuildHoleFor(const ObjectInstance& peg, const HoleParams& params) {
  const std::string who = "MakeHoleFor(" + peg.name + "): ";
  if (!(params.clearance_m > 0) || !std::isfinite(params.clearance_m)) throw std::invalid_argument(who + "clearance must be positive");
  if (!(params.depth_m > 0) || !(params.wall_m > 0) || !(params.base_m > 0) || !std::isfinite(params.depth_m + params.wall_m + params.base_m)) {
    throw std::invalid_argument(who + "depth, wall and base must be positive");
  }
  if (!(params.chamfer_m >= 0) || !(params.chamfer_m < params.depth_m)) {
    throw std::invalid_argument(who + "the entry chamfer must be in [0, depth)");
  }
  if (peg.name.empty()) throw std::invalid_argument("MakeHoleFor: the peg has no name");

  // The section in the peg_end frame K: the hole's opening must sit at hole_top as the section
  // sits at peg_end.
  Isometry3 X_OPegEnd = Isometry3::Identity();
  if (auto it = peg.keypoints.find("peg_end"); it != peg.keypoints.end()) X_OPegEnd = it->second;
  if (!(X_OPegEnd.linear()(2, 2) >= std::cos(kPegAxisToleranceRad))) {
    throw std::invalid_argument(who + "peg_end's z axis is not the axis of the peg's section");
  }
  const Isometry3 X_KO = X_OPegEnd.inverse();  // K = peg_end
  Polygon2 section;
  Polygon2 section_K;
  for (const Vector2d& p : peg.section_xy) section_K.push_back((X_KO * Vector3(p.x(), p.y(), 0)).head<2>());
  // Inserted, K's y is H's −y (R_HK = Rx(π)): the opening is the section's mirror image, kept
  // counter-clockwise and starting with the image of the first facet (for a section symmetric
  // about x that is the section itself, vertex for vertex).
  const int n_section = static_cast<int>(section_K.size());
  for (int i = 0; i < n_section; ++i) {
    const Vector2d& v = section_K[((1 - i) % n_section + n_section) % n_section];
    section.emplace_back(v.x(), -v.y());
  }
  if (!IsConvexCcw(section, 1e-9) || !(Area(section) > 0)) {
    throw std::invalid_argument(who + "the peg's section is degenerate (needs a convex counter-clockwise polygon)");
  }
  const Polygon2 opening = OffsetPolygon(section, 0.5 * params.clearance_m);

  ObjectInstance hole;
  hole.name = peg.name + "_hole";
  hole.category = "hole";
  hole.rgba = kHoleColour;
  hole.section_xy = opening;
  const double c = params.chamfer_m, depth = params.depth_m;
  const int layers = ChamferLayerCount(c);
  AddWalls(opening, params.wall_m, -depth, -c, &hole.collision);
  for (int i = 0; i < layers; ++i) {
    const double h = c / layers;
    AddWalls(OffsetPolygon(opening, c - i * h), params.wall_m, -(i + 1) * h, -i * h, &hole.collision);
  }
  // The floor under the walls' footprint.
  Eigen::AlignedBox2d footprint;
  for (const Geometry& g : hole.collision) {
    for (int sx : {-1, 1}) {
      for (int sy : {-1, 1}) footprint.extend((g.X_LG * Vector3(sx * 0.5 * g.size.x(), sy * 0.5 * g.size.y(), 0)).head<2>());
    }
  }
  const SectionBox floor{footprint.center(), 0, footprint.sizes()};
  hole.collision.push_back(BoxGeometry(floor, -depth - params.base_m, -depth, kHoleColour));

  const bool keyed = peg.category == "usb_plug";
  if (keyed) {
    // The port's tongue: stands from the floor in the half of the opening that meets the plug's
    // free half (the plug's +y half in K is H's −y half), kUsbPortTongueMarginM clear of it.
    const double hx = 0.5 * kUsbShellWidthM - kUsbShellWallM - kUsbPortTongueMarginM;
    const double y0 = -(0.5 * kUsbShellDepthM - kUsbShellWallM) + kUsbPortTongueMarginM;
    const double y1 = kUsbTongueGapM - kUsbPortTongueMarginM;
    const SectionBox tongue{Vector2d(0, 0.5 * (y0 + y1)), 0, Vector2d(2 * hx, y1 - y0)};
    hole.collision.push_back(BoxGeometry(tongue, -depth, -kUsbPortTongueRecessM, Eigen::Vector4d(0.93, 0.93, 0.93, 1)));
  }
  hole.keypoints["hole_top"] = Isometry3::Identity();
  const Vector2d ex = Extent(opening, Vector2d::UnitX()), ey = Extent(opening, Vector2d::UnitY());
  hole.parameters = {
      {"clearance_m", params.clearance_m},
      {"keyed", keyed ? 1.0 : 0.0},
      {"depth_m", depth},
      {"chamfer_m", c},
      {"chamfer_layers", static_cast<double>(layers)},
      {"wall_m", params.wall_m},
      {"base_m", params.base_m},
      {"sides", static_cast<double>(opening.size())},
      {"opening_extent_x_m", ex[1] - ex[0]},
      {"opening_extent_y_m", ey[1] - ey[0]},
      {"collision_boxes", static_cast<double>(hole.collision.size())},
  };

  return hole;
}

ObjectInstance MakeHoleFor(const ObjectInstance& peg, const HoleParams& params, const std::string& out_dir) {
  ObjectInstance hole = BuildHoleFor(peg, params);
  std::vector<Solid> solids;
  for (const Geometry& g : hole.collision) solids.push_back(SolidOf(g));
  std::filesystem::create_directories(out_dir);
  const std::string base = (std::filesystem::absolute(out_dir) / hole.name).lexically_normal().string();
  hole.render_mesh_path = base + ".obj";
  WriteObjAndReload(ToMesh(solids), hole.render_mesh_path);
  WriteKeypointFile(hole.name, hole.keypoints, base + ".keypoints.json");
  return hole;
}

}  // namespace kpam2::objects
