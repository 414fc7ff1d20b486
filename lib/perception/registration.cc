#include "perception/registration.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>

#include "perception/point_kd_tree.h"

namespace kpam2 {
namespace {

std::string Format(const char* fmt, ...) {
  char buf[256];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof(buf), fmt, args);
  va_end(args);
  return buf;
}

bool AllFinite(const std::vector<Vector3>& v) {
  return std::all_of(v.begin(), v.end(), [](const Vector3& p) { return p.allFinite(); });
}

// Uniform in [0, 1) from the top 53 bits: the same sequence on every standard library.
double Uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// True if the points spread in at least two directions (not all on one line).
bool SpreadsInAPlane(const std::vector<Vector3>& p, const Vector3& centroid) {
  Matrix3 scatter = Matrix3::Zero();
  for (const Vector3& x : p) scatter += (x - centroid) * (x - centroid).transpose();
  const Vector3 ev = Eigen::SelfAdjointEigenSolver<Matrix3>(scatter, Eigen::EigenvaluesOnly).eigenvalues();
  return ev[2] > 0 && ev[1] > 1e-12 * ev[2];  // ascending order
}

Matrix3 Orthonormalised(const Matrix3& R) { return Quaternion(R).normalized().toRotationMatrix(); }

double RotationAngle(const Matrix3& R) { return Eigen::AngleAxisd(R).angle(); }

void Validate(const IcpParams& p) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("IcpParams: ") + what);
  };
  require(!p.stages.empty(), "stages is empty");
  for (const IcpStage& s : p.stages) {
    require(std::isfinite(s.max_correspondence_distance_m) && s.max_correspondence_distance_m > 0,
            "stages[].max_correspondence_distance_m must be finite and > 0");
    require(s.source_stride >= 1, "stages[].source_stride must be >= 1");
  }
  require(p.max_iterations_per_stage >= 1, "max_iterations_per_stage must be >= 1");
  require(p.trim_fraction >= 0 && p.trim_fraction < 1, "trim_fraction must be in [0, 1)");
  require(p.kernel_scale_m > 0, "kernel_scale_m must be > 0");
  require(p.relative_step_tolerance >= 0, "relative_step_tolerance must be >= 0");
  require(p.relative_rmse_tolerance >= 0, "relative_rmse_tolerance must be >= 0");
  require(p.min_fitness >= 0 && p.min_fitness <= 1, "min_fitness must be in [0, 1]");
  require(p.max_rmse_m > 0, "max_rmse_m must be > 0");
  require(p.min_correspondences >= 6, "min_correspondences must be >= 6 (six unknowns)");
  require(p.max_correction_m > 0 && p.max_correction_rad > 0, "max_correction_m/_rad must be > 0");
}

double KernelWeight(IcpKernel kernel, double scale, double r) {
  const double a = std::abs(r);
  switch (kernel) {
    case IcpKernel::kNone:
      return 1.0;
    case IcpKernel::kHuber:
      return a <= scale ? 1.0 : scale / a;
    case IcpKernel::kTukey: {
      if (a >= scale) return 0.0;
      const double u = 1.0 - (r / scale) * (r / scale);
      return u * u;
    }
  }
  return 1.0;
}

}  // namespace

Isometry3 AlignKabsch(const std::vector<Vector3>& p_S, const std::vector<Vector3>& p_T) {
  if (p_S.size() != p_T.size()) throw std::invalid_argument("AlignKabsch: point sets differ in size");
  if (p_S.size() < 3) throw std::invalid_argument("AlignKabsch: needs at least 3 point pairs");
  if (!AllFinite(p_S) || !AllFinite(p_T)) throw std::invalid_argument("AlignKabsch: non-finite point");
  const double inv_n = 1.0 / static_cast<double>(p_S.size());
  Vector3 c_S = Vector3::Zero(), c_T = Vector3::Zero();
  for (size_t i = 0; i < p_S.size(); ++i) {
    c_S += p_S[i];
    c_T += p_T[i];
  }
  c_S *= inv_n;
  c_T *= inv_n;
  if (!SpreadsInAPlane(p_S, c_S) || !SpreadsInAPlane(p_T, c_T))
    throw std::invalid_argument("AlignKabsch: points are collinear or coincident, the rotation is not determined");
  Matrix3 H = Matrix3::Zero();  // Σ (p_S − c_S)(p_T − c_T)ᵀ
  for (size_t i = 0; i < p_S.size(); ++i) H += (p_S[i] - c_S) * (p_T[i] - c_T).transpose();
  const Eigen::JacobiSVD<Matrix3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Matrix3 D = Matrix3::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  Isometry3 X_TS = Isometry3::Identity();
  X_TS.linear() = svd.matrixV() * D * svd.matrixU().transpose();
  X_TS.translation() = c_T - X_TS.linear() * c_S;
  return X_TS;
}

Cloud SampleMesh(const std::vector<Vector3>& vertices, const std::vector<Eigen::Vector3i>& triangles, int n,
                 std::uint64_t seed) {
  if (n < 0) throw std::invalid_argument("SampleMesh: n < 0");
  const int nv = static_cast<int>(vertices.size());
  std::vector<double> area(triangles.size());
  std::vector<Vector3> normal(triangles.size(), Vector3::Zero());
  double total = 0;
  for (size_t t = 0; t < triangles.size(); ++t) {
    const Eigen::Vector3i& f = triangles[t];
    if ((f.array() < 0).any() || (f.array() >= nv).any())
      throw std::invalid_argument(Format("SampleMesh: triangle %zu has a vertex index out of range", t));
    const Vector3 cross = (vertices[f[1]] - vertices[f[0]]).cross(vertices[f[2]] - vertices[f[0]]);
    area[t] = 0.5 * cross.norm();
    if (!std::isfinite(area[t])) throw std::invalid_argument("SampleMesh: non-finite vertex");
    if (area[t] > 0) normal[t] = cross.normalized();
    total += area[t];
  }
  Cloud out;
  if (n == 0) return out;
  if (!(total > 0)) throw std::invalid_argument("SampleMesh: the mesh has no area");

  // Largest-remainder allocation of the n samples over the triangles; ties go to the lower index.
  std::vector<int> count(triangles.size());
  std::vector<double> remainder(triangles.size());
  int allocated = 0;
  for (size_t t = 0; t < triangles.size(); ++t) {
    const double exact = n * (area[t] / total);
    count[t] = static_cast<int>(std::floor(exact));
    remainder[t] = exact - count[t];
    allocated += count[t];
  }
  std::vector<size_t> order(triangles.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return remainder[a] > remainder[b]; });
  for (size_t k = 0; allocated < n; ++k, ++allocated) ++count[order[k % order.size()]];

  std::mt19937_64 rng(seed);
  out.points.reserve(n);
  out.normals.reserve(n);
  for (size_t t = 0; t < triangles.size(); ++t) {
    const Vector3& a = vertices[triangles[t][0]];
    const Vector3 ab = vertices[triangles[t][1]] - a;
    const Vector3 ac = vertices[triangles[t][2]] - a;
    for (int k = 0; k < count[t]; ++k) {
      double u = Uniform01(rng), v = Uniform01(rng);
      if (u + v > 1) {  // fold the far half of the parallelogram back into the triangle
        u = 1 - u;
        v = 1 - v;
      }
      out.points.push_back(a + u * ab + v * ac);
      out.normals.push_back(normal[t]);
    }
  }
  return out;
}

struct IcpTarget::Impl {
  explicit Impl(Cloud c) : cloud(std::move(c)), tree(cloud.points) {}
  Cloud cloud;
  PointKdTree tree;
};

IcpTarget::IcpTarget(Cloud target_T) {
  if (target_T.points.empty()) throw std::invalid_argument("IcpTarget: empty template cloud");
  if (target_T.normals.size() != target_T.points.size())
    throw std::invalid_argument("IcpTarget: the template needs one normal per point");
  if (!AllFinite(target_T.points) || !AllFinite(target_T.normals))
    throw std::invalid_argument("IcpTarget: non-finite point or normal");
  for (Vector3& nrm : target_T.normals) {
    const double len = nrm.norm();
    if (!(len > 0)) throw std::invalid_argument("IcpTarget: zero normal");
    nrm /= len;
  }
  impl_ = std::make_unique<Impl>(std::move(target_T));
}

IcpTarget::IcpTarget(IcpTarget&&) noexcept = default;
IcpTarget& IcpTarget::operator=(IcpTarget&&) noexcept = default;
IcpTarget::~IcpTarget() = default;

const Cloud& IcpTarget::cloud() const { return impl_->cloud; }

IcpResult IcpTarget::Register(const std::vector<Vector3>& p_S, const Isometry3& X_TS_init,
                              const IcpParams& params) const {
  Validate(params);
  if (!AllFinite(p_S)) throw std::invalid_argument("IcpTarget::Register: non-finite source point");
  if (!X_TS_init.matrix().allFinite()) throw std::invalid_argument("IcpTarget::Register: non-finite X_TS_init");
  if (p_S.size() >= PointKdTree::kNone) throw std::invalid_argument("IcpTarget::Register: too many source points");
  const std::vector<Vector3>& p_T = impl_->cloud.points;
  const std::vector<Vector3>& n_T = impl_->cloud.normals;
  const size_t n = p_S.size();

  Vector3 c_S = Vector3::Zero();  // the source centroid: divergence is measured by its motion
  for (const Vector3& p : p_S) c_S += p;
  if (n > 0) c_S /= static_cast<double>(n);

  Isometry3 X_TS = Isometry3::Identity();
  X_TS.linear() = Orthonormalised(X_TS_init.linear());
  X_TS.translation() = X_TS_init.translation();

  // What the last tree query for a source point found: its two nearest template points from
  // where it was then (q_T), and clear_m, a distance within which no template point but the first
  // lay. After a motion δ every point but the first is at least clear_m − δ away, so the first is
  // still the nearest while it is closer than that: no new query is needed (the answer is exact).
  struct Query {
    Vector3 q_T = Vector3::Zero();
    double clear_m = -1;  // < 0: never queried
    std::uint32_t nearest[2] = {PointKdTree::kNone, PointKdTree::kNone};
  };
  // Per-registration buffers, sized once: no allocation inside the iterations.
  std::vector<Query> last(n);
  std::vector<std::uint32_t> match(n, PointKdTree::kNone);  // template index of each source point
  std::vector<double> d2(n);                                 // its squared distance (m²)
  std::vector<Vector3> q(n);                                 // source points in T at the estimate
  std::vector<std::uint32_t> matched;                        // source indices with a match
  std::vector<double> scratch;
  matched.reserve(n);
  scratch.reserve(n);

  // Matches source points 0, stride, 2·stride, … at the current estimate to their nearest template
  // points within d_max; fills `matched`. Exact nearest neighbours, queried only when needed.
  auto find_matches = [&](double d_max, int stride) {
    const Matrix3 R = X_TS.linear();
    const Vector3 t = X_TS.translation();
    const double d2_max = d_max * d_max;
    matched.clear();
    for (size_t i = 0; i < n; i += stride) {
      q[i] = R * p_S[i] + t;
      Query& last_i = last[i];
      const double margin = last_i.clear_m - (q[i] - last_i.q_T).norm();
      bool known = false;
      if (last_i.nearest[0] != PointKdTree::kNone) {
        d2[i] = (q[i] - p_T[last_i.nearest[0]]).squaredNorm();
        known = margin > 0 && d2[i] < margin * margin;
      } else {
        d2[i] = d2_max;
        known = margin >= d_max;
      }
      if (!known) {
        const PointKdTree::Two two = impl_->tree.NearestTwo(q[i], d2_max, last_i.nearest);
        last_i.q_T = q[i];
        last_i.clear_m = std::sqrt(two.d2[1]);  // the second's distance, or d_max if none
        last_i.nearest[0] = two.index[0];
        last_i.nearest[1] = two.index[1];
        d2[i] = two.d2[0];
      }
      match[i] = last_i.nearest[0] != PointKdTree::kNone && d2[i] < d2_max ? last_i.nearest[0] : PointKdTree::kNone;
      if (match[i] != PointKdTree::kNone) matched.push_back(static_cast<std::uint32_t>(i));
    }
    return matched.size();
  };
  auto residual = [&](std::uint32_t i) { return n_T[match[i]].dot(q[i] - p_T[match[i]]); };
  auto too_few = [&](size_t found, double d_max) {
    return Format("too few correspondences: %zu < %d within %.3g mm", found, params.min_correspondences, d_max * 1e3);
  };

  IcpResult result;
  std::string failure;
  const size_t last_stage = params.stages.size() - 1;
  for (size_t stage = 0; stage <= last_stage && failure.empty(); ++stage) {
    const double d_max = params.stages[stage].max_correspondence_distance_m;
    const int stride = params.stages[stage].source_stride;
    double previous_rmse = std::numeric_limits<double>::infinity();
    bool settled = false;
    for (int it = 0; it < params.max_iterations_per_stage && !settled; ++it) {
      const size_t found = find_matches(d_max, stride);
      if (found < static_cast<size_t>(params.min_correspondences)) {
        failure = too_few(found, d_max);
        break;
      }
      // Trimming: keep the (1 − trim_fraction) closest matches (and at least min_correspondences).
      double d2_keep = d_max * d_max;
      if (params.trim_fraction > 0) {
        const size_t keep = std::max<size_t>(params.min_correspondences,
                                             static_cast<size_t>(std::ceil((1 - params.trim_fraction) * found)));
        if (keep < found) {
          scratch.clear();
          for (std::uint32_t i : matched) scratch.push_back(d2[i]);
          std::nth_element(scratch.begin(), scratch.begin() + (keep - 1), scratch.end());
          d2_keep = scratch[keep - 1];
        }
      }
      size_t used = 0;
      Vector3 c = Vector3::Zero();
      for (std::uint32_t i : matched) {
        if (d2[i] > d2_keep) continue;
        matched[used++] = i;
        c += q[i];
      }
      matched.resize(used);
      c /= static_cast<double>(used);
      double radius2 = 0;  // mean squared lever of the matches about c: scales the rotation unknowns
      for (std::uint32_t i : matched) radius2 += (q[i] - c).squaredNorm();
      const double L = std::sqrt(radius2 / used) + 1e-9;

      // Gauss-Newton on r = n·(q − p_T) for a small motion about c: q' = c + (I + [ω]×)(q − c) + δt,
      // unknowns x = [L ω; δt], Jacobian row [(q − c) × n / L; n].
      Matrix6 H = Matrix6::Zero();
      Vector6 g = Vector6::Zero();
      double sum_r2 = 0;
      for (std::uint32_t i : matched) {
        const Vector3& nrm = n_T[match[i]];
        const double r = residual(i);
        const double w = KernelWeight(params.kernel, params.kernel_scale_m, r);
        Vector6 J;
        J << (q[i] - c).cross(nrm) / L, nrm;
        H.noalias() += (w * J) * J.transpose();
        g += (w * r) * J;
        sum_r2 += r * r;
      }
      const double rmse = std::sqrt(sum_r2 / used);
      // Pseudo-inverse: directions the geometry does not constrain (a plane slides) stay put.
      const Eigen::SelfAdjointEigenSolver<Matrix6> eig(H);
      const Vector6& lambda = eig.eigenvalues();
      Vector6 y = -(eig.eigenvectors().transpose() * g);
      for (int k = 0; k < 6; ++k) y[k] = lambda[k] > 1e-9 * lambda[5] ? y[k] / lambda[k] : 0.0;
      const Vector6 x = eig.eigenvectors() * y;
      const Vector3 omega = x.head<3>() / L;
      const Vector3 dt = x.tail<3>();

      const double angle = omega.norm();
      const Matrix3 R_step =
          angle > 0 ? Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix() : Matrix3::Identity();
      Isometry3 X_step = Isometry3::Identity();
      X_step.linear() = R_step;
      X_step.translation() = c + dt - R_step * c;
      X_TS = X_step * X_TS;
      X_TS.linear() = Orthonormalised(X_TS.linear());
      ++result.iterations;

      if (!X_TS.matrix().allFinite()) {
        failure = "diverged: non-finite estimate";
        break;
      }
      const double moved_m = (X_TS * c_S - X_TS_init * c_S).norm();
      const double turned_rad = RotationAngle(X_TS.linear() * X_TS_init.linear().transpose());
      if (moved_m > params.max_correction_m || turned_rad > params.max_correction_rad) {
        failure = Format("diverged: moved %.3g mm / %.3g deg from the initial pose", moved_m * 1e3,
                         turned_rad * 180 / M_PI);
        break;
      }
      settled = dt.norm() + L * angle < params.relative_step_tolerance * d_max ||
                std::abs(previous_rmse - rmse) < params.relative_rmse_tolerance * previous_rmse;
      previous_rmse = rmse;
    }
    if (failure.empty() && !settled && stage == last_stage)
      failure = Format("did not settle in %d iterations at %.3g mm", params.max_iterations_per_stage, d_max * 1e3);
  }

  // Acceptance on the final estimate at the last distance: every source point, every match counts.
  const double d_final = params.stages[last_stage].max_correspondence_distance_m;
  const size_t found = find_matches(d_final, 1);
  double sum_r2 = 0;
  for (std::uint32_t i : matched) sum_r2 += residual(i) * residual(i);
  result.X_TS = X_TS;
  result.fitness = n > 0 ? static_cast<double>(found) / n : 0.0;
  result.rmse_m = found > 0 ? std::sqrt(sum_r2 / found) : 0.0;
  if (failure.empty() && found < static_cast<size_t>(params.min_correspondences)) failure = too_few(found, d_final);
  if (failure.empty() && result.fitness < params.min_fitness)
    failure = Format("fitness %.3g < %.3g", result.fitness, params.min_fitness);
  if (failure.empty() && result.rmse_m > params.max_rmse_m)
    failure = Format("rmse %.3g mm > %.3g mm", result.rmse_m * 1e3, params.max_rmse_m * 1e3);
  result.converged = failure.empty();
  result.reason = failure;
  return result;
}

}  // namespace kpam2
