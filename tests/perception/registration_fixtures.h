// Shapes and synthetic views for the registration tests and benchmark: compounds of boxes (as the
// project's pegs are), sampled on the surface of their union, partial views with sensor noise.
#pragma once

#include <random>
#include <vector>

#include "perception/registration.h"

namespace kpam2 {
namespace fixtures {

struct Box {
  Vector3 center;  // m, in T
  Vector3 size;    // m, full edge lengths
  bool ContainsStrictly(const Vector3& p) const {
    return ((p - center).cwiseAbs().array() < 0.5 * size.array()).all();
  }
};

struct Mesh {
  std::vector<Vector3> vertices;
  std::vector<Eigen::Vector3i> triangles;
};

// The boxes' triangles, wound counter-clockwise seen from outside (outward normals).
inline Mesh BoxesMesh(const std::vector<Box>& boxes) {
  Mesh m;
  for (const Box& b : boxes) {
    const int base = static_cast<int>(m.vertices.size());
    for (int i = 0; i < 8; ++i)
      m.vertices.push_back(b.center + 0.5 * Vector3((i & 1) ? b.size.x() : -b.size.x(),
                                                    (i & 2) ? b.size.y() : -b.size.y(),
                                                    (i & 4) ? b.size.z() : -b.size.z()));
    for (int axis = 0; axis < 3; ++axis) {
      for (int side = 0; side < 2; ++side) {
        // The four corners with bit `axis` == side, in cyclic order around the face.
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        const int s = side << axis;
        const int quad[4] = {s, s | (1 << u), s | (1 << u) | (1 << v), s | (1 << v)};
        Eigen::Vector3i t0(base + quad[0], base + quad[1], base + quad[2]);
        Eigen::Vector3i t1(base + quad[0], base + quad[2], base + quad[3]);
        const Vector3 outward = Vector3::Unit(axis) * (side ? 1.0 : -1.0);
        const Vector3 cross = (m.vertices[t0[1]] - m.vertices[t0[0]]).cross(m.vertices[t0[2]] - m.vertices[t0[0]]);
        if (cross.dot(outward) < 0) {
          std::swap(t0[1], t0[2]);
          std::swap(t1[1], t1[2]);
        }
        m.triangles.push_back(t0);
        m.triangles.push_back(t1);
      }
    }
  }
  return m;
}

// Samples of the boxes' surfaces that lie on the surface of their union (a point is dropped when a
// step along its normal is inside another box): about `n` points, with outward normals.
inline Cloud SampleUnionSurface(const std::vector<Box>& boxes, int n, std::uint64_t seed) {
  const Mesh m = BoxesMesh(boxes);
  const Cloud all = SampleMesh(m.vertices, m.triangles, n, seed);
  Cloud out;
  for (size_t i = 0; i < all.points.size(); ++i) {
    const Vector3 outside = all.points[i] + 1e-6 * all.normals[i];
    bool covered = false;
    for (const Box& b : boxes) covered = covered || b.ContainsStrictly(outside);
    if (covered) continue;
    out.points.push_back(all.points[i]);
    out.normals.push_back(all.normals[i]);
  }
  return out;
}

// A 20 mm square peg, 80 mm long along z from z = 0, with a box handle off its axis: no symmetry.
inline std::vector<Box> PegWithHandle() {
  return {Box{Vector3(0, 0, 0.040), Vector3(0.020, 0.020, 0.080)},
          Box{Vector3(0.008, 0.002, 0.090), Vector3(0.036, 0.012, 0.020)}};
}

// At most `max_points` of `p`, evenly spaced in its order (a sampled mesh is ordered by triangle,
// so every triangle keeps its share).
inline std::vector<Vector3> Thinned(const std::vector<Vector3>& p, size_t max_points) {
  if (p.size() <= max_points) return p;
  std::vector<Vector3> out;
  out.reserve(max_points);
  for (size_t k = 0; k < max_points; ++k) out.push_back(p[k * p.size() / max_points]);
  return out;
}

// The template of PegWithHandle(): about 10,000 points with normals (5 % of the box faces' samples
// are inside the union and dropped).
inline Cloud PegTemplate() { return SampleUnionSurface(PegWithHandle(), 10500, 1); }

// The points of `cloud` whose normals face a camera looking along `view_T` (unit, in T), i.e.
// n·view < −0.1 (grazing surfaces are not seen); evenly thinned to at most `max_points`.
inline std::vector<Vector3> FacingPoints(const Cloud& cloud, const Vector3& view_T, size_t max_points) {
  std::vector<Vector3> seen;
  for (size_t i = 0; i < cloud.points.size(); ++i)
    if (cloud.normals[i].dot(view_T) < -0.1) seen.push_back(cloud.points[i]);
  return Thinned(seen, max_points);
}

// Isotropic Gaussian noise of `sigma_m` on every point, then `outlier_fraction`·size points drawn
// uniformly in the points' bounding box grown by `margin_m`.
inline std::vector<Vector3> Corrupt(std::vector<Vector3> p, double sigma_m, double outlier_fraction, double margin_m,
                                    std::mt19937_64& rng) {
  Eigen::AlignedBox3d bounds;
  for (const Vector3& x : p) bounds.extend(x);
  std::normal_distribution<double> noise(0.0, sigma_m);
  for (Vector3& x : p) x += Vector3(noise(rng), noise(rng), noise(rng));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Vector3 lo = bounds.min() - Vector3::Constant(margin_m);
  const Vector3 span = bounds.sizes() + Vector3::Constant(2 * margin_m);
  const size_t outliers = static_cast<size_t>(outlier_fraction * p.size());
  for (size_t k = 0; k < outliers; ++k) p.push_back(lo + span.cwiseProduct(Vector3(u(rng), u(rng), u(rng))));
  return p;
}

// The pose `translation_m` along a unit axis and `angle_rad` about another, both drawn from `rng`.
inline Isometry3 RandomOffset(double translation_m, double angle_rad, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  const Vector3 dir = Vector3(g(rng), g(rng), g(rng)).normalized();
  const Vector3 axis = Vector3(g(rng), g(rng), g(rng)).normalized();
  Isometry3 X = Isometry3::Identity();
  X.linear() = Eigen::AngleAxisd(angle_rad, axis).toRotationMatrix();
  X.translation() = translation_m * dir;
  return X;
}

inline std::vector<Vector3> Transformed(const Isometry3& X_AB, const std::vector<Vector3>& p_B) {
  std::vector<Vector3> p_A;
  p_A.reserve(p_B.size());
  for (const Vector3& p : p_B) p_A.push_back(X_AB * p);
  return p_A;
}

// Position and rotation-angle error between two poses (m, rad).
inline double TranslationError(const Isometry3& a, const Isometry3& b) {
  return (a.translation() - b.translation()).norm();
}
// How far apart two estimates X_TS put a template point p_T in S (m): the error of a keypoint
// located through the estimated pose.
inline double PointError(const Isometry3& X_TS_a, const Isometry3& X_TS_b, const Vector3& p_T) {
  return (X_TS_a.inverse() * p_T - X_TS_b.inverse() * p_T).norm();
}
// The peg's end (its bottom centre, T's origin) and the handle's far end.
inline std::vector<Vector3> PegKeypoints() { return {Vector3(0, 0, 0), Vector3(0.026, 0.002, 0.1)}; }
inline double RotationError(const Isometry3& a, const Isometry3& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

}  // namespace fixtures
}  // namespace kpam2
