#include "tasks/common/contact_profile.h"

#include <gtest/gtest.h>

namespace kpam2::experiment {
namespace {

Vector6 Constant(double v) { return Vector6::Constant(v); }

TEST(ContactProfiler, SamplesAreWindowMeansRelativeToTheReadingBeforeContact) {
  ContactProfiler p;
  const double dt = 0.001;
  long step = 0;
  // 0.2 s in free space (reading 3, the payload), then contact from step 200 on: the readings
  // (taken before each step) rise by 1 per ms from the step after the contact step.
  for (; step < 200; ++step) p.Add(step * dt, 0.0, Constant(3), Constant(-3));
  EXPECT_TRUE(p.profile().wrist.empty());
  p.Add(step * dt, 2.0, Constant(3), Constant(-3));  // the contact step: baseline 3 and −3
  ++step;
  for (long i = 1; step < 200 + 1000; ++step, ++i) p.Add(step * dt, 2.0, Constant(3 + i), Constant(-3 + 2 * i));
  // 1 s after contact: 10 samples; sample k is the mean of the changes i over (τ_k − 10 ms, τ_k],
  // τ_k = 0.1 (k + 1) s, i.e. i = 100(k + 1) − 9 … 100(k + 1): mean 100(k + 1) − 4.5.
  ASSERT_EQ(p.profile().wrist.size(), 9u);  // the 10th window closes only with a later step
  for (int k = 0; k < 9; ++k) {
    EXPECT_NEAR(p.profile().wrist[k][0], 100.0 * (k + 1) - 4.5, 1e-9) << k;
    EXPECT_NEAR(p.profile().keypoint[k][5], 2 * (100.0 * (k + 1) - 4.5), 1e-9) << k;
  }
  // Contact lost later does not stop the profile (it is the reading's change that is sampled), and
  // it stops at kContactProfileSamples.
  for (long i = 1000; step < 200 + 3000; ++step, ++i) p.Add(step * dt, 0.0, Constant(3), Constant(-3));
  ASSERT_EQ(p.profile().wrist.size(), static_cast<size_t>(kContactProfileSamples));
  EXPECT_NEAR(p.profile().wrist.back()[0], 0, 1e-12);
  EXPECT_EQ(p.profile().keypoint.size(), p.profile().wrist.size());
}

TEST(ContactProfiler, ForcesAtOrBelowTheOnsetAreNoContact) {
  ContactProfiler p;
  for (int step = 0; step < 2000; ++step) p.Add(step * 0.001, kContactProfileOnset_N, Constant(1), Constant(1));
  EXPECT_TRUE(p.profile().wrist.empty());
}

}  // namespace
}  // namespace kpam2::experiment
