// A plug-in agent for the tests (tests/cli/plugin_test.sh) that misbehaves as its params say:
// {"fail": "create" | "step" | "nan" | "segv" | "give_up" | "inputs" | "none"}; "none" holds the
// keypoint where it starts (an impedance command at the first pose) and says done after 0.2 s;
// "give_up" gives up after 0.05 s; "inputs" fails unless it gets the arm's joints and a raw wrist
// reading that carries the held object's weight. Built with
// -DKPAM2_TEST_ABI_VERSION=N it reports that ABI version instead.
#include <cmath>
#include <csignal>
#include <cstring>
#include <string>

#include "agent/kpam2_agent_abi.h"

#ifndef KPAM2_TEST_ABI_VERSION
#define KPAM2_TEST_ABI_VERSION KPAM2_AGENT_ABI_VERSION
#endif

namespace {
struct Faulty {
  std::string fail;
  double X0[16];
  bool started = false;
};
}  // namespace

extern "C" int kpam2_agent_abi_version(void) { return KPAM2_TEST_ABI_VERSION; }

extern "C" void* kpam2_agent_create(const kpam2_trial_info* info, char* error) {
  const std::string params = info->params_json;
  auto* a = new Faulty;
  for (const char* kind : {"create", "step", "nan", "segv", "give_up", "inputs"}) {
    if (params.find(std::string("\"fail\":\"") + kind + "\"") != std::string::npos) a->fail = kind;
  }
  if (a->fail == "create") {
    std::strncpy(error, "asked to fail at create", KPAM2_ERROR_LEN - 1);
    delete a;
    return nullptr;
  }
  return a;
}

extern "C" int kpam2_agent_step(void* agent, const kpam2_agent_input* in, kpam2_agent_output* out, char* error) {
  auto* a = static_cast<Faulty*>(agent);
  if (!a->started) {
    std::memcpy(a->X0, in->keypoints[0].X_NK, sizeof a->X0);
    a->started = true;
  }
  if (a->fail == "step" && in->time_s > 0.05) {
    std::strncpy(error, "asked to fail at a step", KPAM2_ERROR_LEN - 1);
    return 1;
  }
  if (a->fail == "segv" && in->time_s > 0.05) std::raise(SIGSEGV);
  if (a->fail == "inputs") {
    const double f = std::sqrt(in->F_S_S[3] * in->F_S_S[3] + in->F_S_S[4] * in->F_S_S[4] + in->F_S_S[5] * in->F_S_S[5]);
    if (in->num_joints < 7 || !(f > 0.5)) {
      std::strncpy(error, "no joint state or raw wrist reading", KPAM2_ERROR_LEN - 1);
      return 1;
    }
  }
  out->give_up = a->fail == "give_up" && in->time_s > 0.05;
  out->type = KPAM2_COMMAND_IMPEDANCE;
  std::memcpy(out->X_NK_ref, a->X0, sizeof a->X0);
  for (int i = 0; i < 6; ++i) {
    out->stiffness[i] = -1;
    out->damping[i] = -1;
  }
  if (a->fail == "nan" && in->time_s > 0.05) out->F_K[5] = std::nan("");
  out->done = in->time_s > 0.2;
  std::strncpy(out->phase, "hold", KPAM2_NAME_LEN - 1);
  return 0;
}

extern "C" void kpam2_agent_destroy(void* agent) { delete static_cast<Faulty*>(agent); }
