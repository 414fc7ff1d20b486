// The whiteboard-wiping task behind the Task interface (task_def.h).
#include "tasks/wiping/task_def.h"

#include <nlohmann/json.hpp>

#include "agent/agent_params.h"
#include "agent/wiping_agent.h"
#include "common/error.h"
#include "objects/eraser.h"
#include "tasks/wiping/wiping_task.h"

namespace kpam2::experiment {
namespace {

using internal::Bounds;
using internal::FieldReader;
using internal::FromSi;
using internal::Json;
using internal::Unit;

const char* kId = "wiping";

void ReadWiping(FieldReader& r, const Json& root, WipingSpec* w) {
  if (!root.contains("wiping")) return;
  const Json& j = root.at("wiping");
  const std::string ptr = "/wiping";
  if (!r.Object(j, ptr, {"strip_length_mm", "strip_width_mm", "cell_mm", "coverage_threshold", "normal_force_N",
                         "table_force_N", "board_margin_mm", "board_depth_mm", "board_thickness_mm", "rim_height_mm",
                         "rim_width_mm", "press_force_N"})) {
    return;
  }
  r.Number(j, ptr, "strip_length_mm", Unit::kMm, Bounds{20, 1000, true}, &w->strip_length_m);
  r.Number(j, ptr, "strip_width_mm", Unit::kMm, Bounds{2, 200, true}, &w->strip_width_m);
  r.Number(j, ptr, "cell_mm", Unit::kMm, Bounds{0.5, 20, true}, &w->cell_m);
  r.Number(j, ptr, "coverage_threshold", Unit::kSi, Bounds{0, 1, true}, &w->coverage_threshold);
  r.Number(j, ptr, "normal_force_N", Unit::kSi, Bounds{0, 100}, &w->normal_force_N);
  r.Number(j, ptr, "table_force_N", Unit::kSi, Bounds{0, 100}, &w->table_force_N);
  r.Number(j, ptr, "board_margin_mm", Unit::kMm, Bounds{0, 1000}, &w->board_margin_m);
  r.Number(j, ptr, "board_depth_mm", Unit::kMm, Bounds{10, 2000, true}, &w->board_depth_m);
  r.Number(j, ptr, "board_thickness_mm", Unit::kMm, Bounds{1, 100, true}, &w->board_thickness_m);
  r.Number(j, ptr, "rim_height_mm", Unit::kMm, Bounds{0.5, 50, true}, &w->rim_height_m);
  r.Number(j, ptr, "rim_width_mm", Unit::kMm, Bounds{1, 100, true}, &w->rim_width_m);
  r.Number(j, ptr, "press_force_N", Unit::kSi, Bounds{0.1, 50, true}, &w->press_force_N);
  if (w->board_depth_m <= w->strip_width_m) {
    r.Error("/wiping/board_depth_mm", "expected more than the strip width (" +
                                          internal::FormatShortest(FromSi(w->strip_width_m, Unit::kMm)) + " mm)");
  }
}


// The board frame (board_edge) of a trial's draws in W: placed on the table top.
Isometry3 BoardPose(const WipingSpec& w, const TrialDraws& d) {
  Isometry3 X_WB = Isometry3::Identity();
  X_WB.linear() = Eigen::AngleAxisd(d.placement[2], Vector3::UnitZ()).toRotationMatrix();
  X_WB.translation() = Vector3(d.placement[0], d.placement[1], w.board_thickness_m);
  return X_WB;
}

objects::WhiteboardParams BoardParams(const WipingSpec& w) {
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

std::string ObjectsDir() { return std::string(KPAM2_SOURCE_DIR) + "/objects"; }

class WipingTask : public Task {
 public:
  std::string id() const override { return kId; }
  std::string catalog_dir() const override { return "erasers"; }
  void LoadCatalogEntry(const std::string& objects_dir, const std::string& name) const override {
    objects::LoadCatalogEraser(objects_dir, name);
  }
  std::vector<std::string> block_keys() const override { return {"wiping"}; }
  std::shared_ptr<const TaskBlock> ReadBlocks(FieldReader& r, const Json& root) const override {
    auto w = std::make_shared<WipingSpec>();
    ReadWiping(r, root, w.get());
    return w;
  }
  void RejectBlocks(FieldReader& r, const Json& root, const std::string& task) const override {
    r.Error("/wiping", std::string("applies only to the task \"") + kId + "\" (this scenario's task is \"" + task + "\")");
  }
  // The pose baseline's template must be an eraser: the default template is a peg.
  void CheckScenario(FieldReader& r, const Json& root, const Scenario& s) const override {
    if (root.contains("pose_6dof") && root.at("pose_6dof").is_object() && root.at("pose_6dof").contains("template")) {
      return;
    }
    for (const MethodSpec& m : s.methods) {
      if (m.name == "pose_6dof") {
        r.Error("/pose_6dof/template", "expected a catalog eraser as the pose baseline's template (the default, \"" +
                                           s.pose_6dof.template_catalog + "\", is a peg)");
      }
    }
  }
  // Catalog erasers only (checked by building them).
  void CheckInstance(FieldReader& r, const InstanceSpec& spec, const std::string& ptr, const Scenario&,
                     const std::string& objects_dir, bool, bool) const override {
    if (spec.catalog.empty()) {
      r.Error(ptr, "expected a \"catalog\" eraser (objects/erasers/) for the wiping task");
      return;
    }
    try {
      objects::BuildEraser(objects::LoadCatalogEraser(objects_dir, spec.catalog));
    } catch (const std::exception& e) {
      r.Error(internal::Child(ptr, "catalog"), std::string("cannot build this eraser: ") + e.what());
    }
  }

  std::string title() const override { return "Whiteboard wiping"; }
  int table_row() const override { return 0; }
  std::string held_keypoint() const override { return "pad_center"; }
  std::string fixture_keypoint() const override { return "board_edge"; }

  InstanceObjects BuildInstance(const Scenario& s, const InstanceSpec& spec, const std::string& objects_out) const override {
    InstanceObjects p;
    objects::EraserParams params = objects::LoadCatalogEraser(ObjectsDir(), spec.catalog);
    params.name = spec.name;
    p.held = objects::MakeEraser(params, objects_out);
    p.fixture = objects::MakeWhiteboard(BoardParams(s.Block<WipingSpec>()), objects_out);
    p.tuned_on = spec.tuned_on;
    return p;
  }

  // closed_loop and pose_6dof: the wiping agent; open_loop: the same agent without force feedback.
  // The pad's half-width as the method knows it: the keypoint methods detect the pad's sides (the
  // detection's position noise, its own stream); the pose baseline has its template's.
  NamedParams AgentParams(const std::string&) const override { return ValuesOf(WipingAgentParams{}); }
  std::unique_ptr<Agent> MakeAgent(const std::string& method, const Scenario& s, const InstanceObjects& inst,
                                   const TrialDraws& d, bool pose_estimate) const override {
    const WipingSpec& w = s.Block<WipingSpec>();
    Rng width_rng(StreamSeed(d.seed, Stream::kPadWidth));
    double half_width =
        0.5 * inst.held.parameters.at("pad_width_m") + s.perception.grasped.position_sigma_m * width_rng.Normal();
    if (pose_estimate) {
      half_width = 0.5 * objects::BuildEraser(objects::LoadCatalogEraser(ObjectsDir(), s.pose_6dof.template_catalog))
                             .parameters.at("pad_width_m");
    }
    WipingAgentParams p = WithParams(WipingAgentParams{}, MethodParams(s, method));
    p.strip_length_m = w.strip_length_m;
    p.press_force_N = w.press_force_N;
    p.pad_half_width_m = half_width;
    if (method == "closed_loop" || method == "pose_6dof") return std::make_unique<WipingAgent>(p);
    if (method == "open_loop") {
      p.force_feedback = false;
      return std::make_unique<WipingAgent>(p);
    }
    throw InputError(s.source, "/methods", "unknown method '" + method + "'");
  }

  objects::ObjectInstance BuildTemplate(const Scenario& s, const std::string& objects_out) const override {
    objects::EraserParams params = objects::LoadCatalogEraser(ObjectsDir(), s.pose_6dof.template_catalog);
    params.name = "template_" + s.pose_6dof.template_catalog;
    return objects::MakeEraser(params, objects_out);
  }

  Isometry3 FixturePose(const Scenario& s, const InstanceObjects& inst, const TrialDraws& d) const override {
    return BoardPose(s.Block<WipingSpec>(), d) * inst.fixture.keypoints.at(fixture_keypoint());
  }
  Isometry3 StartPose(const Scenario& s, const Isometry3& X_WF_est) const override {
    return WipingStartPose(X_WF_est, s.Block<WipingSpec>().strip_width_m, s.approach_height_m);
  }
  // Symmetric pads and centred handles: every half turn.
  int SymmetryOrder(const InstanceObjects&) const override { return 2; }

  TrialOutcome Run(const TaskTrial& t, const RobotModel& robot, Agent& agent, const FrameHook& hook,
                   TrialRecord* r) const override {
    const WipingSpec& w = t.scenario->Block<WipingSpec>();
    WipingTrialSetup setup;
    static_cast<TrialCommon&>(setup) = t.common;
    setup.eraser = &t.instance->held;
    setup.board = &t.instance->fixture;
    setup.X_WB = t.X_WF;
    setup.X_WB_est = t.X_WF_est;
    setup.criteria.strip_length_m = w.strip_length_m;
    setup.criteria.strip_width_m = w.strip_width_m;
    setup.criteria.cell_m = w.cell_m;
    setup.criteria.coverage_threshold = w.coverage_threshold;
    setup.criteria.normal_force_N = w.normal_force_N;
    setup.criteria.table_force_N = w.table_force_N;
    const WipingOutcome out = RunWipingTrial(robot, setup, agent, hook);
    r->coverage = out.coverage;
    return out;
  }

  // A board lying on the table, a ~300 mm strip wiped: from the side, ~45° down, farther.
  TaskView View() const override {
    TaskView v;
    v.target_H = Vector3(0, 0, 0.03);
    v.eye_H = Vector3(0.22, -0.38, 0.44);
    v.fov_y_deg = 45;
    return v;
  }
  // The strip's middle.
  Isometry3 ViewFrame(const Scenario& s, const TrialDraws& d) const override {
    const WipingSpec& w = s.Block<WipingSpec>();
    return BoardPose(w, d) * Isometry3(Eigen::Translation3d(0.5 * w.strip_length_m, -0.5 * w.strip_width_m, 0));
  }
};

}  // namespace

void WipingSpec::WriteResolved(nlohmann::ordered_json* j) const {
  const WipingSpec& w = *this;
  nlohmann::ordered_json& q = (*j)["wiping"];
    q["strip_length_mm"] = FromSi(w.strip_length_m, Unit::kMm);
    q["strip_width_mm"] = FromSi(w.strip_width_m, Unit::kMm);
    q["cell_mm"] = FromSi(w.cell_m, Unit::kMm);
    q["coverage_threshold"] = w.coverage_threshold;
    q["normal_force_N"] = w.normal_force_N;
    q["table_force_N"] = w.table_force_N;
    q["board_margin_mm"] = FromSi(w.board_margin_m, Unit::kMm);
    q["board_depth_mm"] = FromSi(w.board_depth_m, Unit::kMm);
    q["board_thickness_mm"] = FromSi(w.board_thickness_m, Unit::kMm);
    q["rim_height_mm"] = FromSi(w.rim_height_m, Unit::kMm);
    q["rim_width_mm"] = FromSi(w.rim_width_m, Unit::kMm);
    q["press_force_N"] = w.press_force_N;
  }

std::unique_ptr<const Task> MakeWipingTask() { return std::make_unique<WipingTask>(); }

}  // namespace kpam2::experiment
