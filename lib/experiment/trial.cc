// One trial from a scenario's draws, and what a method is made of (agent, perception of the
// grasped keypoint); see trial.h and runner.h.
#include "experiment/trial.h"

#include <csignal>
#include <cstdlib>
#include <limits>
#include <optional>
#include <stdexcept>

#include <opencv2/videoio.hpp>

#include "agent/insertion_agent.h"
#include "agent/lego_agent.h"
#include "agent/open_loop_agent.h"
#include "agent/wiping_agent.h"
#include "common/error.h"
#include "experiment/pick_task.h"
#include "experiment/trial_log.h"
#include "objects/lego.h"
#include "experiment/wiping_task.h"
#include "objects/eraser.h"
#include "objects/peg_params_json.h"
#include "objects/user_mesh.h"
#include "perception/pose_estimator.h"
#include "render/png_writer.h"
#include "render/renderer.h"
#include "render/thread_context.h"
#include "viz/depth_views.h"
#include "viz/world_scene.h"

namespace kpam2::experiment {
namespace {

bool IsLego(const Scenario& s) { return s.task == "lego_block"; }
// The held object's and the fixture's keypoints of the task.
const char* HeldKeypoint(const Scenario& s) { return IsLego(s) ? "brick_bottom" : "peg_end"; }
const char* FixtureKeypoint(const Scenario& s) { return IsLego(s) ? "stud_target" : "hole_top"; }

double Angle(const Isometry3& E) { return Eigen::AngleAxisd(E.linear()).angle(); }

// What a trial's render hook keeps between frames: the scene's meshes (built at the first frame)
// and the video being written.
struct RenderState {
  std::string dir;
  std::string stem;
  Isometry3 X_WH;
  double fps = 25;
  TaskView view;
  std::unique_ptr<viz::WorldScene> scene;
  cv::VideoWriter video;
  ~RenderState() {
    if (video.isOpened()) video.release();
  }
};

}  // namespace

FrameHook TrialRenderHook(const std::string& dir, double fps, const std::string& stem, const Isometry3& X_WH,
                          const TaskView& view) {
  auto state = std::make_shared<RenderState>();
  state->view = view;
  state->dir = dir;
  state->stem = stem;
  state->X_WH = X_WH;
  state->fps = fps;
  return [state](const sim::World& world, const char* which) {
    constexpr int kWidth = 640, kHeight = 480;
    render::OsmesaContext& context = render::ThreadContext(kWidth, kHeight);
    if (!state->scene) state->scene = std::make_unique<viz::WorldScene>(world);
    const auto intr = render::CameraIntrinsics::FromVerticalFov(kWidth, kHeight, state->view.fov_y_deg * M_PI / 180);
    // A photographer's view of the task (see DefaultTaskView).
    const Vector3 target = state->X_WH * state->view.target_H;
    const Isometry3 X_WC = render::LookAt(state->X_WH * state->view.eye_H, target, Vector3::UnitZ());
    render::PhotoStyle style;
    style.shadow_z_W = state->scene->table_top_z_W();
    style.edge_smoothing = false;  // keyframes within their 10 % budget (bench/render_overhead.sh); the gallery smooths
    const cv::Mat rgb = render::RenderPhoto(context, state->scene->Calc(world), X_WC, intr, style);
    if (std::string(which) == "frame") {
      if (!state->video.isOpened()) {
        const std::string path = state->dir + "/" + state->stem + ".mp4";
        if (!state->video.open(path, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), state->fps, cv::Size(kWidth, kHeight))) {
          throw std::runtime_error("cannot write the video " + path);
        }
      }
      state->video.write(rgb);
      return;
    }
    // Encoded off this thread; the runner waits for the files (render::FlushPendingWrites).
    render::WritePngAsync(rgb, state->dir + "/" + state->stem + "_" + which + ".png");
  };
}

TaskView DefaultTaskView(const std::string& task) {
  TaskView v;
  if (task == "peg_hole") {  // the hole block, the peg above it, the fingers and the gripper
    v.target_H = Vector3(0, 0, 0.06);
    v.eye_H = Vector3(0.34, -0.40, 0.19);
    v.fov_y_deg = 38;
  }
  if (task == "usb_port") {  // as for peg_hole, closer: the port and the drive are small
    v.target_H = Vector3(0, 0, 0.04);
    v.eye_H = Vector3(0.19, -0.23, 0.12);
    v.fov_y_deg = 38;
  }
  if (task == "wiping") {  // a board lying on the table, a ~300 mm strip wiped: from the side, ~45° down, farther
    v.target_H = Vector3(0, 0, 0.03);
    v.eye_H = Vector3(0.22, -0.38, 0.44);
    v.fov_y_deg = 45;
  }
  if (task == "lego_block") {  // close, low and from the brick's end: the fingers hold its sides
    v.target_H = Vector3(0, 0, 0.008);
    v.eye_H = Vector3(0.10, -0.014, 0.058);
    v.turns_with_fixture = true;
  }
  return v;
}

namespace {

// The agent of a trial named in KPAM2_INJECT_FAULT: fails at its first step (see runner.h).
class FaultInjectingAgent : public Agent {
 public:
  FaultInjectingAgent(std::unique_ptr<Agent> agent, InjectedFault fault) : agent_(std::move(agent)), fault_(fault) {}
  AgentOutput Step(const AgentInput& input) override {
    switch (fault_) {
      case InjectedFault::kSegv:
        std::signal(SIGSEGV, SIG_DFL);  // past any handler (a sanitizer's): the process dies of SIGSEGV
        std::raise(SIGSEGV);
        break;
      case InjectedFault::kAbort:
        std::abort();
      case InjectedFault::kKill:
        std::raise(SIGKILL);
        break;
      case InjectedFault::kThrow:
        throw std::runtime_error("fault injected by KPAM2_INJECT_FAULT");
    }
    return agent_->Step(input);
  }

 private:
  std::unique_ptr<Agent> agent_;
  InjectedFault fault_;
};

}  // namespace


// The part of a trial's record that comes from its draws alone (before it runs).
TrialRecord DrawnRecord(const Scenario& s, const InstancePair& inst, const std::string& method, const TrialDraws& d) {
  TrialRecord r;
  r.trial = d.index;
  r.id = method + "/" + std::to_string(d.index);
  r.task = s.task;
  r.method = method;
  r.instance = inst.peg.name;
  r.instance_tuned_on = inst.tuned_on;
  r.seed = d.seed;
  r.grasp_perturbation = d.grasp;
  r.placement = d.placement;
  r.peg_keypoint_error_m = d.peg_error.translation().norm();
  r.peg_keypoint_error_rad = Angle(d.peg_error);
  r.hole_keypoint_error_m = d.hole_error.translation().norm();
  r.hole_keypoint_error_rad = Angle(d.hole_error);
  return r;
}

namespace {

// The pose baseline's look at the grasped object, as a GraspedEstimator: the world rendered from
// the estimator's camera poses, the object held as robot link `link`; its camera noise from the
// trial's own stream.
GraspedEstimator EstimatorOf(const PoseKeypointEstimator* estimator, const TrialDraws& d) {
  const std::uint64_t camera_seed = TrialSeed(d.seed, 1);  // the camera's noise, its own stream
  return [estimator, camera_seed](const sim::World& world, int link, const Isometry3& X_WG,
                                  const Isometry3& X_GK_detected) {
    const std::vector<DepthView> views =
        viz::RenderDepthViews(world, estimator->CameraPoses(X_WG, X_GK_detected), estimator->Intrinsics());
    const GraspedPoseEstimate p =
        estimator->Estimate(views, viz::RobotLinkSegmentId(link), X_WG, X_GK_detected, camera_seed);
    GraspedEstimate e;
    e.ok = p.ok;
    e.detail = p.detail;
    e.X_GK = p.X_GK;
    e.fitness = p.fitness;
    e.rmse_m = p.rmse_m;
    e.points = p.cloud_points;
    return e;
  };
}

// The registration's figures and the error of the keypoint the method acted on (X_GK_used against
// the truth; NaN when the estimator gave none).
void RecordEstimate(const std::optional<GraspedEstimate>& estimate, const Isometry3& X_GK_true,
                    const Isometry3& X_GK_used, TrialRecord* r) {
  if (estimate) {
    r->registration_fitness = estimate->fitness;
    r->registration_rmse_m = estimate->rmse_m;
    r->registration_points = estimate->points;
  }
  if (estimate && !estimate->ok) {
    r->estimate_error_m = r->estimate_error_rad = std::numeric_limits<double>::quiet_NaN();
  } else {
    const Isometry3 E = X_GK_true.inverse() * X_GK_used;
    r->estimate_error_m = E.translation().norm();
    r->estimate_error_rad = Angle(E);
  }
}

// The pick of a trial that starts on the table (RunScenarioPick), into the record: the detection's
// error, the pick's simulated time, and its failure. Empty when it failed (the record says why);
// otherwise the achieved grasp and the detection-based X_GK replace the drawn ones.
std::optional<PickOutcome> PickForTrial(const Scenario& s, const InstancePair& inst, const RobotModel& robot,
                                        const std::string& held_keypoint, const Isometry3& X_WH,
                                        const Isometry3& X_WK_start_est, const TrialDraws& d, TrialRecord* r) {
  try {
    const PickOutcome pick = RunScenarioPick(s, inst, robot, held_keypoint, X_WH, X_WK_start_est, d);
    const Isometry3 E = pick.X_WK_true.inverse() * pick.X_WK_detected;
    r->peg_keypoint_error_m = E.translation().norm();
    r->peg_keypoint_error_rad = pick.detection_error_rad;  // (up to the fit's symmetry)
    r->sim_time_s = pick.sim_time_s;
    if (pick.ok) return pick;
    r->failure = pick.failure;
    r->failure_detail = pick.detail;
  } catch (const std::exception& e) {
    r->failure = Failure::kError;
    r->failure_detail = std::string("pick: ") + e.what();
  }
  r->success = false;
  return std::nullopt;
}

// The turn of the keypoint the pick's X_GK_est is of, relative to the object's own (about its z:
// a symmetric fit's relabelling, PickOutcome::keypoint_turn_rad).
Isometry3 KeypointTurn(const PickOutcome& pick) {
  return Isometry3(Eigen::AngleAxisd(pick.keypoint_turn_rad, Vector3::UnitZ()));
}

// ---- The whiteboard-wiping task (issue 7): its objects, agents, estimator and trial. ----

PoseEstimatorParams EstimatorParams(const PoseBaselineSpec& spec) {
  PoseEstimatorParams p;
  p.width = spec.width_px;
  p.height = spec.height_px;
  p.fov_y_rad = spec.fov_y_rad;
  p.distance_m = spec.distance_m;
  p.views = spec.views;
  p.noise = spec.noise;
  p.template_points = spec.template_points;
  return p;
}

// For wiping, InstanceObjects holds peg = the eraser and hole = the whiteboard.
objects::WhiteboardParams BoardParams(const Scenario& s) {
  const WipingSpec& w = s.wiping;
  objects::WhiteboardParams b;
  b.strip_length_m = w.strip_length_m;
  b.strip_width_m = w.strip_width_m;
  b.margin_m = w.board_margin_m;
  b.depth_m = w.board_depth_m;
  b.thickness_m = w.board_thickness_m;
  b.rim_height_m = w.rim_height_m;
  b.rim_width_m = w.rim_width_m;
  return b;
}

InstanceObjects BuildWipingObjects(const Scenario& s, const InstanceSpec& spec, const std::string& objects_out) {
  InstanceObjects p;
  objects::EraserParams params = objects::LoadCatalogEraser(std::string(KPAM2_SOURCE_DIR) + "/objects", spec.catalog);
  params.name = spec.name;
  p.peg = objects::MakeEraser(params, objects_out);
  p.hole = objects::MakeWhiteboard(BoardParams(s), objects_out);
  p.tuned_on = spec.tuned_on;
  return p;
}

// closed_loop and pose_6dof: the wiping agent; open_loop: the same agent without force feedback.
// pad_half_width_m: the pad's half-width as the method perceives it.
std::unique_ptr<Agent> MakeWipingAgent(const std::string& method, const Scenario& s, double pad_half_width_m) {
  WipingAgentParams p;
  p.strip_length_m = s.wiping.strip_length_m;
  p.press_force_N = s.wiping.press_force_N;
  p.pad_half_width_m = pad_half_width_m;
  if (method == "closed_loop" || method == "pose_6dof") return std::make_unique<WipingAgent>(p);
  if (method == "open_loop") {
    p.force_feedback = false;
    return std::make_unique<WipingAgent>(p);
  }
  throw InputError(s.source, "/methods", "unknown method '" + method + "'");
}

std::shared_ptr<const PoseKeypointEstimator> MakeWipingEstimator(const Scenario& s, const std::string& objects_out) {
  objects::EraserParams params =
      objects::LoadCatalogEraser(std::string(KPAM2_SOURCE_DIR) + "/objects", s.pose_6dof.template_catalog);
  params.name = "template_" + s.pose_6dof.template_catalog;
  const objects::ObjectInstance templ = objects::MakeEraser(params, objects_out);
  return std::make_shared<PoseKeypointEstimator>(templ, "pad_center", EstimatorParams(s.pose_6dof));
}

// The board frame (board_edge) of a trial's draws in W: placed on the table top.
Isometry3 BoardPose(const Scenario& s, const TrialDraws& d) {
  Isometry3 X_WB = Isometry3::Identity();
  X_WB.linear() = Eigen::AngleAxisd(d.placement[2], Vector3::UnitZ()).toRotationMatrix();
  X_WB.translation() = Vector3(d.placement[0], d.placement[1], s.wiping.board_thickness_m);
  return X_WB;
}

TrialRecord RunOneWipingTrial(const Scenario& s, const InstancePair& inst, const RobotModel& robot,
                              const std::string& method, const PoseKeypointEstimator* estimator, const TrialDraws& d,
                              const FrameHook& hook, const InjectedFault* fault, const std::string& log_path,
                              int log_every, double frame_period_s, double* physics_s) {
  TrialRecord r = DrawnRecord(s, inst, method, d);
  WipingTrialSetup setup;
  setup.eraser = &inst.peg;
  setup.board = &inst.hole;
  const Isometry3 X_OG = inst.peg.X_OG_nominal * GraspPerturbationTransform(d.grasp);
  setup.X_GO = X_OG.inverse();
  Isometry3 X_GK_true = setup.X_GO * inst.peg.keypoints.at("pad_center");
  setup.X_GK_est = X_GK_true * d.peg_error;
  setup.X_WB = BoardPose(s, d) * inst.hole.keypoints.at("board_edge");
  setup.X_WB_est = setup.X_WB * d.hole_error;
  setup.approach_height_m = s.approach_height_m;
  if (s.start.mode == "on_table") {  // the full pipeline, as for the insertion tasks
    const std::optional<PickOutcome> pick =
        PickForTrial(s, inst, robot, "pad_center", setup.X_WB,
                     WipingStartPose(setup.X_WB_est, s.wiping.strip_width_m, s.approach_height_m), d, &r);
    if (!pick) return r;
    setup.X_GO = pick->X_GO;
    X_GK_true = setup.X_GO * inst.peg.keypoints.at("pad_center") * KeypointTurn(*pick);
    setup.X_GK_est = pick->X_GK_est;
    setup.q_seed = pick->q_end;
    setup.finger_opening_m = pick->finger_q;
  }
  setup.time_limit_s = s.time_limit_s;
  setup.force_limit_N = s.force_limit_N;
  setup.criteria.strip_length_m = s.wiping.strip_length_m;
  setup.criteria.strip_width_m = s.wiping.strip_width_m;
  setup.criteria.cell_m = s.wiping.cell_m;
  setup.criteria.coverage_threshold = s.wiping.coverage_threshold;
  setup.criteria.normal_force_N = s.wiping.normal_force_N;
  setup.criteria.table_force_N = s.wiping.table_force_N;
  setup.sim = s.sim;
  setup.sensor_seed = d.sensor_seed;
  setup.frame_period_s = hook ? frame_period_s : 0;
  std::shared_ptr<TrialLog> log;  // the true_ columns: the pad relative to the board frame
  if (!log_path.empty()) {
    log = std::make_shared<TrialLog>(log_path, setup.X_WB, inst.peg.keypoints.at("pad_center"), inst.peg.name, log_every);
    setup.on_step = [log](const sim::World& world, const StepRecord& step) { log->Row(world, step); };
  }
  // The pad's half-width the method knows: the keypoint methods detect the pad's sides (the
  // detection's position noise, its own stream); the pose baseline has its template's.
  Rng width_rng(TrialSeed(d.seed, 2));
  double half_width = 0.5 * inst.peg.parameters.at("pad_width_m") + s.perception.grasped.position_sigma_m * width_rng.Normal();
  if (estimator) {
    setup.estimate_grasped = EstimatorOf(estimator, d);
    half_width = 0.5 * objects::BuildEraser(objects::LoadCatalogEraser(std::string(KPAM2_SOURCE_DIR) + "/objects",
                                                                       s.pose_6dof.template_catalog))
                           .parameters.at("pad_width_m");
  }
  try {
    std::unique_ptr<Agent> agent = MakeWipingAgent(method, s, half_width);
    if (fault) agent = std::make_unique<FaultInjectingAgent>(std::move(agent), *fault);
    const WipingOutcome out = RunWipingTrial(robot, setup, *agent, hook);
    r.success = out.success;
    r.failure = out.failure;
    r.failure_detail = out.detail;
    r.coverage = out.coverage;
    r.peak_force_N = out.peak_force_N;
    r.peak_penetration_m = out.peak_penetration_m;
    r.sim_time_s += out.sim_time_s;  // after the pick's, if any
    RecordEstimate(out.estimate, X_GK_true, out.X_GK_used, &r);
    *physics_s = out.physics_wall_s;
  } catch (const std::exception& e) {
    r.success = false;
    r.failure = Failure::kError;
    r.failure_detail = e.what();
  }
  return r;
}

}  // namespace

Isometry3 RenderTarget(const Scenario& s, const TrialDraws& d) {
  if (s.task == "wiping") {  // the strip's middle
    return BoardPose(s, d) * Isometry3(Eigen::Translation3d(0.5 * s.wiping.strip_length_m, -0.5 * s.wiping.strip_width_m, 0));
  }
  Isometry3 X_WH = Isometry3::Identity();
  X_WH.translation() = Vector3(d.placement[0], d.placement[1], s.hole.depth_m + s.hole.base_m);
  return X_WH;
}

// One trial of `method` on the draws `d`: builds the setup from the draws (truth for the world,
// truth × detection error for perception), runs it and fills the record. Never throws for a
// failure inside the trial: that becomes Failure::kError with the message. `fault`: the agent
// fails at its first step (KPAM2_INJECT_FAULT).
TrialRecord RunOneTrial(const Scenario& s, const InstancePair& inst, const RobotModel& robot, const std::string& method,
                        const PoseKeypointEstimator* estimator, const TrialDraws& d, const FrameHook& hook,
                        const InjectedFault* fault, const std::string& log_path, int log_every,
                        double frame_period_s, double* physics_s) {
  if (s.task == "wiping") {
    return RunOneWipingTrial(s, inst, robot, method, estimator, d, hook, fault, log_path, log_every, frame_period_s,
                             physics_s);
  }
  TrialRecord r = DrawnRecord(s, inst, method, d);

  PegHoleTrialSetup setup;
  setup.peg = &inst.peg;
  setup.hole = &inst.hole;
  setup.held_keypoint = HeldKeypoint(s);
  setup.fixture_keypoint = FixtureKeypoint(s);
  if (IsLego(s)) {
    setup.scoring = Scoring::kBrickOnStuds;
    setup.finger_opening_m = 0.5 * inst.peg.grasp_width_m;  // the fingertips on the brick's sides
  }
  const Isometry3 X_OG = inst.peg.X_OG_nominal * GraspPerturbationTransform(d.grasp);
  setup.X_GO = X_OG.inverse();
  Isometry3 X_GK_true = setup.X_GO * inst.peg.keypoints.at(setup.held_keypoint);
  setup.X_GK_est = X_GK_true * d.peg_error;
  // The fixture's body frame is its keypoint's frame, at the fixture's top above the table.
  const auto top = inst.hole.parameters.find("top_z_m");
  Isometry3 X_WHo = Isometry3::Identity();
  X_WHo.linear() = Eigen::AngleAxisd(d.placement[2], Vector3::UnitZ()).toRotationMatrix();
  X_WHo.translation() = Vector3(d.placement[0], d.placement[1],
                                top != inst.hole.parameters.end() ? top->second : s.hole.depth_m + s.hole.base_m);
  setup.X_WH = X_WHo * inst.hole.keypoints.at(setup.fixture_keypoint);
  setup.X_WH_est = setup.X_WH * d.hole_error;
  if (s.start.mode == "on_table") {
    // The full pipeline: from the table through detection, grasp and the kPAM target to the
    // closed-loop start; the achieved grasp and the detection-based X_GK replace the drawn ones.
    const std::optional<PickOutcome> pick = PickForTrial(s, inst, robot, setup.held_keypoint, setup.X_WH,
                                                         PegStartPose(setup.X_WH_est, s.approach_height_m), d, &r);
    if (!pick) return r;
    setup.X_GO = pick->X_GO;
    X_GK_true = setup.X_GO * inst.peg.keypoints.at(setup.held_keypoint) * KeypointTurn(*pick);
    setup.X_GK_est = pick->X_GK_est;
    setup.q_seed = pick->q_end;
    setup.finger_opening_m = pick->finger_q;
  }
  setup.approach_height_m = s.approach_height_m;
  setup.time_limit_s = s.time_limit_s;
  setup.success_depth_m = s.success_depth_m;
  setup.force_limit_N = s.force_limit_N;
  setup.clearance_m = s.hole.clearance_m;
  setup.sim = s.sim;
  setup.sensor_seed = d.sensor_seed;
  setup.frame_period_s = hook ? frame_period_s : 0;
  std::shared_ptr<TrialLog> log;
  if (!log_path.empty()) {
    log = std::make_shared<TrialLog>(log_path, setup.X_WH, inst.peg.keypoints.at(setup.held_keypoint), inst.peg.name,
                                     log_every);
    setup.on_step = [log](const sim::World& world, const StepRecord& step) { log->Row(world, step); };
  }
  if (estimator) {
    setup.estimate_grasped = EstimatorOf(estimator, d);
  }
  try {
    std::unique_ptr<Agent> agent = MakeAgent(method, s);
    if (fault) agent = std::make_unique<FaultInjectingAgent>(std::move(agent), *fault);
    const PegHoleOutcome out = RunPegHoleTrial(robot, setup, *agent, hook);
    r.success = out.success;
    r.failure = out.failure;
    r.failure_detail = out.detail;
    r.final_depth_m = out.final_depth_m;
    r.final_lateral_m = out.final_lateral_m;
    r.peak_force_N = out.peak_force_N;
    r.peak_penetration_m = out.peak_penetration_m;
    r.penetration_flag = out.peak_penetration_m > 0.5 * (IsLego(s) ? s.lego.clearance_m : s.hole.clearance_m);
    r.sim_time_s += out.sim_time_s;  // after the pick's, if any
    RecordEstimate(out.estimate, X_GK_true, out.X_GK_used, &r);
    *physics_s = out.physics_wall_s;
  } catch (const std::exception& e) {
    r.success = false;
    r.failure = Failure::kError;
    r.failure_detail = e.what();
  }
  return r;
}


std::map<std::string, InjectedFault> ParseInjectedFaults(const char* value) {
  std::map<std::string, InjectedFault> faults;
  if (value == nullptr) return faults;
  const std::string text = value;
  const auto bad = [&](const std::string& why) {
    return InputError("KPAM2_INJECT_FAULT", "", "expected TRIAL_ID:KIND[,TRIAL_ID:KIND…] with KIND one of segv, abort, kill, "
                                              "throw (a test-only variable); " + why + " in \"" + text + "\"");
  };
  if (text.empty()) return faults;
  for (size_t begin = 0, comma = 0; comma != std::string::npos; begin = comma + 1) {
    comma = text.find(',', begin);
    const std::string item = text.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    const size_t colon = item.rfind(':');
    if (colon == std::string::npos || colon == 0) throw bad("no TRIAL_ID:KIND at \"" + item + "\"");
    const std::string id = item.substr(0, colon), kind = item.substr(colon + 1);
    static const std::pair<const char*, InjectedFault> kKinds[] = {
        {"segv", InjectedFault::kSegv}, {"abort", InjectedFault::kAbort}, {"kill", InjectedFault::kKill},
        {"throw", InjectedFault::kThrow}};
    bool known = false;
    for (const auto& [name, fault] : kKinds) {
      if (kind == name) {
        faults[id] = fault;
        known = true;
      }
    }
    if (!known) throw bad("unknown kind \"" + kind + "\"");
  }
  return faults;
}

InstanceObjects BuildInstanceObjects(const Scenario& s, const InstanceSpec& spec, const std::string& objects_out) {
  if (s.task == "wiping") return BuildWipingObjects(s, spec, objects_out);
  InstanceObjects p;
  if (IsLego(s)) {
    objects::BrickParams params = objects::LoadCatalogBrick(std::string(KPAM2_SOURCE_DIR) + "/objects", spec.catalog);
    params.name = spec.name;
    p.peg = objects::MakeBrick(params, s.lego, objects_out);
    p.hole = objects::MakeBaseplateFor(p.peg, s.lego, objects_out);
    p.tuned_on = spec.tuned_on;
    return p;
  }
  if (!spec.mesh_path.empty()) {
    p.peg = objects::LoadUserPeg(spec.mesh_path, spec.keypoints_path, spec.mesh_density_kg_m3, objects_out);
  } else {
    objects::PegParams params = spec.params ? *spec.params
                                            : objects::LoadCatalogPeg(std::string(KPAM2_SOURCE_DIR) + "/objects",
                                                                      spec.catalog, CatalogDir(s.task));
    params.name = spec.name;
    p.peg = objects::MakePeg(params, objects_out);
  }
  p.peg.name = spec.name;
  p.hole = objects::MakeHoleFor(p.peg, s.hole, objects_out);
  p.tuned_on = spec.tuned_on;
  return p;
}

std::unique_ptr<Agent> MakeAgent(const std::string& method, const Scenario& scenario) {
  if (scenario.task == "wiping") return MakeWipingAgent(method, scenario, WipingAgentParams{}.pad_half_width_m);
  if (IsLego(scenario)) {
    if (method == "closed_loop" || method == "pose_6dof") return std::make_unique<LegoAgent>(LegoAgentParams{});
    if (method == "open_loop") {
      // The same trajectory without feedback: level over the perceived target, descend until the
      // brick bottom is 2 mm below the perceived plate (pressing ~6 N when seated), hold.
      OpenLoopAgentParams p;
      p.target_depth_m = 0.002;
      return std::make_unique<OpenLoopAgent>(p);
    }
  }
  if (method == "closed_loop") {
    InsertionAgentParams p;
    return std::make_unique<InsertionAgent>(p);
  }
  if (method == "open_loop") {
    OpenLoopAgentParams p;
    return std::make_unique<OpenLoopAgent>(p);
  }
  if (method == "pose_6dof") {  // the same closed-loop agent on the pose estimate
    InsertionAgentParams p;
    return std::make_unique<InsertionAgent>(p);
  }
  throw InputError(scenario.source, "/methods", "unknown method '" + method + "'");
}

std::shared_ptr<const PoseKeypointEstimator> MakeGraspedEstimator(const std::string& method, const Scenario& s,
                                                                  const std::string& objects_out) {
  if (method != "pose_6dof") return nullptr;  // the keypoint methods act on the detection
  if (s.task == "wiping") return MakeWipingEstimator(s, objects_out);
  const PoseBaselineSpec& spec = s.pose_6dof;
  const std::string objects_dir = std::string(KPAM2_SOURCE_DIR) + "/objects";
  objects::ObjectInstance templ;
  if (IsLego(s)) {
    objects::BrickParams params = objects::LoadCatalogBrick(objects_dir, spec.template_catalog);
    params.name = "template_" + spec.template_catalog;
    templ = objects::MakeBrick(params, s.lego, objects_out);
  } else {
    objects::PegParams params = objects::LoadCatalogPeg(objects_dir, spec.template_catalog, CatalogDir(s.task));
    params.name = "template_" + spec.template_catalog;
    templ = objects::MakePeg(params, objects_out);
  }
  PoseEstimatorParams p;
  p.width = spec.width_px;
  p.height = spec.height_px;
  p.fov_y_rad = spec.fov_y_rad;
  p.distance_m = spec.distance_m;
  p.views = spec.views;
  p.noise = spec.noise;
  p.template_points = spec.template_points;
  return std::make_shared<PoseKeypointEstimator>(templ, HeldKeypoint(s), p);
}


}  // namespace kpam2::experiment
