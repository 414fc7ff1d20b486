// Physical facts about the whiteboard-wiping task: coverage comes from the pad's contacts in the
// Bullet world, and what the methods achieve is what the world did.
#include "experiment/wiping_task.h"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include <gtest/gtest.h>

#include "agent/wiping_agent.h"
#include "experiment/runner.h"
#include "experiment/task_common.h"
#include "objects/eraser.h"
#include "sim/world.h"

namespace kpam2::experiment {
namespace {

std::string TestDir(const std::string& name) {
  return (std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()))).string();
}

struct Fixture {
  objects::ObjectInstance eraser, board;
  objects::WhiteboardParams board_params;
  RobotModel robot = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  explicit Fixture(const std::string& catalog = "eraser_block_100x40") {
    const std::string dir = TestDir("kpam2_wiping_test");
    objects::EraserParams p = objects::LoadCatalogEraser(std::string(KPAM2_SOURCE_DIR) + "/objects", catalog);
    eraser = objects::MakeEraser(p, dir);
    board = objects::MakeWhiteboard(board_params, dir);
  }
  // The board as in the paper scenario (strip along −y in W, frame on the far side); `board_error`
  // is the perceived board frame relative to the true one (in B).
  WipingTrialSetup Setup(const Isometry3& board_error = Isometry3::Identity()) const {
    WipingTrialSetup s;
    s.eraser = &eraser;
    s.board = &board;
    s.X_GO = eraser.X_OG_nominal.inverse();
    s.X_GK_est = s.X_GO * eraser.keypoints.at("pad_center");
    s.X_WB.linear() = Eigen::AngleAxisd(-M_PI / 2, Vector3::UnitZ()).toRotationMatrix();
    s.X_WB.translation() = Vector3(0.56, 0.125, board_params.thickness_m);
    s.X_WB_est = s.X_WB * board_error;
    s.criteria.strip_length_m = board_params.strip_length_m;
    s.criteria.strip_width_m = board_params.strip_width_m;
    return s;
  }
  WipingAgentParams AgentParams(bool closed) const {
    WipingAgentParams p;
    p.force_feedback = closed;
    p.strip_length_m = board_params.strip_length_m;
    p.pad_half_width_m = 0.5 * eraser.parameters.at("pad_width_m");
    return p;
  }
};

Isometry3 Lift(double dz) {
  Isometry3 E = Isometry3::Identity();
  E.translation() = Vector3(0, 0, dz);
  return E;
}

// Debug aid: KPAM2_WIPING_TRACE=1 prints the phases and the pad's contact force.
void Trace(WipingTrialSetup* s, const WipingAgent* agent) {
  if (!std::getenv("KPAM2_WIPING_TRACE")) return;
  auto last = std::make_shared<std::string>();
  auto n = std::make_shared<long>(0);
  s->on_step = [agent, last, n](const sim::World& world, const StepRecord& step) {
    const std::string phase = step.output->phase;
    if (phase != *last || ++*n % 250 == 0) {
      const Vector3 p = step.input->keypoints_N.at(0).X_WK.translation();
      const Vector3 f = agent->contact_force_N();
      std::cerr << step.t_s << " " << phase << " p_N=" << p.transpose() * 1000 << " mm  f_N=" << f.transpose()
                << " contact=" << Linear(world.tool_contact_wrench_W()).transpose() << "\n";
      *last = phase;
    }
  };
}

TEST(WipingTask, ClosedLoopWipesTheStripWithExactPerception) {
  Fixture f;
  WipingTrialSetup s = f.Setup();
  WipingAgent agent(f.AgentParams(true));
  Trace(&s, &agent);
  const WipingOutcome out = RunWipingTrial(f.robot, s, agent);
  EXPECT_TRUE(out.success) << ToString(out.failure) << ": " << out.detail;
  EXPECT_GE(out.coverage, 0.9);
}

}  // namespace
}  // namespace kpam2::experiment
