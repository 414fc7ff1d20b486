// The generic trial: one trial of any task from a scenario's draws (the task does what is its
// own, tasks/task.h), the render hook, and what a method's perception is made of; see trial.h.
#include "tasks/trial.h"

#include <csignal>
#include <cstdlib>
#include <limits>
#include <optional>
#include <stdexcept>

#include <opencv2/videoio.hpp>

#include "common/error.h"
#include "agent/plugin_agent.h"
#include "agent/process_agent.h"
#include "perception/pose_estimator.h"
#include "common/profile.h"
#include "render/png_writer.h"
#include "render/renderer.h"
#include "render/thread_context.h"
#include "tasks/common/pick.h"
#include "tasks/common/pick_detection.h"
#include "tasks/common/task_common.h"
#include "tasks/common/trial_log.h"
#include "tasks/registry.h"
#include "viz/depth_views.h"
#include "viz/world_scene.h"

namespace kpam2::experiment {
namespace {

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
TrialRecord DrawnRecord(const Scenario& s, const InstanceObjects& inst, const std::string& method, const TrialDraws& d) {
  TrialRecord r;
  r.trial = d.index;
  r.id = method + "/" + std::to_string(d.index);
  r.task = s.task;
  r.method = method;
  r.instance = inst.held.name;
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
  const std::uint64_t camera_seed = StreamSeed(d.seed, Stream::kPoseCamera);
  return [estimator, camera_seed](const sim::World& world, int body, const Isometry3& X_WG,
                                  const Isometry3& X_GK_detected) {
    std::optional<ScopedPart> timed(std::in_place, ProfilePart::kRendering);
    const std::vector<DepthView> views =
        viz::RenderDepthViews(world, estimator->CameraPoses(X_WG, X_GK_detected), estimator->Intrinsics());
    timed.emplace(ProfilePart::kPerception);
    const int segment = HeldObjectSegmentId(world, body);  // (the object's pixels)
    const GraspedPoseEstimate p = estimator->Estimate(views, segment, X_WG, X_GK_detected, camera_seed);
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
std::optional<PickOutcome> PickForTrial(const Scenario& s, const Task& task, const InstanceObjects& inst,
                                        const RobotModel& robot, const Isometry3& X_WH, const Isometry3& X_WH_est,
                                        const Isometry3& X_WK_start_est, const TrialDraws& d, TrialRecord* r) {
  // (Written when the resolved scenario says regrasp: with lying faces only, so that a replay of
  // the resolved file writes the same record.)
  if (s.start.HasLyingFace() && s.start.lying_pick == "regrasp") r->stood_up = false;
  // No detection, no detection error (null in the record): the drawn one is the grasped start's.
  constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  r->peg_keypoint_error_m = r->peg_keypoint_error_rad = kNone;
  try {
    const PickOutcome pick = RunScenarioPick(s, inst, robot, task.held_keypoint(), task.SymmetryOrder(inst), X_WH,
                                             X_WH_est, X_WK_start_est, d);
    if (r->stood_up.has_value()) r->stood_up = pick.regrasped;
    if (pick.X_WK_detected) {
      const Isometry3 E = pick.X_WK_true.inverse() * *pick.X_WK_detected;
      r->peg_keypoint_error_m = E.translation().norm();
      r->peg_keypoint_error_rad = pick.detection_error_rad;  // (up to the fit's symmetry)
    }
    r->sim_time_s = pick.sim_time_s;
    if (pick.ok) return pick;
    r->failure = pick.failure;
    r->failure_detail = pick.detail;
  } catch (const std::exception& e) {
    r->failure = Failure::kError;
    r->failure_detail = std::string("pick: ") + e.what();
  }
  r->success = false;
  r->estimate_error_m = r->estimate_error_rad = kNone;  // no method acted on an estimate
  // Nor did the task run: nothing was inserted, pressed or pushed into (sim_time_s: the pick's).
  r->final_depth_m = r->final_lateral_m = r->peak_force_N = r->peak_penetration_m = kNone;
  return std::nullopt;
}

// The turn of the keypoint the pick's X_GK_est is of, relative to the object's own (about its z:
// a symmetric fit's relabelling, PickOutcome::keypoint_turn_rad).
Isometry3 KeypointTurn(const PickOutcome& pick) {
  return Isometry3(Eigen::AngleAxisd(pick.keypoint_turn_rad, Vector3::UnitZ()));
}

}  // namespace

// One trial of `method` on the draws `d`: the frames from the draws (truth for the world, truth ×
// detection error for perception), or from the pick when the trial starts on the table; the
// method's agent and perception; then the task runs it. Never throws for a failure inside the
// trial: that becomes Failure::kError with the message. `fault`: the agent fails at its first
// step (KPAM2_INJECT_FAULT).
TrialRecord RunOneTrial(const Scenario& s, const InstanceObjects& inst, const RobotModel& robot, const std::string& method,
                        const PoseKeypointEstimator* estimator, const TrialDraws& d, const FrameHook& hook,
                        const InjectedFault* fault, const std::string& log_path, int log_every,
                        double frame_period_s, double* physics_s) {
  const Task& task = FindTask(s.task);
  TrialRecord r = DrawnRecord(s, inst, method, d);
  const std::string held_keypoint = task.held_keypoint();
  TaskTrial t;
  t.scenario = &s;
  t.instance = &inst;
  t.draws = &d;
  TrialCommon& c = t.common;
  c.held_by_fingers = s.hold.mode == "fingers";
  c.grip_force_N = s.hold.grip_force_N;
  // Welded, the fingers stand where the task puts them; held, they start just clear of the object
  // where the drawn grasp holds it.
  const DrawnGrasp grasp = DrawnGraspOf(robot, inst.held, d.grasp, c.held_by_fingers, task.FingerOpening(inst));
  c.X_GO = grasp.X_GO;
  c.finger_opening_m = grasp.finger_opening_m;
  Isometry3 turn = Isometry3::Identity();  // of the keypoint the pick relabelled (KeypointTurn)
  Isometry3 X_GK_true = c.X_GO * inst.held.keypoints.at(held_keypoint);
  c.X_GK_est = X_GK_true * d.peg_error;
  t.X_WF = task.FixturePose(s, inst, d);
  t.X_WF_est = t.X_WF * d.hole_error;
  if (s.start.mode == "on_table") {
    // The fixture body, true and perceived, from its keypoint's pose (X_HF: the keypoint in the body).
    const Isometry3 X_HF = inst.fixture.keypoints.at(task.fixture_keypoint());
    // The full pipeline: from the table through detection, grasp and the kPAM target to the
    // closed-loop start; the achieved grasp and the detection-based X_GK replace the drawn ones.
    const std::optional<PickOutcome> pick =
        PickForTrial(s, task, inst, robot, t.X_WF * X_HF.inverse(), t.X_WF_est * X_HF.inverse(),
                     task.StartPose(s, t.X_WF_est), d, &r);
    if (!pick) return r;
    c.X_GO = pick->X_GO;
    turn = KeypointTurn(*pick);
    X_GK_true = c.X_GO * inst.held.keypoints.at(held_keypoint) * turn;
    c.X_GK_est = pick->X_GK_est;
    c.q_seed = pick->q_end;
    c.finger_opening_m = pick->finger_q + (c.held_by_fingers ? kFingerClearanceM : 0.0);
    c.detection_follows_grip = false;  // the pick's detection is a real one
  }
  c.approach_height_m = s.approach_height_m;
  c.time_limit_s = s.time_limit_s;
  c.force_limit_N = s.force_limit_N;
  c.sim = s.sim;
  c.sensor = s.wrist_sensor;
  c.control_period_s = s.actuation.control_period_s;
  c.command_delay_s = s.actuation.command_delay_s;
  c.controller.damping_ratio = s.controller.damping_ratio;
  c.controller.null_space_damping_per_s = s.controller.null_space_damping_per_s;
  c.controller.joint_damping_about_reference = s.controller.joint_damping_about_reference;
  c.controller.armature_scale = s.sim.reflected_inertia_scale;  // the controller knows the arm's motors
  c.sensor_seed = d.sensor_seed;
  c.frame_period_s = hook ? frame_period_s : 0;
  std::shared_ptr<TrialLog> log;  // the true_ columns: the held keypoint relative to the fixture's
  if (!log_path.empty()) {
    log = std::make_shared<TrialLog>(log_path, t.X_WF, inst.held.keypoints.at(held_keypoint), inst.held.name,
                                     log_every);
    c.on_step = [log](const sim::World& world, const StepRecord& step) { log->Row(world, step); };
  }
  if (estimator) {
    c.estimate_grasped = EstimatorOf(estimator, d);
  } else if (s.start.mode == "on_table" && s.start.in_hand_look) {
    c.estimate_grasped = InHandLook(s.pose_6dof, s.start, inst.held.keypoints.at(held_keypoint), task.SymmetryOrder(inst),
                                    StreamSeed(d.seed, Stream::kInHandLook));
  }
  try {
    const MethodSpec* spec = nullptr;
    for (const MethodSpec& m : s.methods) spec = m.name == method ? &m : spec;
    std::unique_ptr<Agent> agent;
    if (spec && spec->agent) {
      const ExternalAgentSpec& e = *spec->agent;
      const PluginTrial trial{s.task, method, r.instance, e.params_json, r.trial, r.seed};
      agent = e.plugin.empty() ? MakeProcessAgent(ProcessCommand{e.command, e.working_dir, e.timeout_ms}, trial)
                               : MakePluginAgent(e.plugin, trial);
    } else {
      agent = task.MakeAgent(method, s, inst, d, estimator != nullptr);
    }
    if (fault) agent = std::make_unique<FaultInjectingAgent>(std::move(agent), *fault);
    const TrialOutcome out = task.Run(t, robot, *agent, hook, &r);
    r.success = out.success;
    r.failure = out.failure;
    r.failure_detail = out.detail;
    r.peak_force_N = out.peak_force_N;
    r.peak_penetration_m = out.peak_penetration_m;
    r.sim_time_s += out.sim_time_s;  // after the pick's, if any
    r.contact_profile = out.contact_profile;
    if (out.X_GO_start) r.free_motion_force_N = out.free_motion_force_N;  // (the loop started)
    if (c.held_by_fingers && out.X_GO_start) {  // (the loop started)
      r.grasp_settle_m = out.grasp_settle_m;
      r.grasp_settle_rad = out.grasp_settle_rad;
    }
    if (c.held_by_fingers && out.slip_measured) {
      r.grasp_slip_m = out.grasp_slip_m;
      r.grasp_slip_rad = out.grasp_slip_rad;
    }
    // Held by the fingers, the truth the estimate is scored against is the grasp they settled on.
    if (out.X_GO_start) X_GK_true = *out.X_GO_start * inst.held.keypoints.at(held_keypoint) * turn;
    RecordEstimate(out.estimate, X_GK_true, out.X_GK_used, &r);
    *physics_s = out.physics_wall_s;
  } catch (const AgentError& e) {
    r.success = false;
    r.failure = Failure::kAgentError;
    r.failure_detail = e.what();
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
  return FindTask(s.task).BuildInstance(s, spec, objects_out);
}

std::shared_ptr<const PoseKeypointEstimator> MakeGraspedEstimator(const std::string& method, const Scenario& s,
                                                                  const std::string& objects_out) {
  if (method != "pose_6dof") return nullptr;  // the keypoint methods act on the detection
  const Task& task = FindTask(s.task);
  const PoseBaselineSpec& spec = s.pose_6dof;
  PoseEstimatorParams p;
  p.width = spec.width_px;
  p.height = spec.height_px;
  p.fov_y_rad = spec.fov_y_rad;
  p.distance_m = spec.distance_m;
  p.views = spec.views;
  p.noise = spec.noise;
  p.template_points = spec.template_points;
  return std::make_shared<PoseKeypointEstimator>(task.BuildTemplate(s, objects_out), task.held_keypoint(), p);
}

TaskView DefaultTaskView(const std::string& task) { return FindTask(task).View(); }

}  // namespace kpam2::experiment
