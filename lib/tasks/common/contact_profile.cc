#include "tasks/common/contact_profile.h"

namespace kpam2::experiment {

void ContactProfiler::Add(double t_s, double contact_N, const Vector6& F_S_S, const Vector6& F_K_K) {
  if (stopped_) return;
  if (!started_) {
    if (contact_N <= kContactProfileOnset_N) return;
    started_ = true;
    t_contact_s_ = t_s;
    base_S_ = F_S_S;
    base_K_ = F_K_K;
    return;
  }
  const double tau = t_s - t_contact_s_;
  while (!stopped_ && tau > WindowEnd()) CloseWindow();
  if (stopped_) return;
  if (tau > WindowEnd() - kContactProfileWindow_s) {
    sum_S_ += F_S_S - base_S_;
    sum_K_ += F_K_K - base_K_;
    ++count_;
  }
}

// Sample k is the mean over the readings in (τ_k − window, τ_k], τ_k = (k + 1) · period after the
// contact step (1e-9 s of slack for a sum of time steps).
double ContactProfiler::WindowEnd() const {
  return static_cast<double>(profile_.wrist.size() + 1) * kContactProfilePeriod_s + 1e-9;
}

void ContactProfiler::CloseWindow() {
  if (count_ == 0) {  // no reading in the window (a control period longer than it): the profile ends
    stopped_ = true;
    return;
  }
  profile_.wrist.push_back(sum_S_ / count_);
  profile_.keypoint.push_back(sum_K_ / count_);
  sum_S_.setZero();
  sum_K_.setZero();
  count_ = 0;
  stopped_ = static_cast<int>(profile_.wrist.size()) >= kContactProfileSamples;
}

}  // namespace kpam2::experiment
