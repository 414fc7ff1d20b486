// The paper's closed-loop insertion agent (lib/agent/insertion_agent.h) behind the plug-in ABI
// (lib/agent/kpam2_agent_abi.h): run as a method {"agent": {"plugin": ".../libkpam2_insertion_plugin.so"}}
// it gives the same records as the built-in closed_loop, which shows that the ABI carries
// everything the agent needs. A starting point for a C++ agent of your own.
#include <cstring>
#include <exception>

#include "agent/insertion_agent.h"
#include "agent/kpam2_agent_abi.h"

namespace {

kpam2::Isometry3 Pose(const double* X) {
  kpam2::Isometry3 out;
  out.matrix() = Eigen::Map<const Eigen::Matrix4d>(X);
  return out;
}

}  // namespace

extern "C" int kpam2_agent_abi_version(void) { return KPAM2_AGENT_ABI_VERSION; }

extern "C" void* kpam2_agent_create(const kpam2_trial_info*, char*) { return new kpam2::InsertionAgent(); }

extern "C" int kpam2_agent_step(void* agent, const kpam2_agent_input* in, kpam2_agent_output* out, char* error) {
  try {
    kpam2::AgentInput a;
    a.time_s = in->time_s;
    a.dt_s = in->dt_s;
    for (int k = 0; k < in->num_keypoints; ++k) a.keypoints_N.push_back({in->keypoints[k].name, Pose(in->keypoints[k].X_NK)});
    for (int i = 0; i < 6; ++i) a.F_K_K[i] = in->F_K_K[i];
    const kpam2::AgentOutput o = static_cast<kpam2::InsertionAgent*>(agent)->Step(a);
    const kpam2::KeypointCommand& c = o.command_N;
    out->type = c.type == kpam2::KeypointCommand::Type::kTwist    ? KPAM2_COMMAND_TWIST
                : c.type == kpam2::KeypointCommand::Type::kWrench ? KPAM2_COMMAND_WRENCH
                                                                  : KPAM2_COMMAND_IMPEDANCE;
    for (int i = 0; i < 6; ++i) {
      out->V_NK[i] = c.V_WK_W[i];
      out->F_K[i] = c.F_K_W[i];
      out->stiffness[i] = c.stiffness[i];
      out->damping[i] = c.damping[i];
    }
    Eigen::Map<Eigen::Matrix4d>(out->X_NK_ref) = c.X_WK_ref.matrix();
    out->done = o.done ? 1 : 0;
    std::strncpy(out->phase, o.phase.c_str(), KPAM2_NAME_LEN - 1);
    return 0;
  } catch (const std::exception& e) {
    std::strncpy(error, e.what(), KPAM2_ERROR_LEN - 1);
    return 1;
  }
}

extern "C" void kpam2_agent_destroy(void* agent) { delete static_cast<kpam2::InsertionAgent*>(agent); }
