// The insertion agent's seat for a slide that crossed the opening: where K dipped below the line
// of its path (the surface it slid on may be perceived tilted, so the line has a slope).
#include "agent/insertion_agent.h"

#include <cmath>

#include <gtest/gtest.h>

namespace kpam2 {
namespace {

// A 20 mm slide along the lead over a surface perceived 1° tilted (K's height falls 0.35 mm over
// it), with a smooth dip of `dip_m` (2 mm wide) centred `at_m` along the slide.
std::vector<Vector3> Slide(double dip_m, double at_m) {
  std::vector<Vector3> path;
  const Vector3 lead = Vector3(1, 1, 0).normalized();
  for (int i = 0; i <= 2000; ++i) {
    const double s = 1e-5 * i;
    const double dip = dip_m * std::exp(-0.5 * std::pow((s - at_m) / 0.001, 2));
    path.push_back(s * lead + Vector3(0, 0, 0.0007 - s * std::tan(M_PI / 180) - dip));
  }
  return path;
}

TEST(InsertionAgent, TheSeatOfACrossingSlideIsWhereItDippedBelowTheSlopeOfItsPath) {
  const auto [i, below] = DeepestDipBelowLine(Slide(0.00015, 0.008));
  ASSERT_GE(i, 0);
  EXPECT_NEAR(1e-5 * i, 0.008, 2e-5);  // at the dip, not at the path's lowest point (its end)
  // The line is fitted through the dip too, so it reads a little less than the dip's 0.15 mm.
  EXPECT_GT(below, 0.00012);
  EXPECT_LT(below, 0.00016);
}

TEST(InsertionAgent, ASlideOverAFlatTiltedSurfaceHasNoDip) {
  EXPECT_LT(DeepestDipBelowLine(Slide(0, 0.008)).second, 1e-9);
  EXPECT_EQ(DeepestDipBelowLine({Vector3::Zero(), Vector3::UnitX()}).first, -1);
}

}  // namespace
}  // namespace kpam2
