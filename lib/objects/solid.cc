#include "objects/solid.h"

#include <filesystem>
#include <functional>
#include <stdexcept>
#include <thread>

#include <unistd.h>

namespace kpam2::objects {
namespace {

Vector3 Lift(const Eigen::Vector2d& p, double z) { return Vector3(p.x(), p.y(), z); }

// Newell's normal of a planar polygon, unit length.
Vector3 FaceNormal(const std::vector<Vector3>& face) {
  Vector3 n = Vector3::Zero();
  for (size_t i = 0; i < face.size(); ++i) n += face[i].cross(face[(i + 1) % face.size()]);
  return n.normalized();
}

// Volume V, first moment ∫p dV and second moment ∫p pᵀ dV about O of the solids.
struct Moments {
  double volume = 0;
  Vector3 first = Vector3::Zero();
  Matrix3 second = Matrix3::Zero();
};

Moments MomentsOf(const std::vector<Solid>& solids) {
  Moments m;
  for (const Solid& solid : solids) {
    if (solid.faces.empty()) continue;
    // Tetrahedra from a reference point on the solid (not O) keep cancellation small.
    const Vector3 r = solid.faces.front().front();
    for (const auto& face : solid.faces) {
      for (size_t i = 1; i + 1 < face.size(); ++i) {
        const Vector3 a = face[0] - r, b = face[i] - r, c = face[i + 1] - r;
        const double v = a.dot(b.cross(c)) / 6.0;  // signed: positive for outward-wound faces
        // Tetrahedron (0, a, b, c) about r: ∫q dV = V s/4, ∫q qᵀ dV = V/20 (Σ vᵢvᵢᵀ + s sᵀ).
        const Vector3 s = a + b + c;
        const Matrix3 qq = v / 20.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
        const Vector3 q = v * s / 4.0;
        // Shift from r to O: p = q + r.
        m.volume += v;
        m.first += q + v * r;
        m.second += qq + q * r.transpose() + r * q.transpose() + v * r * r.transpose();
      }
    }
  }
  return m;
}

}  // namespace

Solid BoxSolid(const Isometry3& X_OB, const Vector3& size) {
  const Vector3 h = 0.5 * size;
  auto corner = [&](int sx, int sy, int sz) { return X_OB * Vector3(sx * h.x(), sy * h.y(), sz * h.z()); };
  Solid s;
  s.faces = {
      {corner(1, -1, -1), corner(1, 1, -1), corner(1, 1, 1), corner(1, -1, 1)},        // +x
      {corner(-1, -1, -1), corner(-1, -1, 1), corner(-1, 1, 1), corner(-1, 1, -1)},    // −x
      {corner(-1, 1, -1), corner(-1, 1, 1), corner(1, 1, 1), corner(1, 1, -1)},        // +y
      {corner(-1, -1, -1), corner(1, -1, -1), corner(1, -1, 1), corner(-1, -1, 1)},    // −y
      {corner(-1, -1, 1), corner(1, -1, 1), corner(1, 1, 1), corner(-1, 1, 1)},        // +z
      {corner(-1, -1, -1), corner(-1, 1, -1), corner(1, 1, -1), corner(1, -1, -1)},    // −z
  };
  return s;
}

Solid LoftSolid(const std::vector<Polygon2>& rings, const std::vector<double>& z_m) {
  if (rings.size() < 2 || rings.size() != z_m.size()) throw std::invalid_argument("LoftSolid: need ≥ 2 rings and one height each");
  const size_t n = rings.front().size();
  for (size_t i = 0; i < rings.size(); ++i) {
    if (rings[i].size() != n || !IsConvexCcw(rings[i])) throw std::invalid_argument("LoftSolid: rings must be convex CCW polygons of equal size");
    if (i > 0 && !(z_m[i] > z_m[i - 1])) throw std::invalid_argument("LoftSolid: heights must increase");
  }
  Solid s;
  std::vector<Vector3> bottom, top;
  for (size_t j = n; j-- > 0;) bottom.push_back(Lift(rings.front()[j], z_m.front()));  // seen from −z
  for (size_t j = 0; j < n; ++j) top.push_back(Lift(rings.back()[j], z_m.back()));
  s.faces.push_back(bottom);
  s.faces.push_back(top);
  for (size_t i = 0; i + 1 < rings.size(); ++i) {
    for (size_t j = 0; j < n; ++j) {
      const size_t k = (j + 1) % n;
      s.faces.push_back({Lift(rings[i][j], z_m[i]), Lift(rings[i][k], z_m[i]), Lift(rings[i + 1][k], z_m[i + 1]),
                         Lift(rings[i + 1][j], z_m[i + 1])});
    }
  }
  return s;
}

double Volume(const std::vector<Solid>& solids) { return MomentsOf(solids).volume; }

SpatialInertia MassProperties(const std::vector<Solid>& solids, double density_kg_m3) {
  const Moments m = MomentsOf(solids);
  SpatialInertia inertia;
  if (!(m.volume > 0)) return inertia;
  inertia.mass = density_kg_m3 * m.volume;
  inertia.p_LCm = m.first / m.volume;
  const Matrix3 c = density_kg_m3 * (m.second - m.volume * inertia.p_LCm * inertia.p_LCm.transpose());
  inertia.I_Cm_L = c.trace() * Matrix3::Identity() - c;
  return inertia;
}

render::TriangleMesh ToMesh(const std::vector<Solid>& solids) {
  render::TriangleMesh mesh;
  for (const Solid& solid : solids) {
    for (const auto& face : solid.faces) {
      const Eigen::Vector3f n = FaceNormal(face).cast<float>();
      const auto base = static_cast<uint32_t>(mesh.vertices.size());
      for (const Vector3& p : face) {
        mesh.vertices.push_back(p.cast<float>());
        mesh.normals.push_back(n);
      }
      for (uint32_t i = 1; i + 1 < face.size(); ++i) {
        mesh.indices.insert(mesh.indices.end(), {base, base + i, base + i + 1});
      }
    }
  }
  mesh.closed = true;
  return mesh;
}

std::string TemporaryPathFor(const std::string& path) {
  return path + ".tmp." + std::to_string(::getpid()) + "." +
         std::to_string(std::hash<std::thread::id>{}(std::this_thread::get_id()));
}

render::TriangleMesh WriteObjAndReload(const render::TriangleMesh& mesh, const std::string& path) {
  // The extension matters: assimp picks its reader by it.
  const std::string tmp = TemporaryPathFor(path) + ".obj";
  render::WriteObj(mesh, tmp);
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("cannot move the mesh into place at '" + path + "'");
  }
  return render::LoadMesh(path);
}

Geometry BoxGeometry(const SectionBox& box, double z0_m, double z1_m, const Eigen::Vector4d& rgba) {
  Geometry g;
  g.shape = Geometry::Shape::kBox;
  g.size = Vector3(box.size.x(), box.size.y(), z1_m - z0_m);
  g.X_LG = Isometry3::Identity();
  g.X_LG.translate(Vector3(box.center.x(), box.center.y(), 0.5 * (z0_m + z1_m)));
  g.X_LG.rotate(Eigen::AngleAxisd(box.angle_rad, Vector3::UnitZ()));
  g.rgba = rgba;
  return g;
}

Matrix3 ClosingAlongY() { return Eigen::AngleAxisd(M_PI / 2, Vector3::UnitZ()).toRotationMatrix(); }

SectionGrasp GraspAcrossSection(const Polygon2& section, double z_m) {
  const Eigen::Vector2d ex = Extent(section, Eigen::Vector2d::UnitX());
  const Eigen::Vector2d ey = Extent(section, Eigen::Vector2d::UnitY());
  SectionGrasp g;
  g.X_OG.translation() = Vector3(0.5 * (ex[0] + ex[1]), 0.5 * (ey[0] + ey[1]), z_m);
  if (ey[1] - ey[0] < ex[1] - ex[0]) {
    g.X_OG.linear() = ClosingAlongY();
    g.width_m = ey[1] - ey[0];
  } else {
    g.width_m = ex[1] - ex[0];
  }
  return g;
}

Solid SolidOf(const Geometry& box) { return BoxSolid(box.X_LG, box.size); }

}  // namespace kpam2::objects
