#include "agent/plugin_agent.h"

#include <dlfcn.h>

#include <cmath>
#include <cstring>
#include <map>
#include <mutex>

#include "agent/kpam2_agent_abi.h"

namespace kpam2 {

struct PluginLibrary {
  void* handle = nullptr;
  int (*version)() = nullptr;
  void* (*create)(const kpam2_trial_info*, char*) = nullptr;
  int (*step)(void*, const kpam2_agent_input*, kpam2_agent_output*, char*) = nullptr;
  void (*destroy)(void*) = nullptr;
  std::string error;  // why it cannot be used; empty: ready
};

namespace {

// Libraries stay loaded for the process (agents of several trials and threads share one).
const PluginLibrary& Load(const std::string& path) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<PluginLibrary>> loaded;
  std::lock_guard<std::mutex> lock(mutex);
  auto& slot = loaded[path];
  if (slot) return *slot;
  slot = std::make_unique<PluginLibrary>();
  PluginLibrary& lib = *slot;
  lib.handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!lib.handle) {
    const char* e = dlerror();
    lib.error = std::string("cannot load the agent plug-in: ") + (e ? e : "dlopen failed");
    return lib;
  }
  const auto sym = [&](const char* name) {
    void* p = dlsym(lib.handle, name);
    if (!p && lib.error.empty()) lib.error = std::string("the plug-in does not export ") + name + " (agent/kpam2_agent_abi.h)";
    return p;
  };
  lib.version = reinterpret_cast<int (*)()>(sym("kpam2_agent_abi_version"));
  lib.create = reinterpret_cast<void* (*)(const kpam2_trial_info*, char*)>(sym("kpam2_agent_create"));
  lib.step = reinterpret_cast<int (*)(void*, const kpam2_agent_input*, kpam2_agent_output*, char*)>(sym("kpam2_agent_step"));
  lib.destroy = reinterpret_cast<void (*)(void*)>(sym("kpam2_agent_destroy"));
  if (lib.error.empty() && lib.version() != KPAM2_AGENT_ABI_VERSION) {
    lib.error = "the plug-in implements agent ABI version " + std::to_string(lib.version()) + "; this kpam2 expects " +
                std::to_string(KPAM2_AGENT_ABI_VERSION);
  }
  return lib;
}

void ToArray(const Isometry3& X, double* out) {
  Eigen::Map<Eigen::Matrix4d> m(out);
  m = X.matrix();
}

Isometry3 FromArray(const double* a) {
  Isometry3 X;
  X.matrix() = Eigen::Map<const Eigen::Matrix4d>(a);
  return X;
}

class PluginAgent final : public Agent {
 public:
  PluginAgent(const PluginLibrary& lib, void* agent) : lib_(lib), agent_(agent) {}
  ~PluginAgent() override { lib_.destroy(agent_); }

  AgentOutput Step(const AgentInput& in) override {
    kpam2_agent_input a{};
    a.time_s = in.time_s;
    a.dt_s = in.dt_s;
    a.num_keypoints = static_cast<int>(std::min<size_t>(in.keypoints_N.size(), KPAM2_MAX_KEYPOINTS));
    for (int k = 0; k < a.num_keypoints; ++k) {
      std::strncpy(a.keypoints[k].name, in.keypoints_N[k].name.c_str(), KPAM2_NAME_LEN - 1);
      ToArray(in.keypoints_N[k].X_WK, a.keypoints[k].X_NK);
    }
    for (int i = 0; i < 6; ++i) {
      a.F_K_K[i] = in.F_K_K[i];
      a.F_S_S[i] = in.F_S_S[i];
    }
    a.num_joints = static_cast<int>(std::min<Eigen::Index>(in.q.size(), KPAM2_MAX_JOINTS));
    for (int i = 0; i < a.num_joints; ++i) {
      a.q[i] = in.q[i];
      a.v[i] = i < in.v.size() ? in.v[i] : 0.0;
    }
    kpam2_agent_output o{};
    char error[KPAM2_ERROR_LEN] = {0};
    if (lib_.step(agent_, &a, &o, error) != 0) {
      error[KPAM2_ERROR_LEN - 1] = '\0';
      throw AgentError(std::string("the agent plug-in's step failed: ") + (error[0] ? error : "(no message)"));
    }
    AgentOutput out;
    KeypointCommand& c = out.command_N;
    switch (o.type) {
      case KPAM2_COMMAND_TWIST: c.type = KeypointCommand::Type::kTwist; break;
      case KPAM2_COMMAND_WRENCH: c.type = KeypointCommand::Type::kWrench; break;
      case KPAM2_COMMAND_IMPEDANCE: c.type = KeypointCommand::Type::kImpedance; break;
      default: throw AgentError("the agent plug-in returned the unknown command type " + std::to_string(o.type));
    }
    for (int i = 0; i < 6; ++i) {
      c.V_WK_W[i] = o.V_NK[i];
      c.F_K_W[i] = o.F_K[i];
      c.stiffness[i] = o.stiffness[i];
      c.damping[i] = o.damping[i];
    }
    c.X_WK_ref = FromArray(o.X_NK_ref);
    bool finite = c.V_WK_W.allFinite() && c.F_K_W.allFinite() && c.stiffness.allFinite() && c.damping.allFinite();
    if (c.type == KeypointCommand::Type::kImpedance) finite = finite && c.X_WK_ref.matrix().allFinite();
    if (!finite) throw AgentError("the agent plug-in returned a non-finite command");
    o.phase[KPAM2_NAME_LEN - 1] = '\0';
    out.phase = o.phase;
    out.done = o.done != 0;
    out.give_up = o.give_up != 0;
    return out;
  }

 private:
  const PluginLibrary& lib_;
  void* agent_;
};

}  // namespace

std::string CheckAgentPlugin(const std::string& path) { return Load(path).error; }

std::unique_ptr<Agent> MakePluginAgent(const std::string& path, const PluginTrial& t) {
  const PluginLibrary& lib = Load(path);
  if (!lib.error.empty()) throw AgentError(lib.error + " (" + path + ")");
  const kpam2_trial_info info{t.task.c_str(), t.method.c_str(), t.instance.c_str(), t.params_json.c_str(), t.trial,
                              t.seed};
  char error[KPAM2_ERROR_LEN] = {0};
  void* agent = lib.create(&info, error);
  if (!agent) {
    error[KPAM2_ERROR_LEN - 1] = '\0';
    throw AgentError(std::string("the agent plug-in could not start: ") + (error[0] ? error : "(no message)"));
  }
  return std::make_unique<PluginAgent>(lib, agent);
}

}  // namespace kpam2
