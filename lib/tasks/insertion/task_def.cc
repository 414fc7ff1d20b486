// The peg-hole and USB-port tasks behind the Task interface (task_def.h).
#include "tasks/insertion/task_def.h"

#include <algorithm>

#include "agent/agent_params.h"
#include "agent/insertion_agent.h"
#include "agent/open_loop_agent.h"
#include "common/error.h"
#include "objects/peg_hole.h"
#include "objects/peg_params_json.h"
#include "objects/section.h"
#include "objects/user_mesh.h"
#include "tasks/insertion/insertion_task.h"

namespace kpam2::experiment {
namespace {

using internal::FieldReader;

class InsertionTask : public Task {
 public:
  InsertionTask(std::string id, std::string title, int row, std::string catalog, TaskView view)
      : id_(std::move(id)), title_(std::move(title)), row_(row), catalog_(std::move(catalog)), view_(view) {}

  std::string id() const override { return id_; }
  std::string catalog_dir() const override { return catalog_; }
  void LoadCatalogEntry(const std::string& objects_dir, const std::string& name) const override {
    objects::LoadCatalogPeg(objects_dir, name, catalog_);
  }
  bool objects_can_lie() const override { return true; }

  // Builds the peg and, when the hole block is clean, its hole: a mesh or keypoint file that the
  // parser alone cannot judge (empty, not a closed surface, not convex, peg_end off the axis) or a
  // hole that cannot be made is reported here.
  void CheckInstance(FieldReader& r, const InstanceSpec& spec, const std::string& ptr, const Scenario& s,
                     const std::string& objects_dir, bool hole_clean, bool block_clean) const override {
    objects::ObjectInstance peg;
    try {
      if (!spec.mesh_path.empty()) {
        peg = objects::BuildUserPeg(spec.mesh_path, spec.keypoints_path, spec.mesh_density_kg_m3);
      } else {
        objects::PegParams params = spec.params ? *spec.params : objects::LoadCatalogPeg(objects_dir, spec.catalog, catalog_);
        params.name = spec.name;
        peg = objects::BuildPeg(params);
      }
    } catch (const InputError& e) {  // names the mesh or the keypoint file, and where in it
      const bool keypoints = !spec.keypoints_path.empty() && e.file() == spec.keypoints_path;
      r.Error(spec.mesh_path.empty() ? ptr : internal::Child(ptr, keypoints ? "keypoints" : "mesh"), e.what());
      return;
    } catch (const std::exception& e) {
      r.Error(ptr, std::string("cannot build this peg: ") + e.what());
      return;
    }
    peg.name = spec.name;
    if (!hole_clean) return;
    try {
      objects::BuildHoleFor(peg, s.hole);
    } catch (const std::exception& e) {
      r.Error(ptr, std::string("cannot build the hole for this peg: ") + e.what());
    }
  }

  std::string title() const override { return title_; }
  int table_row() const override { return row_; }
  std::string held_keypoint() const override { return "peg_end"; }
  std::string fixture_keypoint() const override { return "hole_top"; }

  InstanceObjects BuildInstance(const Scenario& s, const InstanceSpec& spec, const std::string& objects_out) const override {
    InstanceObjects p;
    if (!spec.mesh_path.empty()) {
      p.held = objects::LoadUserPeg(spec.mesh_path, spec.keypoints_path, spec.mesh_density_kg_m3, objects_out);
    } else {
      objects::PegParams params = spec.params ? *spec.params
                                              : objects::LoadCatalogPeg(std::string(KPAM2_SOURCE_DIR) + "/objects",
                                                                        spec.catalog, catalog_);
      params.name = spec.name;
      p.held = objects::MakePeg(params, objects_out);
    }
    p.held.name = spec.name;
    p.fixture = objects::MakeHoleFor(p.held, s.hole, objects_out);
    p.tuned_on = spec.tuned_on;
    return p;
  }

  // closed_loop and pose_6dof: the insertion agent (the pose baseline on its estimate); open_loop:
  // the same trajectory without feedback.
  NamedParams AgentParams(const std::string& method) const override {
    if (method == "open_loop") return ValuesOf(OpenLoopAgentParams{});
    return ValuesOf(InsertionAgentParams{});
  }
  std::unique_ptr<Agent> MakeAgent(const std::string& method, const Scenario& s, const InstanceObjects&,
                                   const TrialDraws&, bool) const override {
    const NamedParams& params = MethodParams(s, method);
    if (method == "closed_loop" || method == "pose_6dof") return std::make_unique<InsertionAgent>(WithParams(InsertionAgentParams{}, params));
    if (method == "open_loop") return std::make_unique<OpenLoopAgent>(WithParams(OpenLoopAgentParams{}, params));
    throw InputError(s.source, "/methods", "unknown method '" + method + "'");
  }

  objects::ObjectInstance BuildTemplate(const Scenario& s, const std::string& objects_out) const override {
    objects::PegParams params = objects::LoadCatalogPeg(std::string(KPAM2_SOURCE_DIR) + "/objects",
                                                        s.pose_6dof.template_catalog, catalog_);
    params.name = "template_" + s.pose_6dof.template_catalog;
    return objects::MakePeg(params, objects_out);
  }

  Isometry3 FixturePose(const Scenario& s, const InstanceObjects& inst, const TrialDraws& d) const override {
    return PlacedFixturePose(s, inst, fixture_keypoint(), d);
  }
  Isometry3 StartPose(const Scenario& s, const Isometry3& X_WF_est) const override {
    return PegStartPose(X_WF_est, s.approach_height_m);
  }

  // A rectangle every half turn, a square every quarter, a regular polygon at each side, a round
  // section at each facet; a USB plug or a user's mesh not at all.
  int SymmetryOrder(const InstanceObjects& inst) const override {
    const auto& prm = inst.held.parameters;
    const auto code = prm.find("section_code"), sides = prm.find("sides");
    if (code == prm.end()) return 1;
    const auto section = static_cast<objects::Section>(static_cast<int>(code->second));
    const int n = sides == prm.end() ? 1 : static_cast<int>(sides->second);
    return section == objects::Section::kSquare      ? 4
           : section == objects::Section::kRectangle ? 2
           : section == objects::Section::kUsbA      ? 1
                                                     : std::max(1, n);
  }

  TrialOutcome Run(const TaskTrial& t, const RobotModel& robot, Agent& agent, const FrameHook& hook,
                   TrialRecord* r) const override {
    const Scenario& s = *t.scenario;
    const PegHoleOutcome out = RunPegHoleTrial(robot, InsertionTrialSetup(*this, t), agent, hook);
    r->final_depth_m = out.final_depth_m;
    r->final_lateral_m = out.final_lateral_m;
    r->penetration_flag = out.peak_penetration_m > 0.5 * s.hole.clearance_m;
    return out;
  }

  TaskView View() const override { return view_; }
  // The hole's top, in W's axes.
  Isometry3 ViewFrame(const Scenario& s, const TrialDraws& d) const override {
    Isometry3 X_WH = Isometry3::Identity();
    X_WH.translation() = Vector3(d.placement[0], d.placement[1], s.hole.depth_m + s.hole.base_m);
    return X_WH;
  }

 private:
  std::string id_, title_;
  int row_;
  std::string catalog_;
  TaskView view_;
};

TaskView MakeView(const Vector3& target_H, const Vector3& eye_H, double fov_y_deg) {
  TaskView v;
  v.target_H = target_H;
  v.eye_H = eye_H;
  v.fov_y_deg = fov_y_deg;
  return v;
}

}  // namespace

PegHoleTrialSetup InsertionTrialSetup(const Task& task, const TaskTrial& t) {
  PegHoleTrialSetup setup;
  static_cast<TrialCommon&>(setup) = t.common;
  setup.peg = &t.instance->held;
  setup.hole = &t.instance->fixture;
  setup.held_keypoint = task.held_keypoint();
  setup.fixture_keypoint = task.fixture_keypoint();
  setup.X_WH = t.X_WF;
  setup.X_WH_est = t.X_WF_est;
  setup.success_depth_m = t.scenario->success_depth_m;
  setup.clearance_m = t.scenario->hole.clearance_m;
  return setup;
}

Isometry3 PlacedFixturePose(const Scenario& s, const InstanceObjects& inst, const std::string& fixture_keypoint,
                            const TrialDraws& d) {
  const auto top = inst.fixture.parameters.find("top_z_m");
  Isometry3 X_WHo = Isometry3::Identity();
  X_WHo.linear() = Eigen::AngleAxisd(d.placement[2], Vector3::UnitZ()).toRotationMatrix();
  X_WHo.translation() = Vector3(d.placement[0], d.placement[1],
                                top != inst.fixture.parameters.end() ? top->second : s.hole.depth_m + s.hole.base_m);
  return X_WHo * inst.fixture.keypoints.at(fixture_keypoint);
}

// The hole block, the peg above it, the fingers and the gripper.
std::unique_ptr<const Task> MakePegHoleTask() {
  return std::make_unique<InsertionTask>("peg_hole", "Printed peg-hole", 1, "pegs",
                                         MakeView(Vector3(0, 0, 0.06), Vector3(0.34, -0.40, 0.19), 38));
}

// As for peg_hole, closer: the port and the drive are small. USB drives are pegs with the standard
// USB-A plug, ports with their tongue.
std::unique_ptr<const Task> MakeUsbPortTask() {
  return std::make_unique<InsertionTask>("usb_port", "USB port", 3, "usb",
                                         MakeView(Vector3(0, 0, 0.04), Vector3(0.19, -0.23, 0.12), 38));
}

}  // namespace kpam2::experiment
