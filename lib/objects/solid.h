// Exact solids of the generated objects: closed polyhedra in the object frame O (metres), from
// which the mass properties (exact for polyhedra) and the render meshes are computed, and the
// collision boxes they are made of. Internal to kpam2_objects.
#pragma once

#include <string>
#include <vector>

#include "common/notation.h"
#include "objects/section.h"
#include "render/mesh.h"
#include "robot/robot_model.h"

namespace kpam2::objects {

// A closed polyhedron: planar faces, each counter-clockwise seen from outside, vertices in O (m).
struct Solid {
  std::vector<std::vector<Vector3>> faces;
};

// A box of full side lengths `size` (m) whose centre and axes are X_OB.
Solid BoxSolid(const Isometry3& X_OB, const Vector3& size);
// A loft through `rings` (convex counter-clockwise polygons in O's xy plane with corresponding
// vertices, all the same count) at heights `z_m` (strictly increasing), capped at both ends: a
// prism for two equal rings, a frustum for two similar ones.
Solid LoftSolid(const std::vector<Polygon2>& rings, const std::vector<double>& z_m);

// Volume (m³) of non-overlapping solids.
double Volume(const std::vector<Solid>& solids);
// Mass, centre of mass in O and rotational inertia about it, expressed in O, of non-overlapping
// solids of uniform `density_kg_m3`. Exact up to rounding (divergence theorem over tetrahedra).
SpatialInertia MassProperties(const std::vector<Solid>& solids, double density_kg_m3);

// Flat-shaded closed triangle mesh of the solids (in O).
render::TriangleMesh ToMesh(const std::vector<Solid>& solids);
// Writes `mesh` as OBJ to `path` (through a temporary file renamed into place, so that a reader
// never sees a half-written file) and reads it back with render::LoadMesh, returning what was
// read. Throws std::runtime_error naming the path on failure.
render::TriangleMesh WriteObjAndReload(const render::TriangleMesh& mesh, const std::string& path);
// A path next to `path` unique to this process and thread, for write-then-rename.
std::string TemporaryPathFor(const std::string& path);

// A parallel-jaw grasp across a prismatic `section` at height z_m (O): G's z is O's +z, G's x
// (the closing direction) O's x or y, whichever the section is narrower along (x on a tie),
// G's origin at the middle of the section's extents; `width_m` the extent along G's x.
struct SectionGrasp {
  Isometry3 X_OG = Isometry3::Identity();
  double width_m = 0;
};
SectionGrasp GraspAcrossSection(const Polygon2& section, double z_m);
// The rotation of a G whose z is O's z and whose x is O's y (else identity: x along O's x).
Matrix3 ClosingAlongY();

// The collision box of `box` extruded over z ∈ [z0, z1] (O, m).
Geometry BoxGeometry(const SectionBox& box, double z0_m, double z1_m, const Eigen::Vector4d& rgba);
// Its exact solid.
Solid SolidOf(const Geometry& box);

}  // namespace kpam2::objects
