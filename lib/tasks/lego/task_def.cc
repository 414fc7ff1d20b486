// The LEGO task behind the Task interface (task_def.h).
#include "tasks/lego/task_def.h"

#include <nlohmann/json.hpp>

#include "agent/agent_params.h"
#include "agent/lego_agent.h"
#include "agent/open_loop_agent.h"
#include "common/error.h"
#include "tasks/insertion/insertion_task.h"
#include "tasks/insertion/task_def.h"
#include "tasks/lego/lego_task.h"

namespace kpam2::experiment {
namespace {

using internal::Bounds;
using internal::FieldReader;
using internal::FromSi;
using internal::Json;
using internal::Unit;

const char* kId = "lego_block";

void ReadLego(FieldReader& r, const Json& root, objects::LegoFitParams* l) {
  if (!root.contains("lego")) return;
  const Json& j = root.at("lego");
  if (!r.Object(j, "/lego", {"clearance_mm", "stud_lead_in_mm", "margin_studs"})) return;
  r.Number(j, "/lego", "clearance_mm", Unit::kMm, Bounds{0, objects::kMaxLegoClearanceM * 1e3}, &l->clearance_m);
  r.Number(j, "/lego", "stud_lead_in_mm", Unit::kMm, Bounds{0, objects::kMaxLegoLeadInM * 1e3}, &l->stud_lead_in_m);
  r.Integer(j, "/lego", "margin_studs", 0, objects::kMaxLegoMarginStuds, &l->margin_studs);
}

class LegoBlockTask : public Task {
 public:
  std::string id() const override { return kId; }
  std::string catalog_dir() const override { return "lego"; }
  void LoadCatalogEntry(const std::string& objects_dir, const std::string& name) const override {
    objects::LoadCatalogBrick(objects_dir, name);
  }
  std::string catalog_only_rule() const override {
    return std::string("expected \"catalog\": the ") + kId + " task takes its bricks from objects/lego/";
  }
  std::vector<std::string> block_keys() const override { return {"lego"}; }
  std::shared_ptr<const TaskBlock> ReadBlocks(FieldReader& r, const Json& root) const override {
    auto b = std::make_shared<LegoBlock>();
    ReadLego(r, root, &b->fit);
    return b;
  }
  void RejectBlocks(FieldReader& r, const Json& root, const std::string& task) const override {
    const size_t before = r.errors().size();
    objects::LegoFitParams unused;
    ReadLego(r, root, &unused);
    if (r.errors().size() == before) r.Error("/lego", std::string("expected only with \"task\": \"") + kId + "\"");
  }
  void CheckInstance(FieldReader& r, const InstanceSpec& spec, const std::string& ptr, const Scenario& s,
                     const std::string& objects_dir, bool hole_clean, bool block_clean) const override {
    if (!block_clean) return;
    const objects::LegoFitParams& fit = s.Block<LegoBlock>().fit;
    try {
      objects::BrickParams params = objects::LoadCatalogBrick(objects_dir, spec.catalog);
      params.name = spec.name;
      objects::BuildBaseplateFor(objects::BuildBrick(params, fit), fit);
    } catch (const std::exception& e) {
      r.Error(ptr, std::string("cannot build this brick and its baseplate: ") + e.what());
    }
  }

  std::string title() const override { return "LEGO block"; }
  int table_row() const override { return 2; }
  std::string held_keypoint() const override { return "brick_bottom"; }
  std::string fixture_keypoint() const override { return "stud_target"; }

  InstanceObjects BuildInstance(const Scenario& s, const InstanceSpec& spec, const std::string& objects_out) const override {
    const objects::LegoFitParams& fit = s.Block<LegoBlock>().fit;
    InstanceObjects p;
    objects::BrickParams params = objects::LoadCatalogBrick(std::string(KPAM2_SOURCE_DIR) + "/objects", spec.catalog);
    params.name = spec.name;
    p.held = objects::MakeBrick(params, fit, objects_out);
    p.fixture = objects::MakeBaseplateFor(p.held, fit, objects_out);
    p.tuned_on = spec.tuned_on;
    return p;
  }

  // closed_loop and pose_6dof: the LEGO agent; open_loop: the same trajectory without feedback:
  // level over the perceived target, descend until the brick bottom is 2 mm below the perceived
  // plate (pressing ~6 N when seated), hold.
  static OpenLoopAgentParams OpenLoopDefaults() {
    OpenLoopAgentParams p;
    p.target_depth_m = 0.002;
    return p;
  }
  NamedParams AgentParams(const std::string& method) const override {
    if (method == "open_loop") return ValuesOf(OpenLoopDefaults());
    return ValuesOf(LegoAgentParams{});
  }
  std::unique_ptr<Agent> MakeAgent(const std::string& method, const Scenario& s, const InstanceObjects&,
                                   const TrialDraws&, bool) const override {
    const NamedParams& params = MethodParams(s, method);
    if (method == "closed_loop" || method == "pose_6dof")
      return std::make_unique<LegoAgent>(WithParams(LegoAgentParams{}, params));
    if (method == "open_loop") return std::make_unique<OpenLoopAgent>(WithParams(OpenLoopDefaults(), params));
    throw InputError(s.source, "/methods", "unknown method '" + method + "'");
  }

  objects::ObjectInstance BuildTemplate(const Scenario& s, const std::string& objects_out) const override {
    objects::BrickParams params =
        objects::LoadCatalogBrick(std::string(KPAM2_SOURCE_DIR) + "/objects", s.pose_6dof.template_catalog);
    params.name = "template_" + s.pose_6dof.template_catalog;
    return objects::MakeBrick(params, s.Block<LegoBlock>().fit, objects_out);
  }

  Isometry3 FixturePose(const Scenario& s, const InstanceObjects& inst, const TrialDraws& d) const override {
    return PlacedFixturePose(s, inst, fixture_keypoint(), d);
  }
  Isometry3 StartPose(const Scenario& s, const Isometry3& X_WF_est) const override {
    return PegStartPose(X_WF_est, s.approach_height_m);
  }
  // The fingertips on the brick's sides.
  double FingerOpening(const InstanceObjects& inst) const override { return 0.5 * inst.held.grasp_width_m; }
  int SymmetryOrder(const InstanceObjects&) const override { return 2; }  // a brick, every half turn

  TrialOutcome Run(const TaskTrial& t, const RobotModel& robot, Agent& agent, const FrameHook& hook,
                   TrialRecord* r) const override {
    const Scenario& s = *t.scenario;
    PegHoleTrialSetup setup = InsertionTrialSetup(*this, t);
    setup.score_end = ScoreBrickOnStuds;
    const PegHoleOutcome out = RunPegHoleTrial(robot, setup, agent, hook);
    r->final_depth_m = out.final_depth_m;
    r->final_lateral_m = out.final_lateral_m;
    r->penetration_flag = out.peak_penetration_m > 0.5 * s.Block<LegoBlock>().fit.clearance_m;
    return out;
  }

  // Close, low and from the brick's end (the fingers hold its sides), turned with the plate.
  TaskView View() const override {
    TaskView v;
    v.target_H = Vector3(0, 0, 0.008);
    v.eye_H = Vector3(0.10, -0.014, 0.058);
    return v;
  }
  Isometry3 ViewFrame(const Scenario&, const TrialDraws& d) const override {
    Isometry3 X_WH = Isometry3::Identity();
    X_WH.translation() = Vector3(d.placement[0], d.placement[1], objects::kLegoPlateThicknessM);
    X_WH.linear() = Eigen::AngleAxisd(d.placement[2], Vector3::UnitZ()).toRotationMatrix();
    return X_WH;
  }

};

}  // namespace

void LegoBlock::WriteResolved(nlohmann::ordered_json* j) const {
  (*j)["lego"]["clearance_mm"] = FromSi(fit.clearance_m, Unit::kMm);
  (*j)["lego"]["stud_lead_in_mm"] = FromSi(fit.stud_lead_in_m, Unit::kMm);
  (*j)["lego"]["margin_studs"] = fit.margin_studs;
}

std::unique_ptr<const Task> MakeLegoBlockTask() { return std::make_unique<LegoBlockTask>(); }

}  // namespace kpam2::experiment
