// The pick from the table (tasks/common/pick.h): detection on a known render, and the chain
// from a peg standing on the table to the closed-loop start.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tasks/insertion/insertion_task.h"
#include "tasks/common/pick.h"
#include "tasks/common/pick_detection.h"
#include "objects/peg_hole.h"
#include "perception/keypoint_detector.h"
#include "perception/wrist_camera.h"
#include "render/renderer.h"
#include "run/runner.h"
#include "robot/kinematics.h"
#include "robot/robot_model.h"
#include "sim/world.h"
#include "viz/depth_views.h"
#include "viz/world_scene.h"

namespace kpam2::experiment {
namespace {

std::string TestDir(const std::string& name) {
  return (std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()))).string();
}

struct Peg {
  objects::ObjectInstance peg, hole;
  RobotModel robot = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  Peg() {
    objects::PegParams p;
    p.name = "square_20";
    peg = objects::MakePeg(p, TestDir("kpam2_pick_test"));
    hole = objects::MakeHoleFor(peg, objects::HoleParams{}, TestDir("kpam2_pick_test"));
  }
};

// Standing on its tip at (x, y) turned by yaw: O's z (out of the tip) down.
Isometry3 Standing(double x, double y, double yaw) {
  Isometry3 X = Isometry3::Identity();
  X.linear() = Eigen::AngleAxisd(yaw, Vector3::UnitZ()).toRotationMatrix() *
               Eigen::AngleAxisd(M_PI, Vector3::UnitX()).toRotationMatrix();
  X.translation() = Vector3(x, y, 0);
  return X;
}

TEST(KeypointDetection, TheGeometricDetectorFindsTheTipOfAStandingPegInTwoRenderedViews) {
  const Peg f;
  sim::World w(f.robot, Isometry3::Identity(), sim::WorldParams{});
  const Isometry3 X_WO = Standing(0.5, -0.3, 0.4);
  sim::BodySpec b;
  b.name = f.peg.name;
  b.collision = f.peg.collision;
  b.inertia = f.peg.inertia;
  b.X_WO = X_WO;
  const int body = w.AddBody(b);
  w.SetRobotState(VectorX::Zero(f.robot.num_positions()), VectorX::Zero(f.robot.num_positions()));
  const Vector3 target = X_WO.translation() + Vector3(0, 0, 0.05);
  std::vector<Isometry3> views;
  for (double az : {0.3, 2.4}) {
    const Vector3 eye = target + 0.3 * Vector3(std::cos(0.8) * std::cos(az), std::cos(0.8) * std::sin(az), std::sin(0.8));
    views.push_back(render::LookAt(eye, target, Vector3::UnitZ()));
  }
  kpam2::Rng rng(5);
  DetectionInput in;
  const WristCameraParams camera;
  const auto intrinsics = render::CameraIntrinsics::FromVerticalFov(camera.width, camera.height, camera.fov_y_rad);
  in.cloud_W = SegmentCloud(viz::RenderDepthViews(w, views, intrinsics), viz::BodySegmentId(body), camera.noise, rng);
  ASSERT_GT(in.cloud_W.size(), 1000u);
  const KeypointDetection d = GeometricPegDetector().Detect(in, rng);
  ASSERT_TRUE(d.ok) << d.detail;
  const Isometry3 X_WK = X_WO * f.peg.keypoints.at("peg_end");
  EXPECT_LT((d.X_WK.translation() - X_WK.translation()).norm(), 0.003);  // camera noise: 2.2 mm here
  EXPECT_LT(std::acos(std::min(1.0, d.X_WK.linear().col(2).dot(X_WK.linear().col(2)))), 2.0 * M_PI / 180);
  // A square's x is known up to its quarter turns.
  const double c = std::abs(d.X_WK.linear().col(0).dot(X_WK.linear().col(0)));
  EXPECT_GT(std::max(c, std::sqrt(1 - c * c)), std::cos(2.0 * M_PI / 180));
}

TEST(KeypointDetection, TheOracleIsTheTruthPlusItsConfiguredError) {
  DetectionInput in;
  in.X_WK_true.translation() = Vector3(0.4, 0.1, 0.02);
  kpam2::Rng rng(1);
  EXPECT_TRUE(OracleKeypointDetector(OracleNoise{}).Detect(in, rng).X_WK.isApprox(in.X_WK_true, 1e-15));
  OracleNoise outliers;
  outliers.outlier_probability = 1;
  outliers.outlier_m = 0.01;
  const KeypointDetection d = OracleKeypointDetector(outliers).Detect(in, rng);
  EXPECT_NEAR((d.X_WK.translation() - in.X_WK_true.translation()).norm(), 0.01, 1e-12);
}

// A standing peg on the table and its hole across it, perceived exactly.
PickSetup StandingPegPick(const Peg& f, const KeypointDetector& detector) {
  PickSetup s;
  s.object = &f.peg;
  s.fixture = &f.hole;
  s.X_WO_table = Standing(0.44, -0.26, 0.5);
  s.X_WO_table.translation().z() = 0.001;
  s.X_WH.translation() = Vector3(0.58, 0.05, objects::HoleParams{}.depth_m + objects::HoleParams{}.base_m);
  s.X_WH_est = s.X_WH;
  s.X_WK_start_est = PegStartPose(s.X_WH, 0.03);
  s.look_at_W = Vector3(0.44, -0.25, 0.03);
  s.views = {CameraView{20.0 * M_PI / 180, 45.0 * M_PI / 180}, CameraView{-110.0 * M_PI / 180, 45.0 * M_PI / 180}};
  s.detector = &detector;
  s.seed = 7;
  return s;
}

TEST(Pick, AStandingPegIsGraspedAndBroughtAboveItsHole) {
  const Peg f;
  const OracleKeypointDetector oracle(OracleNoise{});
  const PickSetup s = StandingPegPick(f, oracle);
  const PickOutcome p = RunPickAndPlace(f.robot, s);
  ASSERT_TRUE(p.ok) << ToString(p.failure) << ": " << p.detail;
  // The grasp landed about where it was planned (on the handle, G along the peg's axis) ...
  const Isometry3 X_OG = p.X_GO.inverse();
  EXPECT_LT(std::abs(X_OG.translation().x()), 0.002);
  EXPECT_LT(std::abs(X_OG.translation().y()), 0.002);
  EXPECT_LT(std::acos(std::min(1.0, X_OG.linear().col(2).z())), 2.0 * M_PI / 180);
  // ... and X_GK from the (perfect) detection and kinematics is off only by what the closing did.
  const Isometry3 X_GK_true = p.X_GO * f.peg.keypoints.at("peg_end");
  EXPECT_LT((p.X_GK_est.translation() - X_GK_true.translation()).norm(), 0.003);
  // The arm ended (in Bullet, after the path) with the perceived keypoint at the start above the
  // hole: within 1 mm and 1° of it.
  ASSERT_EQ(p.q_end.size(), f.robot.num_positions());
  const Isometry3 X_WG_end = CalcLinkPoses(f.robot, Isometry3::Identity(), p.q_end)[f.robot.LinkIndex(ArmFrames{}.tool_link)];
  const Isometry3 E = s.X_WK_start_est.inverse() * (X_WG_end * p.X_GK_est);
  EXPECT_LT(E.translation().norm(), 0.001);
  EXPECT_LT(Eigen::AngleAxisd(E.linear()).angle(), M_PI / 180);
}

// Held by the fingers through the transfer instead of welded after the lift: the pick still reaches
// the start, and friction keeps the peg where the weld would have fixed it (the welded pick's grasp
// is where the lift left it) within 1 mm and 1°; the fingers stay on the handle.
TEST(Pick, HeldByTheFingersThePegIsCarriedOnFrictionWhereTheLiftLeftIt) {
  const Peg f;
  const OracleKeypointDetector oracle(OracleNoise{});
  PickSetup s = StandingPegPick(f, oracle);
  const PickOutcome welded = RunPickAndPlace(f.robot, s);
  ASSERT_TRUE(welded.ok) << ToString(welded.failure) << ": " << welded.detail;
  s.held_by_fingers = true;
  const PickOutcome held = RunPickAndPlace(f.robot, s);
  ASSERT_TRUE(held.ok) << ToString(held.failure) << ": " << held.detail;
  const Isometry3 moved = held.X_GO * welded.X_GO.inverse();  // of the peg's point at G, in G
  EXPECT_LT(moved.translation().norm(), 0.001) << moved.translation().transpose();
  EXPECT_LT(Eigen::AngleAxisd(moved.linear()).angle(), M_PI / 180) << Eigen::AngleAxisd(moved.linear()).angle();
  EXPECT_GT(held.finger_q, 0.005) << held.finger_q;  // open on the 20 mm handle, not closed on nothing
}

// The path is checked against the fixture where the method perceives it, not where it is: the same
// pick with the block perceived 40 mm higher (the start, still 30 mm above the true hole, inside
// it) is refused as a collision in transit, the perceived block named.
TEST(Pick, ThePathIsCheckedAgainstThePerceivedFixture) {
  const Peg f;
  const OracleKeypointDetector oracle(OracleNoise{});
  PickSetup s = StandingPegPick(f, oracle);
  s.X_WH_est.translation().z() += 0.04;
  const PickOutcome p = RunPickAndPlace(f.robot, s);
  EXPECT_FALSE(p.ok);
  EXPECT_EQ(p.failure, Failure::kCollisionInTransit) << ToString(p.failure) << ": " << p.detail;
  EXPECT_NE(p.detail.find(f.hole.name), std::string::npos) << p.detail;
}

// A peg lying on its side, with regrasp_lying, is stood up on its tip and let go, then picked as a
// standing one is: at the start it is held across its top (G's z along its axis, as in
// AStandingPegIsGraspedAndBroughtAboveItsHole), not across its end.
TEST(Pick, ALyingPegIsStoodUpAndPickedStanding) {
  const Peg f;
  const OracleKeypointDetector oracle(OracleNoise{});
  PickSetup s = StandingPegPick(f, oracle);
  s.X_WO_table.linear() = Eigen::AngleAxisd(-0.5, Vector3::UnitZ()).toRotationMatrix() *
                          Eigen::AngleAxisd(-M_PI / 2, Vector3::UnitY()).toRotationMatrix();
  s.X_WO_table.translation() = Vector3(0.48, -0.26, 0.02);  // dropped from 2 cm: it lies on a flat
  s.settle_s = 1.0;
  s.symmetry_order = 4;  // a square
  s.held_by_fingers = true;
  s.regrasp_lying = true;
  const PickOutcome p = RunPickAndPlace(f.robot, s);
  ASSERT_TRUE(p.ok) << ToString(p.failure) << ": " << p.detail;
  EXPECT_TRUE(p.regrasped);
  const Isometry3 X_OG = p.X_GO.inverse();
  EXPECT_LT(std::acos(std::min(1.0, X_OG.linear().col(2).z())), 5.0 * M_PI / 180) << X_OG.linear();
  // Without the regrasp it is held at its end, across its axis.
  s.regrasp_lying = false;
  const PickOutcome at_end = RunPickAndPlace(f.robot, s);
  ASSERT_TRUE(at_end.ok) << ToString(at_end.failure) << ": " << at_end.detail;
  EXPECT_FALSE(at_end.regrasped);
  EXPECT_LT(std::abs(at_end.X_GO.inverse().linear().col(2).z()), std::sin(10.0 * M_PI / 180));
}

// A detector that finds nothing (the geometric one, with no view of the peg) fails the pick as a
// failed grasp, and the outcome holds no detection.
TEST(Pick, WithNoDetectionThePickFailsAndHoldsNoDetection) {
  const Peg f;
  const GeometricPegDetector geometric;
  PickSetup s = StandingPegPick(f, geometric);
  s.views.clear();
  const PickOutcome p = RunPickAndPlace(f.robot, s);
  EXPECT_FALSE(p.ok);
  EXPECT_EQ(p.failure, Failure::kGraspFailed) << ToString(p.failure) << ": " << p.detail;
  EXPECT_NE(p.detail.find("no keypoint detection"), std::string::npos) << p.detail;
  EXPECT_FALSE(p.X_WK_detected.has_value());
  EXPECT_EQ(p.cloud_points, 0);
}

// One closed-loop trial of the lying pick's tuning scenario (its first instance), changed by
// `edit`, run through RunScenario: the record as `kpam2 run` writes it.
TrialRecord OnePickTrial(const std::function<void(nlohmann::json*)>& edit) {
  const std::string src = KPAM2_SOURCE_DIR;
  std::ifstream in(src + "/scenarios/tuning/peg_hole_pick_lying_tuning.json");
  nlohmann::json j = nlohmann::json::parse(in);
  j["instances"] = nlohmann::json::array({j["instances"][0]});
  j["methods"] = nlohmann::json::array({{{"name", "closed_loop"}, {"trials", 1}}});
  j["renders"] = 0;
  j["time_limit_s"] = 0.1;  // (the pick is what is checked: the insertion after it is cut short)
  edit(&j);
  const Scenario scenario = LoadScenarioJson(j, "pick_test.json", src + "/objects");
  RunOptions o;
  o.out_dir = TestDir("kpam2_pick_record");
  o.progress = false;
  o.existing = ExistingResults::kOverwrite;
  const RunResult r = RunScenario(scenario, o);
  EXPECT_EQ(r.records.size(), 1u);
  return r.records.at(0);
}

// Whether the object was stood up is recorded only when the scenario may find it lying and
// regrasps it (the resolved file's condition, so that its replay writes the same record): a
// standing-only regrasp scenario's record has no stood_up, a lying one's has it.
TEST(PickRecord, OnlyALyingRegraspScenarioRecordsWhetherTheObjectWasStoodUp) {
  const TrialRecord standing = OnePickTrial([](nlohmann::json* j) { (*j)["start"]["faces"] = {"standing"}; });
  EXPECT_FALSE(standing.stood_up.has_value());
  EXPECT_EQ(ToJsonLine(standing).find("stood_up"), std::string::npos);
  const TrialRecord lying = OnePickTrial([](nlohmann::json* j) { (*j)["start"]["faces"] = {"lying"}; });
  ASSERT_TRUE(lying.stood_up.has_value());
  EXPECT_NE(ToJsonLine(lying).find("\"stood_up\":"), std::string::npos);
}

// A failed detection (the geometric detector, every look pose out of the arm's reach at 2 m) writes
// the detection's error and the estimate's as null: there is no detection to be off; so are the
// task's measurements, and the simulated time is the pick's.
TEST(PickRecord, AFailedDetectionWritesNoDetectionError) {
  const TrialRecord r = OnePickTrial([](nlohmann::json* j) {
    (*j)["start"]["faces"] = {"standing"};
    (*j)["start"]["detector"] = "geometric";
    (*j)["start"]["camera"]["distance_mm"] = 2000;
  });
  EXPECT_EQ(r.failure, Failure::kGraspFailed) << ToString(r.failure) << ": " << r.failure_detail;
  EXPECT_TRUE(std::isnan(r.peg_keypoint_error_m));
  EXPECT_NE(ToJsonLine(r).find("\"peg_keypoint_error_mm\":null,\"peg_keypoint_error_deg\":null"), std::string::npos)
      << ToJsonLine(r);
  // Nor did a method act on an estimate, nor the task run: nothing inserted, no force.
  EXPECT_NE(ToJsonLine(r).find("\"estimate_error_mm\":null,\"estimate_error_deg\":null"), std::string::npos);
  EXPECT_NE(ToJsonLine(r).find("\"final_depth_mm\":null,\"final_lateral_mm\":null,\"peak_force_N\":null,"
                               "\"peak_penetration_mm\":null"),
            std::string::npos)
      << ToJsonLine(r);
  // The pick's own time is kept: the object was left to settle for 0.4 s (settle_s) before the look.
  EXPECT_GT(r.sim_time_s, 0.1);
}

// A lying object is stood up turned by the smallest of eight turns about its axis whose path is
// free: the order they are tried in, each once, a turn and its opposite together.
TEST(Pick, TheStandUpTriesTheSmallestTurnsFirst) {
  std::vector<long> deg;
  for (double t : StandUpTurnOrder()) deg.push_back(std::lround(std::remainder(t, 2 * M_PI) * 180 / M_PI));
  EXPECT_EQ(deg, (std::vector<long>{0, 45, -45, 90, -90, 135, -135, 180}));
  for (double t : StandUpTurnOrder()) {
    EXPECT_GE(t, 0.0);
    EXPECT_LT(t, 2 * M_PI);
  }
}

// The keypoint methods' in-hand look (InHandLook) at a peg welded in the hand where the grasp
// left it: the pick's estimate was off by 20° and 5 mm (the object turned in the hand); the
// look's perfect oracle detection replaces it, and of a square's quarter-turn labels the one
// nearest the pick's estimate is kept. With too few pixels of the peg in view it keeps the
// pick's estimate and says so.
TEST(InHandLook, TheDetectionOfTheHeldPegReplacesThePicksEstimate) {
  const Peg f;
  sim::World w(f.robot, Isometry3::Identity(), sim::WorldParams{});
  const int tool = f.robot.LinkIndex(ArmFrames{}.tool_link);
  Isometry3 X_WG = Isometry3::Identity();  // pointing down, above the hole's side of the table
  X_WG.linear() = Eigen::AngleAxisd(M_PI, Vector3::UnitX()).toRotationMatrix();
  X_WG.translation() = Vector3(0.55, 0.0, 0.30);
  VectorX seed = VectorX::Zero(f.robot.num_positions());
  seed[1] = 0.5, seed[3] = -1.6, seed[5] = 1.0;
  const IkResult ik = SolveInverseKinematics(f.robot, Isometry3::Identity(), tool, Isometry3::Identity(), X_WG, seed, 1500);
  ASSERT_TRUE(ik.converged);
  w.SetRobotState(ik.q, VectorX::Zero(f.robot.num_positions()));
  X_WG = CalcLinkPoses(f.robot, Isometry3::Identity(), ik.q)[tool];
  sim::BodySpec b;
  b.name = f.peg.name;
  b.collision = f.peg.collision;
  b.inertia = f.peg.inertia;
  const int body = w.AddBody(b);
  const Isometry3 X_GO = f.peg.X_OG_nominal.inverse();
  w.AttachBody(body, ArmFrames{}.tool_link, X_GO);
  const Isometry3 X_OK_peg = f.peg.keypoints.at("peg_end");
  const Isometry3 X_GK_true = X_GO * X_OK_peg;
  Isometry3 X_GK_pick = X_GK_true * Isometry3(Eigen::AngleAxisd(20 * M_PI / 180, Vector3::UnitX()));
  X_GK_pick.translation() += Vector3(0.005, 0, 0);
  StartSpec start;  // the oracle
  start.oracle_position_sigma_m = 0;
  start.oracle_orientation_sigma_rad = 0;
  const PoseBaselineSpec cameras;
  const GraspedEstimate e = InHandLook(cameras, start, X_OK_peg, 4, 3)(w, body, X_WG, X_GK_pick);
  ASSERT_TRUE(e.ok);
  EXPECT_GT(e.points, 1000) << e.detail;
  EXPECT_TRUE(e.X_GK.isApprox(X_GK_true, 1e-9)) << e.detail;
  // The pick's estimate a turn of 80° about the keypoint's z from the truth: the 90° label is nearer.
  const Isometry3 quarter(Eigen::AngleAxisd(M_PI / 2, Vector3::UnitZ()));
  const GraspedEstimate turned =
      InHandLook(cameras, start, X_OK_peg, 4, 3)(w, body, X_WG, X_GK_true * Isometry3(Eigen::AngleAxisd(80 * M_PI / 180, Vector3::UnitZ())));
  EXPECT_TRUE(turned.X_GK.isApprox(X_GK_true * quarter, 1e-9));
  // An 8 × 6 px camera sees the peg in fewer than 200 pixels: the pick's estimate stays.
  PoseBaselineSpec tiny;
  tiny.width_px = 8, tiny.height_px = 6;
  const GraspedEstimate kept = InHandLook(tiny, start, X_OK_peg, 4, 3)(w, body, X_WG, X_GK_pick);
  EXPECT_TRUE(kept.ok);
  EXPECT_TRUE(kept.X_GK.isApprox(X_GK_pick, 1e-12));
  EXPECT_NE(kept.detail.find("the pick's estimate kept"), std::string::npos) << kept.detail;
}

}  // namespace
}  // namespace kpam2::experiment
