#include "scenario/scenario.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "common/error.h"
#include "common/json_strict.h"
#include "scenario/json_fields.h"
#include "scenario/scenario_start.h"
#include "scenario/scenario_hardware.h"
#include "scenario/task_format.h"
#include "objects/eraser.h"
#include "objects/object_instance.h"
#include "objects/peg_params_json.h"
#include "objects/user_mesh.h"

namespace kpam2::experiment {
namespace {

namespace fs = std::filesystem;
using internal::kOrientationSigmaDeg;
using internal::kPlacementMm;
using internal::kPositionSigmaMm;
using internal::kYawDeg;
using internal::Bounds;
using internal::Child;
using internal::FieldReader;
using internal::FromSi;
using internal::Json;
using internal::Unit;

// The keys of every scenario; the tasks add their own blocks (TaskFormat::block_keys).
const std::vector<std::string> kTopKeys = {
    "name",          "description",        "task", "seed",    "instances",    "grasp",
    "placement",     "perception",         "hole", "methods", "time_limit_s", "success_depth_mm",
    "force_limit_N", "approach_height_mm", "sim", "wrist_sensor", "actuation", "controller", "gripper", "renders", "pose_6dof", "start", "kpam2"};
const std::vector<std::string> kMethods = {"closed_loop", "open_loop", "pose_6dof"};
const std::vector<std::string> kMethodsNotYet = {};

// Sanity bounds, in the JSON units (documented in scenarios/README.md).
const Bounds kGraspOffsetMm{-50, 50};
const Bounds kGraspAngleDeg{-90, 90};
const Bounds kGripForceN{1, 80};  // the WSG 50's range reaches 80 N
const Bounds kClearanceMm{0, 10, true};
const Bounds kHoleDepthMm{0, 200, true};
const Bounds kHoleChamferMm{0, 20};
const Bounds kHoleWallMm{0, 100, true};
const Bounds kHoleBaseMm{0, 100, true};
const Bounds kTimeLimitS{0, 3600, true};
const Bounds kSuccessDepthMm{0, 200, true};
const Bounds kForceLimitN{0, 10000, true};
const Bounds kApproachHeightMm{0, 500};
const Bounds kDensity{1, 25000};
constexpr int kMaxTrials = 100000;
constexpr int kMaxRenders = 100000;

std::string Join(const std::vector<std::string>& items) {
  std::string s;
  for (size_t i = 0; i < items.size(); ++i) s += (i ? ", " : "") + items[i];
  return s;
}

bool Contains(const std::vector<std::string>& items, const std::string& s) {
  for (const auto& i : items) {
    if (i == s) return true;
  }
  return false;
}

// Names end up in file names and record ids: letters, digits, '_', '-', '.', not starting with '.',
// at most kMaxNameBytes — a file system allows 255 bytes per path component, and the run appends
// to names (the longest: an instance's ".keypoints.json", a trial's "<method>_<index>_first.png").
constexpr size_t kMaxNameBytes = 128;
bool IsSafeName(const std::string& s) {
  if (s.empty() || s[0] == '.' || s.size() > kMaxNameBytes) return false;
  for (char c : s) {
    const bool ok =
        (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}
const char* kSafeNameRule = "a name of letters, digits, '_', '-', '.' (not starting with '.', at most 128 bytes)";

// A path from the scenario, relative to the scenario's directory; absolute and normalised.
std::string ResolvePath(const std::string& base_dir, const std::string& value) {
  fs::path p(value);
  if (p.is_relative()) p = fs::path(base_dir) / p;
  return fs::absolute(p).lexically_normal().string();
}

// Lazily lists the catalog once; an unreadable catalog is reported once per instance that needs it.
class Catalog {
 public:
  // `task`: the scenario's task, whose catalog it is (null: an unknown task, an empty catalog).
  Catalog(std::string objects_dir, const TaskFormat* task)
      : objects_dir_(std::move(objects_dir)), category_dir_(task ? task->catalog_dir() : ""), task_(task) {}
  const TaskFormat* task() const { return task_; }
  const std::string& dir() const { return objects_dir_; }
  const std::string& category_dir() const { return category_dir_; }
  // The catalog's names, or nullptr with `problem` set.
  const std::vector<std::string>* Names(std::string* problem) {
    if (!listed_) {
      listed_ = true;
      try {
        if (task_) names_ = objects::ListCatalogPegs(objects_dir_, category_dir_);
      } catch (const std::exception& e) {
        problem_ = e.what();
      }
    }
    *problem = problem_;
    return problem_.empty() ? &names_ : nullptr;
  }

 private:
  std::string objects_dir_;
  std::string category_dir_;
  bool listed_ = false;
  std::vector<std::string> names_;
  std::string problem_;
  const TaskFormat* task_ = nullptr;
};

void ReadCatalogInstance(FieldReader& r, const Json& j, const std::string& ptr, Catalog& catalog, InstanceSpec* spec) {
  r.String(j, ptr, "catalog", true, &spec->catalog);
  if (spec->catalog.empty()) return;
  const std::string here = Child(ptr, "catalog");
  std::string problem;
  const auto* names = catalog.Names(&problem);
  if (!names) {
    r.Error(here, "cannot read the object catalog in " + catalog.dir() + ": " + problem);
    return;
  }
  if (!Contains(*names, spec->catalog)) {
    r.Error(here, "unknown catalog peg \"" + spec->catalog + "\"; expected one of: " +
                      (names->empty() ? std::string("(the catalog is empty)") : Join(*names)));
    return;
  }
  try {
    catalog.task()->LoadCatalogEntry(catalog.dir(), spec->catalog);
  } catch (const std::exception& e) {
    r.Error(here, "catalog entry \"" + spec->catalog + "\" is invalid: " + e.what());
  }
}

void ReadFileField(FieldReader& r, const Json& j, const std::string& ptr, const std::string& key,
                   const std::string& base_dir, std::string* path) {
  std::string value;
  if (!r.Require(j, ptr, key, "a file path (relative to the scenario's directory)")) return;
  r.String(j, ptr, key, true, &value);
  if (value.empty()) return;
  if (value.find('\0') != std::string::npos) {  // the file system would see only the part before it
    r.Error(Child(ptr, key), "expected a file path without NUL characters, got " + internal::Excerpt(j.at(key)));
    return;
  }
  const std::string resolved = ResolvePath(base_dir, value);
  std::error_code ec;
  if (!fs::is_regular_file(resolved, ec)) {
    r.Error(Child(ptr, key), "expected an existing file; not found: " + resolved +
                                 " (relative paths are resolved against " + base_dir + ")");
    return;
  }
  *path = resolved;
}

// The keypoint file must be readable and hold the peg's `peg_end` keypoint.
void CheckKeypointFile(FieldReader& r, const std::string& ptr, const std::string& path) {
  try {
    if (objects::LoadKeypointFile(path).count("peg_end") == 0) {
      r.Error(ptr, "expected a keypoint file with a \"peg_end\" keypoint; " + path + " has none");
    }
  } catch (const std::exception& e) {
    r.Error(ptr, std::string("expected a valid keypoint file: ") + e.what());
  }
}

// Reads the instances; `clean` maps the /instances index of each one read without errors to its
// index in `out`.
void ReadInstances(FieldReader& r, const Json& root, const std::string& base_dir, Catalog& catalog,
                   std::vector<InstanceSpec>* out, std::map<size_t, size_t>* clean) {
  if (!r.Require(root, "", "instances", "a non-empty array of instances")) return;
  const Json& arr = root.at("instances");
  if (!arr.is_array() || arr.empty()) {
    r.Error("/instances", "expected a non-empty array of instances, got " + internal::Excerpt(arr));
    return;
  }
  for (size_t i = 0; i < arr.size(); ++i) {
    const std::string ptr = Child("/instances", i);
    const Json& j = arr[i];
    const size_t errors_before = r.errors().size();
    if (!r.Object(j, ptr, {"name", "catalog", "params", "mesh", "keypoints", "density_kg_m3", "tuned_on"})) continue;
    InstanceSpec spec;
    const int sources =
        int(j.contains("catalog")) + int(j.contains("params")) + int(j.contains("mesh") || j.contains("keypoints"));
    if (sources != 1) {
      r.Error(ptr, std::string(sources == 0 ? "no source given" : "more than one source given") +
                       ": expected exactly one of \"catalog\", \"params\", or \"mesh\" with \"keypoints\"");
    } else if (j.contains("catalog")) {
      ReadCatalogInstance(r, j, ptr, catalog, &spec);
      spec.name = spec.catalog;
    } else if (catalog.task() && !catalog.task()->catalog_only_rule().empty()) {
      r.Error(j.contains("params") ? Child(ptr, "params") : Child(ptr, "mesh"), catalog.task()->catalog_only_rule());
    } else if (j.contains("params")) {
      const std::string here = Child(ptr, "params");
      if (j.at("params").is_object()) {
        spec.params = objects::PegParamsFromJson(j.at("params"), r.file(), here, r.errors());
      } else {
        r.Error(here, "expected an object of peg parameters, got " + internal::Excerpt(j.at("params")));
      }
      r.Require(j, ptr, "name", std::string(kSafeNameRule) + " (required for inline params)");
    } else {
      ReadFileField(r, j, ptr, "mesh", base_dir, &spec.mesh_path);
      ReadFileField(r, j, ptr, "keypoints", base_dir, &spec.keypoints_path);
      if (!spec.keypoints_path.empty()) CheckKeypointFile(r, Child(ptr, "keypoints"), spec.keypoints_path);
      r.Number(j, ptr, "density_kg_m3", Unit::kSi, kDensity, &spec.mesh_density_kg_m3);
      if (!spec.mesh_path.empty()) spec.name = fs::path(spec.mesh_path).stem().string();
    }
    if (j.contains("density_kg_m3") && (j.contains("catalog") || j.contains("params"))) {
      r.Error(Child(ptr, "density_kg_m3"), "expected only with \"mesh\" (catalog and inline pegs carry their own)");
    }
    r.String(j, ptr, "name", true, &spec.name);
    if (!spec.name.empty() && !IsSafeName(spec.name)) {
      r.Error(j.contains("name") ? Child(ptr, "name") : ptr,
              std::string("expected ") + kSafeNameRule + " as the instance name, got \"" + spec.name + "\"" +
                  (j.contains("name") ? "" : " (the default; give a \"name\")"));
    }
    if (spec.params) spec.params->name = spec.name;
    r.Bool(j, ptr, "tuned_on", &spec.tuned_on);
    for (size_t k = 0; k < out->size(); ++k) {
      if (!spec.name.empty() && (*out)[k].name == spec.name) {
        r.Error(j.contains("name") ? Child(ptr, "name") : ptr, "duplicate instance name \"" + spec.name + "\" (also " +
                                                                   Child("/instances", k) + "); expected unique names");
        break;  // once per instance, not once per earlier copy (n copies would give n^2 / 2 errors)
      }
    }
    out->push_back(std::move(spec));
    if (r.errors().size() == errors_before) (*clean)[i] = out->size() - 1;
  }
}

void ReadGripper(FieldReader& r, const Json& root, GraspHold* hold) {
  if (!root.contains("gripper")) return;
  const Json& j = root.at("gripper");
  if (!r.Object(j, "/gripper", {"hold", "grip_force_N"})) return;
  r.String(j, "/gripper", "hold", false, &hold->mode);
  if (hold->mode != "fingers" && hold->mode != "weld")
    r.Error("/gripper/hold", "expected \"weld\" or \"fingers\", got " + internal::Excerpt(j.at("hold")));
  r.Number(j, "/gripper", "grip_force_N", Unit::kSi, kGripForceN, &hold->grip_force_N);
}

void ReadGrasp(FieldReader& r, const Json& root, GraspPerturbation* g) {
  if (!root.contains("grasp")) return;
  const Json& j = root.at("grasp");
  if (!r.Object(j, "/grasp", {"along_mm", "across_mm", "roll_deg", "pitch_deg", "yaw_deg"})) return;
  r.RangeField(j, "/grasp", "along_mm", Unit::kMm, kGraspOffsetMm, &g->along_m);
  r.RangeField(j, "/grasp", "across_mm", Unit::kMm, kGraspOffsetMm, &g->across_m);
  r.RangeField(j, "/grasp", "roll_deg", Unit::kDeg, kGraspAngleDeg, &g->roll_rad);
  r.RangeField(j, "/grasp", "pitch_deg", Unit::kDeg, kGraspAngleDeg, &g->pitch_rad);
  r.RangeField(j, "/grasp", "yaw_deg", Unit::kDeg, kGraspAngleDeg, &g->yaw_rad);
}

void ReadPlacement(FieldReader& r, const Json& root, Placement* p) {
  if (!root.contains("placement")) return;
  const Json& j = root.at("placement");
  if (!r.Object(j, "/placement", {"x_mm", "y_mm", "yaw_deg", "list"})) return;
  if (!j.contains("list")) {
    r.RangeField(j, "/placement", "x_mm", Unit::kMm, kPlacementMm, &p->x_m);
    r.RangeField(j, "/placement", "y_mm", Unit::kMm, kPlacementMm, &p->y_m);
    r.RangeField(j, "/placement", "yaw_deg", Unit::kDeg, kYawDeg, &p->yaw_rad);
    return;
  }
  for (const char* key : {"x_mm", "y_mm", "yaw_deg"}) {
    if (j.contains(key)) r.Error(Child("/placement", key), "expected either \"list\" or ranges, not both");
  }
  const Json& list = j.at("list");
  if (!list.is_array() || list.empty()) {
    r.Error("/placement/list", "expected a non-empty array of {x_mm, y_mm, yaw_deg}, got " + internal::Excerpt(list));
    return;
  }
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string ptr = Child("/placement/list", i);
    PlacementPose pose;
    if (r.Object(list[i], ptr, {"x_mm", "y_mm", "yaw_deg"})) {
      r.Require(list[i], ptr, "x_mm", kPlacementMm.Describe(Unit::kMm));
      r.Require(list[i], ptr, "y_mm", kPlacementMm.Describe(Unit::kMm));
      r.Number(list[i], ptr, "x_mm", Unit::kMm, kPlacementMm, &pose.x_m);
      r.Number(list[i], ptr, "y_mm", Unit::kMm, kPlacementMm, &pose.y_m);
      r.Number(list[i], ptr, "yaw_deg", Unit::kDeg, kYawDeg, &pose.yaw_rad);
    }
    p->list.push_back(pose);
  }
}

void ReadNoise(FieldReader& r, const Json& parent, const std::string& ptr, const std::string& key, DetectionNoise* n) {
  if (!parent.contains(key)) return;
  const std::string here = Child(ptr, key);
  const Json& j = parent.at(key);
  if (!r.Object(j, here, {"position_sigma_mm", "orientation_sigma_deg"})) return;
  r.Number(j, here, "position_sigma_mm", Unit::kMm, kPositionSigmaMm, &n->position_sigma_m);
  r.Number(j, here, "orientation_sigma_deg", Unit::kDeg, kOrientationSigmaDeg, &n->orientation_sigma_rad);
}

void ReadPerception(FieldReader& r, const Json& root, PerceptionSpec* p) {
  if (!root.contains("perception")) return;
  const Json& j = root.at("perception");
  if (!r.Object(j, "/perception", {"grasped", "fixture"})) return;
  ReadNoise(r, j, "/perception", "grasped", &p->grasped);
  ReadNoise(r, j, "/perception", "fixture", &p->fixture);
}

void ReadPoseBaseline(FieldReader& r, const Json& root, Catalog& catalog, PoseBaselineSpec* p) {
  if (!root.contains("pose_6dof")) return;
  const Json& j = root.at("pose_6dof");
  if (!r.Object(j, "/pose_6dof", {"template", "template_points", "camera", "depth_noise"})) return;
  if (j.contains("template")) {
    r.String(j, "/pose_6dof", "template", true, &p->template_catalog);
    std::string problem;
    const auto* names = catalog.Names(&problem);
    if (!names) {
      r.Error("/pose_6dof/template", "cannot read the object catalog in " + catalog.dir() + ": " + problem);
    } else if (!p->template_catalog.empty() && !Contains(*names, p->template_catalog)) {
      r.Error("/pose_6dof/template",
              "unknown catalog peg \"" + p->template_catalog + "\"; expected one of: " + Join(*names));
    }
  }
  r.Integer(j, "/pose_6dof", "template_points", 1000, 200000, &p->template_points);
  if (j.contains("camera")) {
    const Json& c = j.at("camera");
    const std::string ptr = "/pose_6dof/camera";
    if (r.Object(c, ptr, {"width_px", "height_px", "fov_y_deg", "distance_mm", "views"})) {
      r.Integer(c, ptr, "width_px", 64, 4096, &p->width_px);
      r.Integer(c, ptr, "height_px", 64, 4096, &p->height_px);
      r.Number(c, ptr, "fov_y_deg", Unit::kDeg, Bounds{10, 120}, &p->fov_y_rad);
      r.Number(c, ptr, "distance_mm", Unit::kMm, Bounds{100, 2000}, &p->distance_m);
      internal::ReadViews(r, c, ptr, &p->views);
    }
  }
  if (j.contains("depth_noise")) {
    const Json& n = j.at("depth_noise");
    const std::string ptr = "/pose_6dof/depth_noise";
    if (r.Object(n, ptr, {"axial_sigma_at_1m_mm", "lateral_sigma_px", "baseline_mm", "disparity_step_px", "edge_jump_mm",
                          "edge_dropout_px", "grazing_dropout_deg"})) {
      DepthNoiseParams& d = p->noise;
      r.Number(n, ptr, "axial_sigma_at_1m_mm", Unit::kMm, Bounds{0, 50}, &d.axial_sigma_at_1m_m);
      r.Number(n, ptr, "lateral_sigma_px", Unit::kSi, Bounds{0, 5}, &d.lateral_sigma_px);
      r.Number(n, ptr, "baseline_mm", Unit::kMm, Bounds{0, 500}, &d.baseline_m);
      r.Number(n, ptr, "disparity_step_px", Unit::kSi, Bounds{0, 2}, &d.disparity_step_px);
      r.Number(n, ptr, "edge_jump_mm", Unit::kMm, Bounds{0, 100}, &d.edge_jump_m);
      r.Integer(n, ptr, "edge_dropout_px", 0, 10, &d.edge_dropout_px);
      r.Number(n, ptr, "grazing_dropout_deg", Unit::kDeg, Bounds{0, 90}, &d.grazing_dropout_rad);
    }
  }
}

void ReadHole(FieldReader& r, const Json& root, objects::HoleParams* h) {
  if (!root.contains("hole")) return;
  const Json& j = root.at("hole");
  if (!r.Object(j, "/hole", {"clearance_mm", "depth_mm", "chamfer_mm", "wall_mm", "base_mm"})) return;
  r.Number(j, "/hole", "clearance_mm", Unit::kMm, kClearanceMm, &h->clearance_m);
  r.Number(j, "/hole", "depth_mm", Unit::kMm, kHoleDepthMm, &h->depth_m);
  r.Number(j, "/hole", "chamfer_mm", Unit::kMm, kHoleChamferMm, &h->chamfer_m);
  r.Number(j, "/hole", "wall_mm", Unit::kMm, kHoleWallMm, &h->wall_m);
  r.Number(j, "/hole", "base_mm", Unit::kMm, kHoleBaseMm, &h->base_m);
}

void ReadMethods(FieldReader& r, const Json& root, const std::string& base_dir, std::vector<MethodSpec>* out) {
  if (!r.Require(root, "", "methods", "a non-empty array of {name, trials}")) return;
  const Json& arr = root.at("methods");
  if (!arr.is_array() || arr.empty()) {
    r.Error("/methods", "expected a non-empty array of {name, trials}, got " + internal::Excerpt(arr));
    return;
  }
  const std::string trials_rule = "an integer in [1, " + std::to_string(kMaxTrials) + "]";
  for (size_t i = 0; i < arr.size(); ++i) {
    const std::string ptr = Child("/methods", i);
    MethodSpec m;
    if (!r.Object(arr[i], ptr, {"name", "trials", "agent", "params"})) continue;
    if (arr[i].contains("agent") && arr[i].contains("params"))
      r.Error(Child(ptr, "params"), "a plug-in agent's parameters go in its \"agent\" object (/agent/params)");
    const bool external = arr[i].contains("agent");
    if (external) internal::ReadExternalAgent(r, arr[i].at("agent"), Child(ptr, "agent"), base_dir, &m.agent);
    if (r.Require(arr[i], ptr, "name", "one of: " + Join(kMethods))) {
      r.String(arr[i], ptr, "name", true, &m.name);
      if (external) {
        const bool word = !m.name.empty() && m.name.size() <= kMaxNameBytes &&
                          std::all_of(m.name.begin(), m.name.end(), [](char ch) {
                            return (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '_';
                          });
        if (!m.name.empty() && (Contains(kMethods, m.name) || !word))
          r.Error(Child(ptr, "name"), "a plug-in agent's method needs a name of its own (lower-case letters, digits, _, at most 128; "
                                      "not one of " + Join(kMethods) + "), got \"" + m.name + "\"");
      } else if (!m.name.empty() && Contains(kMethodsNotYet, m.name)) {
        r.Error(Child(ptr, "name"),
                "method \"" + m.name + "\" is not available yet; expected one of: " + Join(kMethods));
      } else if (!m.name.empty() && !Contains(kMethods, m.name)) {
        r.Error(Child(ptr, "name"), "unknown method \"" + m.name + "\"; expected one of: " + Join(kMethods));
      }
    }
    if (r.Require(arr[i], ptr, "trials", trials_rule)) r.Integer(arr[i], ptr, "trials", 1, kMaxTrials, &m.trials);
    for (size_t k = 0; k < out->size(); ++k) {
      if (!m.name.empty() && (*out)[k].name == m.name) {
        r.Error(Child(ptr, "name"),
                "duplicate method \"" + m.name + "\" (also " + Child("/methods", k) + "); expected each method once");
        break;
      }
    }
    out->push_back(m);
  }
}

Json ParseFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open the scenario file");
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path, "", "cannot read the scenario file: it is a directory");
  // Up to a bound: /dev/zero or an endless pipe must not take the memory (`<(…)` is fine).
  std::stringstream text;
  std::vector<char> buffer(1 << 16);
  for (std::streamsize total = 0; in.read(buffer.data(), std::streamsize(buffer.size())) || in.gcount() > 0;) {
    if ((total += in.gcount()) > (64 << 20)) throw InputError(path, "", "cannot read the scenario file: larger than 64 MiB");
    text.write(buffer.data(), in.gcount());
  }
  Json j;
  try {
    j = Json::parse(text.str());
  } catch (const Json::exception& e) {  // parse_error, and out_of_range for a number beyond double (1e400)
    std::string what = e.what();
    const auto bracket = what.find("] ");
    if (what.rfind("[json.exception", 0) == 0 && bracket != std::string::npos) what = what.substr(bracket + 2);
    throw InputError(path, "", "invalid JSON: " + what);
  }
  RejectDuplicateKeys(text.str(), path);
  return j;
}

}  // namespace

namespace internal {
// For the readers in other files (scenario_hardware.cc).
void ReadScenarioFileField(FieldReader& r, const Json& j, const std::string& ptr, const std::string& key,
                           const std::string& base_dir, std::string* path) {
  ReadFileField(r, j, ptr, key, base_dir, path);
}
std::string ResolveScenarioPath(const std::string& base_dir, const std::string& value) {
  return ResolvePath(base_dir, value);
}
}  // namespace internal


Scenario LoadScenarioWith(const std::string& path, const std::string& objects_dir, const TaskFormats& tasks) {
  return LoadScenarioJsonWith(ParseFile(path), path, objects_dir, tasks);
}

Scenario LoadScenarioJsonWith(const Json& root, const std::string& path, const std::string& objects_dir,
                              const TaskFormats& tasks) {
  InputErrors errors;
  FieldReader r(path, &errors);
  Scenario s;
  s.source = path;
  s.name = fs::path(path).stem().string();
  std::vector<std::string> top_keys = kTopKeys;
  std::vector<std::string> task_ids;
  for (const TaskFormat* t : tasks.all) {
    task_ids.push_back(t->id());
    for (const std::string& key : t->block_keys()) top_keys.push_back(key);
  }
  if (!r.Object(root, "", top_keys)) errors.ThrowIfAny();

  const size_t errors_before_name = errors.size();
  r.String(root, "", "name", true, &s.name);
  if (errors.size() == errors_before_name && !IsSafeName(s.name)) {
    r.Error("/name", std::string("expected ") + kSafeNameRule + ", got \"" + s.name + "\"" +
                         (root.contains("name") ? "" : " (the default: the file name)"));
  }
  r.String(root, "", "description", false, &s.description);
  if (!tasks.all.empty()) s.task = tasks.all.front()->id();  // the default
  r.String(root, "", "task", true, &s.task);
  const TaskFormat* task = tasks.Find(s.task);
  if (!task) {
    r.Error("/task", "unknown or unavailable task \"" + s.task + "\"; expected one of: " + Join(task_ids));
  }
  r.Unsigned64(root, "", "seed", &s.seed);

  const std::string base_dir = fs::absolute(fs::path(path)).parent_path().lexically_normal().string();
  // (An unknown task's instances are checked against the first task's catalog, the default's.)
  const TaskFormat* catalog_task = task ? task : tasks.all.empty() ? nullptr : tasks.all.front();
  Catalog catalog(objects_dir, catalog_task);
  std::map<size_t, size_t> instance_clean;  // /instances index → s.instances index
  ReadInstances(r, root, base_dir, catalog, &s.instances, &instance_clean);
  ReadGrasp(r, root, &s.grasp);
  ReadGripper(r, root, &s.hold);
  ReadPlacement(r, root, &s.placement);
  ReadPerception(r, root, &s.perception);
  ReadPoseBaseline(r, root, catalog, &s.pose_6dof);
  const size_t errors_before_hole = errors.size();
  ReadHole(r, root, &s.hole);
  bool hole_clean = errors.size() == errors_before_hole;
  internal::ReadStart(r, root, &s.start);
  internal::CheckStartFaces(r, tasks, s.task, s.start);
  if (s.start.lying_pick == "regrasp" && s.hold.mode != "fingers") {
    r.Error("/start/lying_pick", "expected \"hold_at_end\" with /gripper/hold \"" + s.hold.mode +
                                     "\": a welded object cannot be let go to be picked again");
  }

  // The tasks' own blocks: the scenario's task reads its own, a block of another task is an error.
  const size_t errors_before_blocks = errors.size();
  if (task) s.task_block = task->ReadBlocks(r, root);
  const bool blocks_clean = errors.size() == errors_before_blocks;
  for (const TaskFormat* other : tasks.all) {
    if (other == task) continue;
    for (const std::string& key : other->block_keys()) {
      if (root.contains(key)) {
        other->RejectBlocks(r, root, s.task);
        break;
      }
    }
  }
  ReadMethods(r, root, base_dir, &s.methods);
  if (task) internal::ReadMethodParams(r, root, *task, &s.methods);
  if (task) task->CheckScenario(r, root, s);
  r.Number(root, "", "time_limit_s", Unit::kSi, kTimeLimitS, &s.time_limit_s);
  r.Number(root, "", "success_depth_mm", Unit::kMm, kSuccessDepthMm, &s.success_depth_m);
  r.Number(root, "", "force_limit_N", Unit::kSi, kForceLimitN, &s.force_limit_N);
  r.Number(root, "", "approach_height_mm", Unit::kMm, kApproachHeightMm, &s.approach_height_m);
  internal::ReadSim(r, root, &s.sim);
  internal::ReadWristSensor(r, root, &s.wrist_sensor);
  internal::ReadActuation(r, root, s.sim.time_step_s, &s.actuation);
  internal::ReadController(r, root, &s.controller);
  if (s.actuation.control_period_s == 0) s.actuation.control_period_s = s.sim.time_step_s;
  r.Integer(root, "", "renders", 0, kMaxRenders, &s.renders);

  if (s.hole.chamfer_m >= s.hole.depth_m) {  // MakeHoleFor needs the entry chamfer in [0, depth)
    hole_clean = false;
    r.Error("/hole/chamfer_mm", "expected less than the hole depth (" +
                                    internal::FormatShortest(FromSi(s.hole.depth_m, Unit::kMm)) + " mm), got " +
                                    internal::FormatShortest(FromSi(s.hole.chamfer_m, Unit::kMm)));
  }
  if (s.success_depth_m > s.hole.depth_m) {
    r.Error("/success_depth_mm", "expected at most the hole depth (" +
                                     internal::FormatShortest(FromSi(s.hole.depth_m, Unit::kMm)) + " mm), got " +
                                     internal::FormatShortest(FromSi(s.success_depth_m, Unit::kMm)));
  }
  if (task) {
    for (const auto& [i, k] : instance_clean) {
      task->CheckInstance(r, s.instances[k], Child("/instances", i), s, catalog.dir(), hole_clean, blocks_clean);
    }
  }
  errors.ThrowIfAny();
  return s;
}


}  // namespace kpam2::experiment
