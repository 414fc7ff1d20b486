// An agent from a shared library implementing the C ABI of agent/kpam2_agent_abi.h.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "agent/agent.h"

namespace kpam2 {

// An agent failed (a plug-in's error, a non-finite command): the trial's failure `agent_error`.
class AgentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct PluginLibrary;  // a loaded library and its resolved functions (process lifetime)

// Loads `path` (once per process; later calls share it) and checks its ABI version. Returns an
// empty string, or why it cannot be used (missing, not a library, a symbol missing, another ABI
// version) — for the scenario's error at its pointer.
std::string CheckAgentPlugin(const std::string& path);

struct PluginTrial {
  std::string task, method, instance, params_json = "{}";
  int trial = 0;
  unsigned long long seed = 0;
};

// The plug-in's agent for one trial. Throws AgentError when the library cannot be loaded or its
// create fails.
std::unique_ptr<Agent> MakePluginAgent(const std::string& path, const PluginTrial& trial);

}  // namespace kpam2
