// Rigid registration for the 6-DOF-pose baseline (paper Sec. III-B): Kabsch/Umeyama alignment of
// paired points (keypoints → initial pose), area-weighted sampling of a template mesh, and robust
// point-to-plane ICP of an observed cloud against the category template.
//
// Frames (local to this header, see common/notation.h for the project glossary):
//   T  the template's frame: the target cloud, its normals, and the returned poses are in T
//   S  the frame the source (observed) cloud is expressed in, e.g. the gripper G or camera C
// so X_TS maps source points into the template: p_T = X_TS * p_S. Units: m, rad.
//
// Everything here is deterministic: no threads, no global state; SampleMesh takes its seed.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/notation.h"

namespace kpam2 {

// Points with optional unit normals, both expressed in the cloud's frame.
// `normals` is either empty or has one entry per point.
struct Cloud {
  std::vector<Vector3> points;   // m
  std::vector<Vector3> normals;  // unit, outward for a sampled mesh
};

// The rigid transform X_TS minimising Σ |X_TS * p_S[i] - p_T[i]|² (Umeyama, no scale; a proper
// rotation, never a reflection). Throws std::invalid_argument if the sizes differ, there are fewer
// than 3 pairs, or either set is (numerically) collinear, i.e. the rotation is not determined.
Isometry3 AlignKabsch(const std::vector<Vector3>& p_S, const std::vector<Vector3>& p_T);

// Exactly `n` points on the surface of a triangle mesh, spread over the triangles in proportion to
// their areas (largest-remainder allocation: each triangle gets floor or ceil of n·area/total),
// uniform inside each triangle, each with its triangle's unit normal (b−a)×(c−a): outward for
// triangles wound counter-clockwise seen from outside. Zero-area triangles get no samples.
// Deterministic for a given `seed` on any platform (std::mt19937_64, no std:: distributions).
// Throws std::invalid_argument on n < 0, an index out of range, or n > 0 with zero total area.
Cloud SampleMesh(const std::vector<Vector3>& vertices, const std::vector<Eigen::Vector3i>& triangles, int n,
                 std::uint64_t seed);

// Robust loss on the point-to-plane residual r (m).
enum class IcpKernel {
  kNone,   // least squares
  kHuber,  // weight 1 for |r| ≤ scale, scale/|r| beyond: tolerant of a coarse initialisation
  kTukey,  // weight (1 − (r/scale)²)² for |r| < scale, 0 beyond: rejects residuals above scale
};

// One stage of the coarse-to-fine schedule.
struct IcpStage {
  double max_correspondence_distance_m;  // m, > 0: farther nearest template points are no match
  int source_stride = 1;  // ≥ 1: the stage uses source points 0, k, 2k, … (cheap coarse stages)
};

// ICP settings. Each stage matches every used source point to its nearest template point within
// the stage's distance and runs Gauss-Newton steps until they settle; stages run in order.
struct IcpParams {
  std::vector<IcpStage> stages = {{0.010, 8}, {0.005, 4}, {0.003, 2}, {0.002, 1}};
  int max_iterations_per_stage = 30;  // Gauss-Newton steps per stage, ≥ 1
  double trim_fraction = 0.05;        // drop this fraction of the farthest matches, [0, 1)
  IcpKernel kernel = IcpKernel::kHuber;
  double kernel_scale_m = 0.001;      // m, > 0
  // A stage ends when a step moves the matched points by less than this fraction of the stage's
  // distance (|δt| + L·|δθ|, L their RMS distance from their centroid) …
  double relative_step_tolerance = 0.02;
  // … or when the RMSE of the matches changes by less than this fraction between iterations.
  double relative_rmse_tolerance = 1e-4;
  // Acceptance, measured on the final pose at the last stage's distance with every source point.
  double min_fitness = 0.75;          // fraction of source points with a match, [0, 1]; a wrong
                                      // local minimum (e.g. slid along a prism) scores lower
  double max_rmse_m = 0.0015;         // m
  int min_correspondences = 10;       // fewer matches in any iteration stops the registration, ≥ 6
  // Moving the source centroid or turning farther than this from X_TS_init counts as diverged
  // (the keypoint alignment gives a close start; ICP only refines it).
  double max_correction_m = 0.05;     // m
  double max_correction_rad = 0.6;    // rad
};

struct IcpResult {
  Isometry3 X_TS = Isometry3::Identity();  // the estimate (the last iterate, even if not converged)
  // Enough matches throughout, no divergence, the last stage settled within its iterations,
  // fitness ≥ min_fitness and rmse_m ≤ max_rmse_m. Otherwise X_TS must not be used as a pose.
  bool converged = false;
  // Empty if converged, else the first failed condition: "too few correspondences: 3 < 10 within
  // 10 mm", "diverged: moved 61 mm / 2 deg from the initial pose", "did not settle in 30
  // iterations at 2 mm", "fitness 0.62 < 0.75", "rmse 1.7 mm > 1.5 mm".
  std::string reason;
  int iterations = 0;      // Gauss-Newton steps over all stages
  double fitness = 0;      // fraction of source points with a template point within the last distance
  double rmse_m = 0;       // RMS point-to-plane residual of those matches (m), untrimmed, unweighted
};

// A template cloud (with normals) and its k-d tree, built once (about 1 ms for 10,000 points):
// build it once per template, not per registration. Registrations are const, single-threaded,
// deterministic (bit-identical for the same input), and may run concurrently on one target.
class IcpTarget {
 public:
  // Throws std::invalid_argument if the cloud is empty, the normals are missing or not one per
  // point, or a point or normal is non-finite or a normal is zero. Normals are normalised.
  explicit IcpTarget(Cloud target_T);
  IcpTarget(IcpTarget&&) noexcept;
  IcpTarget& operator=(IcpTarget&&) noexcept;
  ~IcpTarget();

  // Point-to-plane ICP of `p_S` (source points in S; normals not needed) from X_TS_init.
  // Never throws for a registration that fails (empty source, no overlap, divergence): that is
  // reported in the result. Throws std::invalid_argument on invalid params or a non-finite point.
  IcpResult Register(const std::vector<Vector3>& p_S, const Isometry3& X_TS_init, const IcpParams& params) const;

  const Cloud& cloud() const;  // the template, in T

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace kpam2
