// The contact wrench profile of one trial (the paper's Fig. 6), sampled in the control loop: what
// the wrist sensor read and what the agent got re-expressed at the keypoint, from the trial's
// first contact on. The first contact is taken from the simulation (scoring side only: nothing
// flows back into the trial).
#pragma once

#include "results/trial_record.h"

namespace kpam2::experiment {

class ContactProfiler {
 public:
  // One control step: t_s its start time, F_S_S and F_K_K the readings taken before it (the wrist
  // sensor's [τ; f] at S in S, the agent's at K in K), contact_N the net contact force on the tool
  // side after it. The first step with contact_N above kContactProfileOnset_N is the contact
  // step; its readings (taken before the contact) are the baseline every sample is relative to.
  void Add(double t_s, double contact_N, const Vector6& F_S_S, const Vector6& F_K_K);

  // The samples so far (a window the trial ended in is dropped).
  const ContactProfile& profile() const { return profile_; }

 private:
  double WindowEnd() const;
  void CloseWindow();

  bool started_ = false, stopped_ = false;
  double t_contact_s_ = 0;
  Vector6 base_S_ = Vector6::Zero(), base_K_ = Vector6::Zero();
  Vector6 sum_S_ = Vector6::Zero(), sum_K_ = Vector6::Zero();
  int count_ = 0;
  ContactProfile profile_;
};

}  // namespace kpam2::experiment
