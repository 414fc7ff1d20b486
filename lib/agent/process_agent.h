// An agent in another process (examples/agents/README.md, "The process protocol"): one line of
// JSON per message over the child's stdin and stdout, or, when the agent asks for it at the
// hello, binary frames (a tag, a length, the payload: doubles for the control steps). The
// process is started once per worker thread and command, and reused across trials; a trial
// starts with a "start" message and ends with "end". What crosses is what the plug-in ABI
// carries (agent/kpam2_agent_abi.h).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "agent/plugin_agent.h"  // AgentError, PluginTrial

namespace kpam2 {

constexpr int kAgentProtocolVersion = 1;

struct ProcessCommand {
  std::vector<std::string> argv;  // argv[0] searched on PATH
  std::string working_dir;        // where it runs ("" : here)
  int timeout_ms = 10000;         // for each answer
};

// Starts the command, says hello and expects the protocol version back within the timeout;
// stops it. Returns "" or why it cannot be used.
std::string CheckAgentProcess(const ProcessCommand& command);

// The process's agent for one trial (this thread's process for the command, started if needed).
// Throws AgentError when the process cannot start or refuses the trial; its steps throw
// AgentError when it answers late, exits, or answers what the protocol does not allow.
std::unique_ptr<Agent> MakeProcessAgent(const ProcessCommand& command, const PluginTrial& trial);

}  // namespace kpam2
