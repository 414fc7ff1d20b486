#include "scenario/scenario_hardware.h"

#include <algorithm>
#include <cmath>

#include "agent/plugin_agent.h"
#include "agent/process_agent.h"
#include "scenario/task_format.h"

namespace kpam2::experiment::internal {
namespace {

const Bounds kForceNoiseN{0, 100};
const Bounds kTorqueNoiseNm{0, 10};
const Bounds kCutoffHz{0, 10000};
const Bounds kControlPeriodMs{0, 100};
const Bounds kCommandDelayMs{0, 100};
const Bounds kDampingRatio{0, 10};
const Bounds kNullSpaceDampingPerS{0, 1000};
const Bounds kTimeStepS{1e-4, 1e-2};
const Bounds kResidual{0, 1};
const Bounds kSlopMm{0, 1};
const Bounds kErp{0, 1};
const Bounds kFriction{0, 10};
const Bounds kGravity{-100, 100};
const Bounds kLinkSpeed{0, 1000, true};
const Bounds kMaxPenetrationMm{0, 1000, true};
const Bounds kScale{0, 10};  // a fraction of a model quantity: reflected inertia, joint losses, friction
constexpr int kMaxSolverIterations = 1000;
const Bounds kSolrefTimeS{1e-4, 1};    // MuJoCo: at least two steps (checked against the step below)
const Bounds kSolrefDampRatio{0, 10, true};
const Bounds kSolimpD{1e-4, 0.9999};   // MuJoCo clamps solimp's d to [0.0001, 0.9999]
const Bounds kSolimpWidthM{0, 1, true};
const Bounds kImpratio{1e-4, 1000};
constexpr int kMaxNoslip = 1000;

// A fixed-length array of numbers at obj[key] (SI units), element i within *bounds[i]; written to
// *out[i] only when every element is good. `what` completes "expected a …" in the error.
void ReadNumberArray(FieldReader& r, const Json& obj, const std::string& ptr, const char* key, const std::string& what,
                     const std::vector<const Bounds*>& bounds, const std::vector<double*>& out) {
  if (!obj.contains(key)) return;
  const Json& a = obj.at(key);
  const std::string p = Child(ptr, key);
  if (!a.is_array() || a.size() != bounds.size()) {
    r.Error(p, "expected a " + what + ", got " + Excerpt(a));
    return;
  }
  std::vector<double> v(bounds.size());
  bool ok = true;
  for (size_t i = 0; i < v.size(); ++i) ok = r.NumberAt(a[i], Child(p, i), Unit::kSi, *bounds[i], &v[i]) && ok;
  if (ok)
    for (size_t i = 0; i < v.size(); ++i) *out[i] = v[i];
}

// The "mujoco" block of "sim": MuJoCo's own attribute names and units (solref [timeconst s,
// dampratio], solimp [dmin, dmax, width m], impratio, noslip_iterations).
void ReadMujoco(FieldReader& r, const Json& sim, sim::MujocoContactParams* m) {
  if (!sim.contains("mujoco")) return;
  const Json& j = sim.at("mujoco");
  const std::string ptr = "/sim/mujoco";
  if (!r.Object(j, ptr, {"solref", "solimp", "impratio", "noslip_iterations"})) return;
  ReadNumberArray(r, j, ptr, "solref", "2-element array [time constant s, damping ratio]",
                  {&kSolrefTimeS, &kSolrefDampRatio}, {&m->solref_timeconst_s, &m->solref_dampratio});
  ReadNumberArray(r, j, ptr, "solimp", "3-element array [dmin, dmax, width m]", {&kSolimpD, &kSolimpD, &kSolimpWidthM},
                  {&m->solimp_dmin, &m->solimp_dmax, &m->solimp_width_m});
  r.Number(j, ptr, "impratio", Unit::kSi, kImpratio, &m->impratio);
  r.Integer(j, ptr, "noslip_iterations", 0, kMaxNoslip, &m->noslip_iterations);
}

}  // namespace

void ReadSim(FieldReader& r, const Json& root, sim::WorldParams* s) {
  if (!root.contains("sim")) return;
  const Json& j = root.at("sim");
  if (!r.Object(j, "/sim",
                {"time_step_s", "solver_iterations", "solver_residual_threshold", "contact_slop_mm", "contact_erp",
                 "gravity_mps2", "robot_friction", "max_link_speed_mps", "max_penetration_mm", "persistent_contacts",
                 "reflected_inertia_scale", "joint_dynamics_scale", "friction_scale", "engine", "mujoco"})) {
    return;
  }
  r.Number(j, "/sim", "time_step_s", Unit::kSi, kTimeStepS, &s->time_step_s);
  r.Integer(j, "/sim", "solver_iterations", 1, kMaxSolverIterations, &s->solver_iterations);
  r.Number(j, "/sim", "solver_residual_threshold", Unit::kSi, kResidual, &s->solver_residual_threshold);
  r.Number(j, "/sim", "contact_slop_mm", Unit::kMm, kSlopMm, &s->contact_slop_m);
  r.Number(j, "/sim", "contact_erp", Unit::kSi, kErp, &s->contact_erp);
  ReadNumberArray(r, j, "/sim", "gravity_mps2", "three-element array [x, y, z] (m/s^2)", {&kGravity, &kGravity, &kGravity},
                  {&s->gravity_W.x(), &s->gravity_W.y(), &s->gravity_W.z()});
  r.Number(j, "/sim", "robot_friction", Unit::kSi, kFriction, &s->robot_friction);
  r.Number(j, "/sim", "friction_scale", Unit::kSi, kScale, &s->friction_scale);
  r.Number(j, "/sim", "max_link_speed_mps", Unit::kSi, kLinkSpeed, &s->max_link_speed_mps);
  r.Number(j, "/sim", "max_penetration_mm", Unit::kMm, kMaxPenetrationMm, &s->max_penetration_m);
  r.Bool(j, "/sim", "persistent_contacts", &s->persistent_contacts);
  r.Number(j, "/sim", "reflected_inertia_scale", Unit::kSi, kScale, &s->reflected_inertia_scale);
  r.Number(j, "/sim", "joint_dynamics_scale", Unit::kSi, kScale, &s->joint_dynamics_scale);
  if (j.contains("engine")) {
    std::string engine;
    r.String(j, "/sim", "engine", true, &engine);
    if (engine == "bullet") {
      s->engine = sim::Engine::kBullet;
    } else if (engine == "mujoco") {
#ifdef KPAM2_HAVE_MUJOCO
      s->engine = sim::Engine::kMujoco;
#else
      r.Error("/sim/engine", "expected \"bullet\": this kpam2 was built without MuJoCo (install libmujoco-dev, "
                             "as scripts/setup.sh does, and rebuild)");
#endif
    } else if (!engine.empty()) {
      r.Error("/sim/engine", "expected \"bullet\" or \"mujoco\", got " + Excerpt(j.at("engine")));
    }
  }
  ReadMujoco(r, j, &s->mujoco);
  if (s->mujoco.solref_timeconst_s < 2 * s->time_step_s * (1 - 1e-9) && j.contains("mujoco") &&
      j.at("mujoco").contains("solref")) {
    r.Error("/sim/mujoco/solref/0", "expected a contact time constant of at least two time steps (" +
                                        Excerpt(Json(2 * s->time_step_s)) + " s), as MuJoCo needs; got " +
                                        Excerpt(j.at("mujoco").at("solref").at(0)));
  }
}

// The wrist sensor's noise: white Gaussian per axis, then (cutoff_hz > 0) a first-order low-pass
// (sensing/ft_sensor.h); the keys absent keep the ideal sensor's zeros.
void ReadWristSensor(FieldReader& r, const Json& root, FtSensorParams* s) {
  if (!root.contains("wrist_sensor")) return;
  const Json& j = root.at("wrist_sensor");
  if (!r.Object(j, "/wrist_sensor",
                {"force_noise_sigma_N", "torque_noise_sigma_Nm", "cutoff_hz", "force_drift_N_per_sqrt_s",
                 "torque_drift_Nm_per_sqrt_s", "delay_ms", "source", "joint_torque_noise_sigma_Nm"}))
    return;
  if (j.contains("source")) {
    std::string source;
    r.String(j, "/wrist_sensor", "source", true, &source);
    if (source == "wrist_ft") {
      s->source = FtSensorParams::Source::kWristFt;
    } else if (source == "joint_torques") {
      s->source = FtSensorParams::Source::kJointTorques;
    } else if (!source.empty()) {
      r.Error("/wrist_sensor/source", "expected \"wrist_ft\" or \"joint_torques\", got " + internal::Excerpt(j.at("source")));
    }
  }
  r.Number(j, "/wrist_sensor", "joint_torque_noise_sigma_Nm", Unit::kSi, kTorqueNoiseNm, &s->joint_torque_noise_sigma_Nm);
  r.Number(j, "/wrist_sensor", "force_noise_sigma_N", Unit::kSi, kForceNoiseN, &s->force_noise_sigma_N);
  r.Number(j, "/wrist_sensor", "torque_noise_sigma_Nm", Unit::kSi, kTorqueNoiseNm, &s->torque_noise_sigma_Nm);
  r.Number(j, "/wrist_sensor", "cutoff_hz", Unit::kSi, kCutoffHz, &s->cutoff_hz);
  r.Number(j, "/wrist_sensor", "force_drift_N_per_sqrt_s", Unit::kSi, kForceNoiseN, &s->force_drift_N_per_sqrt_s);
  r.Number(j, "/wrist_sensor", "torque_drift_Nm_per_sqrt_s", Unit::kSi, kTorqueNoiseNm, &s->torque_drift_Nm_per_sqrt_s);
  r.Number(j, "/wrist_sensor", "delay_ms", Unit::kMm, kCommandDelayMs, &s->delay_s);  // ms → s: the mm factor
}

// The control period and command delay; each a whole number of the simulator's time steps.
void ReadActuation(FieldReader& r, const Json& root, double time_step_s, ActuationSpec* a) {
  if (!root.contains("actuation")) return;
  const Json& j = root.at("actuation");
  if (!r.Object(j, "/actuation", {"control_period_ms", "command_delay_ms"})) return;
  const auto steps = [&](const char* key, double value_s) {
    const double n = value_s / time_step_s;
    if (std::abs(n - std::round(n)) > 1e-6)
      r.Error(Child("/actuation", key), "expected a whole number of the simulator's time steps (" +
                                             internal::FormatFixed(time_step_s * 1e3, 4) + " ms), got " +
                                             internal::FormatFixed(value_s * 1e3, 4) + " ms");
  };
  // Milliseconds to seconds is the millimetre unit's factor.
  if (j.contains("control_period_ms") && r.NumberAt(j.at("control_period_ms"), "/actuation/control_period_ms",
                                                    Unit::kMm, kControlPeriodMs, &a->control_period_s)) {
    if (a->control_period_s == 0) {
      r.Error("/actuation/control_period_ms", "expected a period above 0 ms (leave it out for the simulator's time step)");
    } else {
      steps("control_period_ms", a->control_period_s);
    }
  }
  if (j.contains("command_delay_ms") && r.NumberAt(j.at("command_delay_ms"), "/actuation/command_delay_ms", Unit::kMm,
                                                   kCommandDelayMs, &a->command_delay_s))
    steps("command_delay_ms", a->command_delay_s);
}

// The torque controller's model-based damping (both 0, off, when absent).
void ReadController(FieldReader& r, const Json& root, ControllerSpec* c) {
  if (!root.contains("controller")) return;
  const Json& j = root.at("controller");
  if (!r.Object(j, "/controller", {"damping_ratio", "null_space_damping_per_s", "joint_damping_about_reference"}))
    return;
  r.Number(j, "/controller", "damping_ratio", Unit::kSi, kDampingRatio, &c->damping_ratio);
  r.Number(j, "/controller", "null_space_damping_per_s", Unit::kSi, kNullSpaceDampingPerS,
           &c->null_space_damping_per_s);
  r.Bool(j, "/controller", "joint_damping_about_reference", &c->joint_damping_about_reference);
}

// Each built-in method's agent parameters: the task's defaults, with the method's "params" (an
// object of numbers, each a parameter of that agent, finite and at least 0) over them.
void ReadMethodParams(FieldReader& r, const Json& root, const TaskFormat& task, std::vector<MethodSpec>* methods) {
  if (!root.contains("methods") || !root.at("methods").is_array()) return;
  const Json& arr = root.at("methods");
  // ReadMethods kept one MethodSpec per object of the array, in order.
  size_t k = 0;
  for (size_t i = 0; i < arr.size() && k < methods->size(); ++i) {
    if (!arr[i].is_object()) continue;
    MethodSpec& m = (*methods)[k++];
    if (m.agent) continue;
    m.params = task.AgentParams(m.name);  // empty for a name that is no built-in method
    if (!arr[i].contains("params")) continue;
    const std::string ptr = Child(Child("/methods", i), "params");
    const Json& j = arr[i].at("params");
    if (!j.is_object()) {
      r.Error(ptr, "expected an object of the agent's parameters (name: number)");
      continue;
    }
    std::string joined;
    for (const auto& [name, value] : m.params) joined += (joined.empty() ? "" : ", ") + name;
    for (auto it = j.begin(); it != j.end(); ++it) {
      auto p = std::find_if(m.params.begin(), m.params.end(), [&](const auto& kv) { return kv.first == it.key(); });
      if (p == m.params.end()) {
        r.Error(Child(ptr, it.key()), "unknown parameter of the " + task.id() + " " + m.name +
                                          " agent; expected one of: " + joined);
        continue;
      }
      r.Number(j, ptr, it.key(), Unit::kSi, Bounds{0, 1e9}, &p->second);
    }
  }
}

// {"plugin": "lib.so", "params": {…}}: the library must load and implement the agent ABI; or
// {"command": [argv…], "working_dir": …, "timeout_ms": …, "params": {…}}: the process must start
// and answer the protocol's hello.
void ReadExternalAgent(FieldReader& r, const Json& j, const std::string& ptr, const std::string& base_dir,
                       std::optional<ExternalAgentSpec>* out) {
  if (!r.Object(j, ptr, {"plugin", "command", "working_dir", "timeout_ms", "params"})) return;
  ExternalAgentSpec a;
  if (j.contains("plugin") == j.contains("command")) {
    r.Error(ptr, "expected exactly one of \"plugin\" (a shared library) and \"command\" (a process)");
    return;
  }
  if (j.contains("plugin")) {
    ReadScenarioFileField(r, j, ptr, "plugin", base_dir, &a.plugin);
    if (!a.plugin.empty()) {
      const std::string why = CheckAgentPlugin(a.plugin);
      if (!why.empty()) r.Error(Child(ptr, "plugin"), why);
    }
  } else {
    const Json& argv = j.at("command");
    bool ok = argv.is_array() && !argv.empty();
    for (const Json& s : argv) ok = ok && s.is_string() && !s.get<std::string>().empty();
    if (!ok) {
      r.Error(Child(ptr, "command"), "expected a non-empty array of non-empty strings (argv), got " + internal::Excerpt(argv));
    } else {
      for (const Json& s : argv) a.command.push_back(s.get<std::string>());
    }
    a.working_dir = base_dir;
    if (j.contains("working_dir")) {
      std::string dir;
      r.String(j, ptr, "working_dir", true, &dir);
      if (!dir.empty()) a.working_dir = ResolveScenarioPath(base_dir, dir);
    }
    r.Integer(j, ptr, "timeout_ms", 1, 600000, &a.timeout_ms);
    if (ok) {
      const std::string why = CheckAgentProcess(ProcessCommand{a.command, a.working_dir, a.timeout_ms});
      if (!why.empty()) r.Error(Child(ptr, "command"), why);
    }
  }
  if (j.contains("params")) {
    if (!j.at("params").is_object()) {
      r.Error(Child(ptr, "params"), "expected an object (handed to the agent as JSON), got " + internal::Excerpt(j.at("params")));
    } else {
      a.params_json = j.at("params").dump();
    }
  }
  *out = a;
}

}  // namespace kpam2::experiment::internal
