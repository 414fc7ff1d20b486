#include "report/wrench_spread.h"

#include <gtest/gtest.h>

#include <cmath>

namespace kpam2::experiment {
namespace {

// A record of `task`/`method` whose contact profile is, at every sample, the wrench of a force
// f_W applied at a point r from the wrist (torque r × f) and the same force at the keypoint with
// torque tau_K.
TrialRecord WithProfile(int trial, const std::string& method, const Vector3& r, const Vector3& f, const Vector3& tau_K,
                        int samples = kContactProfileSamples) {
  TrialRecord rec;
  rec.trial = trial;
  rec.id = method + "/" + std::to_string(trial);
  rec.task = "peg_hole";
  rec.method = method;
  rec.instance = "peg_" + std::to_string(trial);
  rec.success = true;
  Vector6 wrist, keypoint;
  wrist << r.cross(f), f;
  keypoint << tau_K, f;
  rec.contact_profile.wrist.assign(samples, wrist);
  rec.contact_profile.keypoint.assign(samples, keypoint);
  return rec;
}

TEST(WrenchSpread, LeverArmsThatVaryWithTheGraspSpreadTheWristTorqueNotTheKeypointOne) {
  // Four pegs pressed on with the same 10 N along −z at the tip; the tip lies 0.10, 0.12, 0.14 and
  // 0.16 m below the wrist and 0–3 mm off its axis (different lengths and grasps).
  const Vector3 f(0, 0, 10);
  std::vector<TrialRecord> rs;
  for (int i = 0; i < 4; ++i) rs.push_back(WithProfile(i, "closed_loop", Vector3(0.001 * i, 0, -0.10 - 0.02 * i), f, Vector3::Zero()));
  const std::vector<WrenchSpread> w = CalcWrenchSpreads(rs);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].trials, 4);
  EXPECT_EQ(w[0].samples, kContactProfileSamples);
  // The same force in every trial: no force spread in either reading.
  EXPECT_NEAR(w[0].wrist_force, 0, 1e-12);
  EXPECT_NEAR(w[0].keypoint_force, 0, 1e-12);
  // Wrist torque r × f = (0, −10 r_x, 0): values 0, −0.01, −0.02, −0.03 N·m; spread = their
  // population σ, scale = their RMS.
  const double var = (0.015 * 0.015 + 0.005 * 0.005) * 2 / 4;  // about their mean, −0.015
  const double rms = std::sqrt((0.0001 + 0.0004 + 0.0009) / 4);
  EXPECT_NEAR(w[0].wrist_torque_Nm, std::sqrt(var), 1e-9);
  EXPECT_NEAR(w[0].wrist_torque, std::sqrt(var) / rms, 1e-9);
  EXPECT_NEAR(w[0].keypoint_torque, 0, 1e-12);  // at the keypoint: no lever arm, alike
  EXPECT_NE(FormatWrenchSpreadMarkdown(rs).find("torque smaller, force alike"), std::string::npos)
      << FormatWrenchSpreadMarkdown(rs);
}

TEST(WrenchSpread, ForcesSeenInFramesTurnedWithTheGraspSpreadMoreThanInTheKeypointFrame) {
  // The same 10 N push along the keypoint's axis, seen in a wrist frame rolled by 0, 5, 10, 15°.
  std::vector<TrialRecord> rs;
  for (int i = 0; i < 4; ++i) {
    const double a = 5.0 * i * M_PI / 180;
    TrialRecord rec = WithProfile(i, "closed_loop", Vector3::Zero(), Vector3(0, 0, 10), Vector3::Zero());
    for (auto& x : rec.contact_profile.wrist) x.tail<3>() = Vector3(10 * std::sin(a), 0, 10 * std::cos(a));
    rs.push_back(rec);
  }
  const WrenchSpread w = CalcWrenchSpreads(rs).at(0);
  EXPECT_GT(w.wrist_force, 0.05);
  EXPECT_NEAR(w.keypoint_force, 0, 1e-12);
}

TEST(WrenchSpread, FewerThanThreeProfilesAtATimeGiveNoFigure) {
  std::vector<TrialRecord> rs;
  rs.push_back(WithProfile(0, "open_loop", Vector3(0, 0, -0.1), Vector3(0, 0, 5), Vector3::Zero()));
  rs.push_back(WithProfile(1, "open_loop", Vector3(0, 0, -0.1), Vector3(0, 0, 5), Vector3::Zero()));
  // A third trial whose contact lasted two samples: only the first two sample times have three.
  rs.push_back(WithProfile(2, "open_loop", Vector3(0.01, 0, -0.1), Vector3(0, 0, 5), Vector3::Zero(), 2));
  TrialRecord none = rs[0];  // no contact: not counted
  none.trial = 3;
  none.id = "open_loop/3";
  none.contact_profile = {};
  rs.push_back(none);
  WrenchSpread w = CalcWrenchSpreads(rs).at(0);
  EXPECT_EQ(w.trials, 3);
  EXPECT_EQ(w.samples, 2);
  rs.erase(rs.begin() + 2);
  w = CalcWrenchSpreads(rs).at(0);
  EXPECT_EQ(w.trials, 2);
  EXPECT_EQ(w.samples, 0);
  EXPECT_NE(FormatWrenchSpreadMarkdown(rs).find("| 2 | — | — |"), std::string::npos) << FormatWrenchSpreadMarkdown(rs);
  EXPECT_NE(FormatWrenchSpreadCsv(rs).find("peg_hole,open_loop,2,0,,,,,,,,\n"), std::string::npos)
      << FormatWrenchSpreadCsv(rs);
}

TEST(WrenchSpread, NoProfilesNoSection) {
  TrialRecord r;
  r.id = "closed_loop/0";
  r.task = "wiping";
  r.method = "closed_loop";
  EXPECT_EQ(FormatWrenchSpreadMarkdown({r}), "");
}

}  // namespace
}  // namespace kpam2::experiment
