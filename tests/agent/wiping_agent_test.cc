// The wiping agent's interface facts: the open loop never reads the wrench; the closed loop
// switches to force control on contact and pushes towards the frame.
#include "agent/wiping_agent.h"

#include <cmath>

#include <gtest/gtest.h>

namespace kpam2 {
namespace {

// K pad down at p (in N).
AgentInput At(double t, const Vector3& p, const Vector6& F_K_K = Vector6::Zero()) {
  AgentInput in;
  in.time_s = t;
  in.dt_s = 1e-3;
  Isometry3 X_NK = Isometry3::Identity();
  X_NK.linear() = Eigen::AngleAxisd(M_PI, Vector3::UnitX()).toRotationMatrix();
  X_NK.translation() = p;
  in.keypoints_N.push_back({"pad_center", X_NK});
  in.F_K_K = F_K_K;
  return in;
}

// The wrist reading at K (in K) of a contact force pushing the pad up by f_N (N z), with the
// tool's weight: K's z is N's −z.
Vector6 UpwardContact(double f_N, double weight_N = 10.0) {
  return Spatial(Vector3::Zero(), Vector3(0, 0, weight_N - f_N));
}

TEST(WipingAgent, TheOpenLoopNeverReadsTheWrench) {
  WipingAgentParams p;
  p.force_feedback = false;
  WipingAgent quiet(p), pushed(p);
  for (int i = 0; i < 12000; ++i) {
    const double t = i * 1e-3;
    const Vector3 pos(0.0001 * std::sin(t), -0.03, 0.03 - 0.002 * t);
    const AgentOutput a = quiet.Step(At(t, pos));
    const AgentOutput b = pushed.Step(At(t, pos, UpwardContact(20.0 * std::sin(7 * t))));
    ASSERT_TRUE(a.command_N.X_WK_ref.isApprox(b.command_N.X_WK_ref)) << t;
    ASSERT_EQ(a.command_N.F_K_W, b.command_N.F_K_W);
    ASSERT_EQ(a.command_N.stiffness, b.command_N.stiffness);
    ASSERT_EQ(a.phase, b.phase);
  }
}

TEST(WipingAgent, TheOpenLoopCommandsThePadTheClosedLoopsForceDepthBelowThePerceivedSurface) {
  WipingAgentParams p;
  p.force_feedback = false;
  WipingAgent open(p);
  AgentOutput a;
  for (int i = 0; i < 20000 && a.phase != "wipe"; ++i) a = open.Step(At(i * 1e-3, Vector3(0, -0.03, 0.03)));
  ASSERT_EQ(a.phase, "wipe");
  EXPECT_NEAR(a.command_N.X_WK_ref.translation().z(), -p.press_force_N / p.stiff_trans, 1e-12);
  EXPECT_NEAR(a.command_N.X_WK_ref.translation().y(), -p.pad_half_width_m, 1e-12);  // its side on the frame
  EXPECT_EQ(a.command_N.stiffness[5], p.stiff_trans);  // the same gains, position-controlled
  EXPECT_EQ(a.command_N.stiffness[0], p.tangent_rot);
}

TEST(WipingAgent, TheOpenLoopsOwnPressDepthReplacesTheClosedLoopsForceDepth) {
  WipingAgentParams p;
  p.force_feedback = false;
  p.open_press_depth_m = 0.004;
  WipingAgent open(p);
  AgentOutput a;
  for (int i = 0; i < 20000 && a.phase != "wipe"; ++i) a = open.Step(At(i * 1e-3, Vector3(0, -0.03, 0.03)));
  ASSERT_EQ(a.phase, "wipe");
  EXPECT_NEAR(a.command_N.X_WK_ref.translation().z(), -0.004, 1e-12);
  EXPECT_EQ(a.command_N.stiffness[5], p.stiff_trans);
}

TEST(WipingAgent, TheClosedLoopPressesWithTheRegulatedForceOnContactThenPushesTowardsTheFrame) {
  WipingAgentParams p;
  WipingAgent agent(p);
  double t = 0;
  const Vector3 above(0, -(p.pad_half_width_m + p.start_gap_m), 0.03);
  AgentOutput a;
  for (; t < 3.0 && agent.phase() != WipingAgent::Phase::kDescend; t += 1e-3) a = agent.Step(At(t, above, UpwardContact(0)));
  ASSERT_EQ(agent.phase(), WipingAgent::Phase::kDescend);
  a = agent.Step(At(t, above, UpwardContact(0)));
  EXPECT_LT(a.command_N.V_WK_W[5], 0.0);  // descending
  // Touching: the measured contact exceeds the threshold.
  a = agent.Step(At(t += 1e-3, Vector3(above.x(), above.y(), 0), UpwardContact(2 * p.contact_force_N)));
  EXPECT_EQ(agent.phase(), WipingAgent::Phase::kPress);
  EXPECT_NEAR(agent.contact_force_N().z(), 2 * p.contact_force_N, 1e-9);
  for (int i = 0; i < 300; ++i) a = agent.Step(At(t += 1e-3, Vector3(above.x(), above.y(), 0), UpwardContact(p.press_force_N)));
  EXPECT_EQ(a.phase, "press");
  EXPECT_EQ(a.command_N.stiffness[5], 0.0);                        // force-controlled along the normal
  EXPECT_NEAR(a.command_N.F_K_W[5], -p.press_force_N, 0.05);        // pressing down with the regulated force
  while (agent.phase() == WipingAgent::Phase::kPress) a = agent.Step(At(t += 1e-3, Vector3(above.x(), above.y(), 0), UpwardContact(p.press_force_N)));
  a = agent.Step(At(t += 1e-3, Vector3(above.x(), above.y(), 0), UpwardContact(p.press_force_N)));
  EXPECT_EQ(a.phase, "register");
  EXPECT_EQ(a.command_N.stiffness[4], 0.0);
  EXPECT_NEAR(a.command_N.F_K_W[4], p.lateral_force_N, 1e-12);  // towards the frame (+y in N)
}

}  // namespace
}  // namespace kpam2
