#include "perception/registration.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "perception/registration_fixtures.h"

namespace kpam2 {
namespace {

using fixtures::Box;
using fixtures::Corrupt;
using fixtures::FacingPoints;
using fixtures::PegKeypoints;
using fixtures::PegTemplate;
using fixtures::PegWithHandle;
using fixtures::PointError;
using fixtures::RandomOffset;
using fixtures::RotationError;
using fixtures::SampleUnionSurface;
using fixtures::Thinned;
using fixtures::Transformed;
using fixtures::TranslationError;

constexpr double kDeg = M_PI / 180;

Isometry3 Pose(const Vector3& axis, double angle_rad, const Vector3& p) {
  Isometry3 X = Isometry3::Identity();
  X.linear() = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  X.translation() = p;
  return X;
}

TEST(AlignKabsch, RecoversAKnownTransformExactly) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  const Isometry3 X_TS = Pose(Vector3(1, -2, 0.5), 2.0, Vector3(0.3, -0.1, 0.7));
  for (int n : {3, 4, 20}) {
    std::vector<Vector3> p_S;
    for (int i = 0; i < n; ++i) p_S.emplace_back(u(rng), u(rng), n == 4 ? 0.0 : u(rng));  // n = 4: coplanar
    const Isometry3 X = AlignKabsch(p_S, Transformed(X_TS, p_S));
    EXPECT_LT((X.matrix() - X_TS.matrix()).cwiseAbs().maxCoeff(), 1e-9) << n << " points";
    EXPECT_NEAR(X.linear().determinant(), 1.0, 1e-12);  // a rotation, not a reflection
  }
}

TEST(AlignKabsch, RejectsInputThatDoesNotDetermineTheRotation) {
  const std::vector<Vector3> line = {Vector3(0, 0, 0), Vector3(0.01, 0, 0), Vector3(0.03, 0, 0)};
  const std::vector<Vector3> triangle = {Vector3(0, 0, 0), Vector3(0.01, 0, 0), Vector3(0, 0.01, 0)};
  EXPECT_THROW(AlignKabsch(line, line), std::invalid_argument);
  EXPECT_THROW(AlignKabsch({triangle[0], triangle[1]}, {triangle[0], triangle[1]}), std::invalid_argument);
  EXPECT_THROW(AlignKabsch(triangle, line), std::invalid_argument);
  EXPECT_THROW(AlignKabsch(triangle, {triangle[0], triangle[1]}), std::invalid_argument);
  EXPECT_NO_THROW(AlignKabsch(triangle, triangle));
}

TEST(SampleMesh, BoxPointsLieOnItsFacesWithOutwardNormalsInProportionToArea) {
  const Box box{Vector3(0.1, -0.2, 0.3), Vector3(0.010, 0.020, 0.040)};
  const fixtures::Mesh mesh = fixtures::BoxesMesh({box});
  const int n = 7000;
  const Cloud c = SampleMesh(mesh.vertices, mesh.triangles, n, 42);
  ASSERT_EQ(c.points.size(), static_cast<size_t>(n));
  ASSERT_EQ(c.normals.size(), static_cast<size_t>(n));
  const Vector3 h = 0.5 * box.size;
  const double area = 2 * (box.size.x() * box.size.y() + box.size.y() * box.size.z() + box.size.z() * box.size.x());
  int count[3][2] = {{0, 0}, {0, 0}, {0, 0}};
  for (int i = 0; i < n; ++i) {
    const Vector3 d = c.points[i] - box.center;
    int axis = -1;
    for (int a = 0; a < 3; ++a)
      if (std::abs(std::abs(d[a]) - h[a]) < 1e-12) axis = a;
    ASSERT_GE(axis, 0) << "point " << i << " is not on a face";
    EXPECT_TRUE(((d.cwiseAbs() - h).array() <= 1e-12).all()) << "point " << i << " is off the box";
    const int side = d[axis] > 0 ? 1 : 0;
    const Vector3 outward = Vector3::Unit(axis) * (side ? 1.0 : -1.0);
    EXPECT_LT((c.normals[i] - outward).norm(), 1e-12) << "point " << i;
    ++count[axis][side];
  }
  for (int a = 0; a < 3; ++a) {
    const double face_area = box.size[(a + 1) % 3] * box.size[(a + 2) % 3];
    for (int side = 0; side < 2; ++side)  // two triangles per face, each gets floor or ceil
      EXPECT_NEAR(count[a][side], n * face_area / area, 2.0) << "axis " << a << " side " << side;
  }
  // Uniform inside a face: the mean of a face's samples is its centre (σ of the mean ≈ 0.12 mm).
  Vector3 mean = Vector3::Zero();
  int k = 0;
  for (int i = 0; i < n; ++i)
    if (c.normals[i].z() > 0.5) mean += c.points[i], ++k;
  mean /= k;
  EXPECT_LT((mean - (box.center + Vector3(0, 0, h.z()))).norm(), 0.5e-3);
}

TEST(SampleMesh, IsDeterministicForASeedAndRejectsBadMeshes) {
  const fixtures::Mesh mesh = fixtures::BoxesMesh(PegWithHandle());
  const Cloud a = SampleMesh(mesh.vertices, mesh.triangles, 1000, 7);
  const Cloud b = SampleMesh(mesh.vertices, mesh.triangles, 1000, 7);
  const Cloud c = SampleMesh(mesh.vertices, mesh.triangles, 1000, 8);
  ASSERT_EQ(a.points.size(), b.points.size());
  EXPECT_EQ(std::memcmp(a.points.data(), b.points.data(), a.points.size() * sizeof(Vector3)), 0);
  EXPECT_NE(a.points[0], c.points[0]);
  EXPECT_TRUE(SampleMesh(mesh.vertices, mesh.triangles, 0, 7).points.empty());
  EXPECT_THROW(SampleMesh(mesh.vertices, mesh.triangles, -1, 7), std::invalid_argument);
  EXPECT_THROW(SampleMesh(mesh.vertices, {Eigen::Vector3i(0, 1, 99)}, 10, 7), std::invalid_argument);
  const std::vector<Vector3> line = {Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(2, 0, 0)};
  EXPECT_THROW(SampleMesh(line, {Eigen::Vector3i(0, 1, 2)}, 10, 7), std::invalid_argument);
}

// The peg template, about 10,000 points, and observations of it in a frame S with X_TS known.
class Icp : public ::testing::Test {
 protected:
  Icp() : target_(PegTemplate()) {}

  // A second, independent sampling of the same surface (not the template's points).
  static Cloud Surface(std::uint64_t seed) { return SampleUnionSurface(PegWithHandle(), 20000, seed); }

  IcpTarget target_;
  IcpParams params_;
};

TEST_F(Icp, RecoversAKnownTransformOfAFullCloud) {
  const Isometry3 X_TS = Pose(Vector3(0.3, -1, 0.2), 4 * kDeg, Vector3(0.002, -0.001, 0.002));  // 3 mm, 4°
  const std::vector<Vector3> p_S = Transformed(X_TS.inverse(), Thinned(Surface(2).points, 5000));
  ASSERT_EQ(p_S.size(), 5000u);
  const IcpResult r = target_.Register(p_S, Isometry3::Identity(), params_);
  EXPECT_TRUE(r.converged) << r.reason;
  EXPECT_TRUE(r.reason.empty());
  EXPECT_LT(TranslationError(r.X_TS, X_TS), 0.1e-3);
  EXPECT_LT(RotationError(r.X_TS, X_TS), 0.1 * kDeg);
  for (const Vector3& p_T : PegKeypoints()) EXPECT_LT(PointError(r.X_TS, X_TS, p_T), 0.1e-3);
  EXPECT_GT(r.fitness, 0.95);
  EXPECT_LT(r.rmse_m, 0.2e-3);  // noiseless: only points within a sample spacing of an edge miss their plane
}

// The whole pipeline of the baseline: three keypoints detected with 2 mm noise give the start
// (Kabsch), then ICP on one noisy partial view with outliers, for several views.
TEST_F(Icp, PartialNoisyViewConvergesFromAKeypointInitialisation) {
  // The peg end, the top of the body and the handle's far end.
  const std::vector<Vector3> keypoints_T = {Vector3(0, 0, 0), Vector3(0, 0, 0.08), Vector3(0.026, 0.002, 0.1)};
  const Vector3 views[] = {Vector3(1, 0.3, -0.8), Vector3(-1, 0.5, -0.3), Vector3(0.2, -1, -1), Vector3(-0.4, -0.6, 0.7),
                           Vector3(0.7, 0.7, 0)};
  std::mt19937_64 rng(3);
  std::normal_distribution<double> detect(0.0, 0.002);
  int k = 0;
  for (const Vector3& view : views) {
    SCOPED_TRACE(::testing::Message() << "view " << k);
    const Isometry3 X_TS = RandomOffset(0.05, 1.0, rng);  // where the object happens to be in S
    const std::vector<Vector3> seen_T = FacingPoints(Surface(10 + k++), view.normalized(), 5000);
    const std::vector<Vector3> p_S = Transformed(X_TS.inverse(), Corrupt(seen_T, 0.5e-3, 0.03, 0.02, rng));
    std::vector<Vector3> keypoints_S = Transformed(X_TS.inverse(), keypoints_T);
    for (Vector3& p : keypoints_S) p += Vector3(detect(rng), detect(rng), detect(rng));
    const Isometry3 X_TS_init = AlignKabsch(keypoints_S, keypoints_T);
    const IcpResult r = target_.Register(p_S, X_TS_init, params_);
    EXPECT_TRUE(r.converged) << r.reason;
    for (const Vector3& p_T : PegKeypoints())  // the keypoints located through the estimate, in S
      EXPECT_LT(PointError(r.X_TS, X_TS, p_T), 1e-3) << "start was " << PointError(X_TS_init, X_TS, p_T) * 1e3 << " mm";
    EXPECT_LT(RotationError(r.X_TS, X_TS), 1 * kDeg) << "start was " << RotationError(X_TS_init, X_TS) / kDeg << " deg";
    EXPECT_GT(r.fitness, 0.8);
  }
}

// Beyond the basin of convergence (starts 10 mm and 10° off) ICP lands in wrong minima, e.g. the
// peg slid along its axis. Most are reported as not converged; a slide along the axis seen only
// from the side can score as well as the right pose, so a wrong result is accepted now and then
// (once in 24 here with clang -O1, never with gcc -O3: the path from a far start depends on
// rounding). That is why the pose pipeline starts from the keypoint detection, inside the basin.
TEST_F(Icp, FromStartsBeyondTheBasinWrongMinimaAreMostlyRejected) {
  std::mt19937_64 rng(21);
  std::normal_distribution<double> g(0.0, 1.0);
  int accepted = 0, rejected = 0, wrong = 0;
  for (int k = 0; k < 24; ++k) {
    SCOPED_TRACE(::testing::Message() << "start " << k);
    const Isometry3 X_TS = RandomOffset(0.05, 1.0, rng);
    const Vector3 view = Vector3(g(rng), g(rng), g(rng)).normalized();
    const std::vector<Vector3> p_S = Transformed(
        X_TS.inverse(), Corrupt(FacingPoints(Surface(40 + k), view, 5000), 0.5e-3, 0.02, 0.02, rng));
    const IcpResult r = target_.Register(p_S, X_TS * RandomOffset(0.010, 10 * kDeg, rng), params_);
    if (!r.converged) {
      ++rejected;
      EXPECT_FALSE(r.reason.empty());
      continue;
    }
    ++accepted;
    bool right = RotationError(r.X_TS, X_TS) < 1 * kDeg;
    for (const Vector3& p_T : PegKeypoints()) right = right && PointError(r.X_TS, X_TS, p_T) < 1e-3;
    wrong += !right;
  }
  EXPECT_GE(accepted, 12);  // most still find the right pose …
  EXPECT_GE(rejected, 1);   // … the test does see wrong minima …
  EXPECT_LE(wrong, 2);      // … and nearly all of them are rejected
}

TEST_F(Icp, StartTenCentimetresAwayIsReportedAsNotConverged) {
  const std::vector<Vector3> p_S = FacingPoints(Surface(4), Vector3(1, 0, -1).normalized(), 3000);
  const Isometry3 X_TS_init = Pose(Vector3::UnitZ(), 0, Vector3(0.1, 0, 0));
  const IcpResult r = target_.Register(p_S, X_TS_init, params_);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.reason.find("too few correspondences"), std::string::npos) << r.reason;
  EXPECT_LT(r.fitness, 0.01);
}

TEST_F(Icp, ADifferentObjectIsReportedAsNotConverged) {
  // A 60 × 60 × 5 mm plate where the peg should be: some of it lies near the peg's faces.
  const std::vector<Box> plate = {Box{Vector3(0, 0, 0.04), Vector3(0.06, 0.06, 0.005)}};
  std::mt19937_64 rng(5);
  const std::vector<Vector3> p_S =
      Corrupt(FacingPoints(SampleUnionSurface(plate, 20000, 6), Vector3(0.3, 0.2, -1).normalized(), 5000), 0.5e-3, 0,
              0, rng);
  const IcpResult r = target_.Register(p_S, Isometry3::Identity(), params_);
  EXPECT_FALSE(r.converged);
  EXPECT_FALSE(r.reason.empty());
  EXPECT_LT(r.fitness, 0.75) << r.reason;  // the plate's points mostly have no peg surface near them
}

TEST_F(Icp, SameInputGivesBitIdenticalOutput) {
  std::mt19937_64 rng(9);
  const Isometry3 X_TS = RandomOffset(0.004, 3 * kDeg, rng);
  const std::vector<Vector3> p_S =
      Transformed(X_TS.inverse(), Corrupt(FacingPoints(Surface(11), Vector3(1, 1, -1).normalized(), 5000), 0.5e-3,
                                          0.03, 0.02, rng));
  const IcpTarget other(PegTemplate());
  const IcpResult a = target_.Register(p_S, Isometry3::Identity(), params_);
  const IcpResult b = target_.Register(p_S, Isometry3::Identity(), params_);
  const IcpResult c = other.Register(p_S, Isometry3::Identity(), params_);
  for (const IcpResult* x : {&b, &c}) {
    EXPECT_EQ(std::memcmp(a.X_TS.data(), x->X_TS.data(), sizeof(double) * 16), 0);
    EXPECT_EQ(a.iterations, x->iterations);
    EXPECT_EQ(a.fitness, x->fitness);
    EXPECT_EQ(a.rmse_m, x->rmse_m);
    EXPECT_EQ(a.reason, x->reason);
  }
  EXPECT_TRUE(a.converged) << a.reason;
}

TEST_F(Icp, BadInputThrowsAndAnEmptySourceIsNotConverged) {
  Cloud no_normals = target_.cloud();
  no_normals.normals.clear();
  EXPECT_THROW(IcpTarget{no_normals}, std::invalid_argument);
  EXPECT_THROW(IcpTarget{Cloud{}}, std::invalid_argument);
  IcpParams bad = params_;
  bad.stages.clear();
  EXPECT_THROW(target_.Register({Vector3::Zero()}, Isometry3::Identity(), bad), std::invalid_argument);
  bad = params_;
  bad.trim_fraction = 1;
  EXPECT_THROW(target_.Register({Vector3::Zero()}, Isometry3::Identity(), bad), std::invalid_argument);
  EXPECT_THROW(target_.Register({Vector3(NAN, 0, 0)}, Isometry3::Identity(), params_), std::invalid_argument);
  const IcpResult r = target_.Register({}, Isometry3::Identity(), params_);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.reason.find("too few correspondences"), std::string::npos) << r.reason;
}

}  // namespace
}  // namespace kpam2
