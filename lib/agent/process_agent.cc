#include "agent/process_agent.h"

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>

namespace kpam2 {
namespace {

using Json = nlohmann::json;

// One child process and its pipes.
class Child {
 public:
  // Starts `command` in `working_dir` (argv[0] searched on PATH), its stdin and stdout ours.
  Child(const std::vector<std::string>& command, const std::string& working_dir, int timeout_ms)
      : timeout_ms_(timeout_ms) {
    static std::once_flag once;
    std::call_once(once, [] { ::signal(SIGPIPE, SIG_IGN); });  // a dead agent is an error, not a signal
    int in[2], out[2];
    if (::pipe2(in, O_CLOEXEC) != 0) throw AgentError("cannot create the agent's pipes");
    if (::pipe2(out, O_CLOEXEC) != 0) {
      ::close(in[0]);
      ::close(in[1]);
      throw AgentError("cannot create the agent's pipes");
    }
    std::vector<char*> argv;
    for (const auto& a : command) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, in[0], 0);
    posix_spawn_file_actions_adddup2(&actions, out[1], 1);
    if (!working_dir.empty()) posix_spawn_file_actions_addchdir_np(&actions, working_dir.c_str());
    const int e = ::posix_spawnp(&pid_, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(in[0]);
    ::close(out[1]);
    to_ = in[1];
    from_ = out[0];
    if (e != 0) {
      pid_ = -1;
      throw AgentError("cannot start \"" + command[0] + "\": " + std::strerror(e));
    }
  }
  ~Child() {
    if (to_ >= 0) ::close(to_);  // EOF on its stdin: a well-behaved agent exits
    if (from_ >= 0) ::close(from_);
    if (pid_ > 0) {
      for (int i = 0; i < 50 && ::waitpid(pid_, nullptr, WNOHANG) == 0; ++i) ::usleep(2000);
      if (::waitpid(pid_, nullptr, WNOHANG) == 0) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, nullptr, 0);
      }
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  bool alive() const { return alive_; }

  void Send(const std::string& line) {
    const std::string text = line + "\n";
    size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::write(to_, text.data() + done, text.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) Fail("the agent process stopped reading (it exited?)");
      done += static_cast<size_t>(n);
    }
  }

  // The next line, within the timeout.
  std::string Receive() {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms_);
    for (;;) {
      const size_t nl = buffer_.find('\n');
      if (nl != std::string::npos) {
        std::string line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        return line;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) Fail("the agent did not answer within " + std::to_string(timeout_ms_) + " ms");
      pollfd p{from_, POLLIN, 0};
      const int ready = ::poll(&p, 1, static_cast<int>(left.count()));
      if (ready < 0 && errno == EINTR) continue;
      if (ready == 0) continue;
      char chunk[65536];
      const ssize_t n = ::read(from_, chunk, sizeof chunk);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) Fail("the agent process exited");
      buffer_.append(chunk, static_cast<size_t>(n));
    }
  }

  Json Ask(const Json& message) {
    Send(message.dump());
    const std::string line = Receive();
    Json answer = Json::parse(line, nullptr, false);
    if (!answer.is_object()) Fail("the agent answered with what is not a JSON object: " + line.substr(0, 200));
    if (answer.contains("error")) {
      const Json& e = answer.at("error");
      throw AgentError("the agent reported: " + (e.is_string() ? e.get<std::string>() : e.dump()));
    }
    return answer;
  }

  [[noreturn]] void Fail(const std::string& why) {
    alive_ = false;
    throw AgentError(why);
  }

 private:
  int timeout_ms_;
  pid_t pid_ = -1;
  int to_ = -1, from_ = -1;
  std::string buffer_;
  bool alive_ = true;
};

// This thread's processes, by command (a process is one worker's: trials run one at a time on it).
std::shared_ptr<Child> ThreadChild(const ProcessCommand& command) {
  thread_local std::map<std::pair<std::vector<std::string>, std::string>, std::shared_ptr<Child>> children;
  auto& c = children[{command.argv, command.working_dir}];
  if (!c || !c->alive()) {
    c.reset();
    c = std::make_shared<Child>(command.argv, command.working_dir, command.timeout_ms);
    const Json hello = c->Ask(Json{{"type", "hello"}, {"protocol", kAgentProtocolVersion}});
    if (hello.value("protocol", -1) != kAgentProtocolVersion)
      c->Fail("the agent speaks protocol " + hello.value("protocol", Json(nullptr)).dump() + ", kpam2 " +
              std::to_string(kAgentProtocolVersion));
  }
  return c;
}

Json Array(const double* v, int n) {
  Json a = Json::array();
  for (int i = 0; i < n; ++i) a.push_back(v[i]);
  return a;
}

void Numbers(Child& c, const Json& j, const char* key, int n, double* out, bool required) {
  if (!j.contains(key)) {
    if (required) c.Fail(std::string("the agent's command lacks \"") + key + "\"");
    return;
  }
  const Json& a = j.at(key);
  if (!a.is_array() || static_cast<int>(a.size()) != n) c.Fail(std::string("\"") + key + "\" is not " + std::to_string(n) + " numbers");
  for (int i = 0; i < n; ++i) {
    if (!a[i].is_number()) throw AgentError(std::string("the agent returned a non-finite or non-numeric \"") + key + "\"");
    out[i] = a[i].get<double>();
    if (!std::isfinite(out[i])) throw AgentError(std::string("the agent returned a non-finite \"") + key + "\"");
  }
}

class ProcessAgent final : public Agent {
 public:
  explicit ProcessAgent(std::shared_ptr<Child> child) : child_(std::move(child)) {}
  ~ProcessAgent() override {
    try {
      if (child_->alive()) child_->Send(Json{{"type", "end"}}.dump());
    } catch (const AgentError&) {
    }
  }

  AgentOutput Step(const AgentInput& in) override {
    Json m{{"type", "step"}, {"t", in.time_s}, {"dt", in.dt_s}};
    Json kps = Json::array();
    for (const auto& k : in.keypoints_N) {
      const Eigen::Matrix4d X = k.X_WK.matrix();
      kps.push_back(Json{{"name", k.name}, {"X_NK", Array(X.data(), 16)}});
    }
    m["keypoints"] = kps;
    m["F_K_K"] = Array(in.F_K_K.data(), 6);
    m["F_S_S"] = Array(in.F_S_S.data(), 6);
    m["q"] = Array(in.q.data(), static_cast<int>(in.q.size()));
    m["v"] = Array(in.v.data(), static_cast<int>(in.v.size()));
    const Json a = child_->Ask(m);
    AgentOutput out;
    KeypointCommand& c = out.command_N;
    const std::string type = a.value("type", "");
    if (type == "twist") {
      c.type = KeypointCommand::Type::kTwist;
    } else if (type == "wrench") {
      c.type = KeypointCommand::Type::kWrench;
    } else if (type == "impedance") {
      c.type = KeypointCommand::Type::kImpedance;
    } else {
      child_->Fail("the agent's command has no type twist, wrench or impedance: " + a.dump().substr(0, 200));
    }
    Numbers(*child_, a, "V_NK", 6, c.V_WK_W.data(), type == "twist");
    Numbers(*child_, a, "F_K", 6, c.F_K_W.data(), type == "wrench");
    Numbers(*child_, a, "stiffness", 6, c.stiffness.data(), false);
    Numbers(*child_, a, "damping", 6, c.damping.data(), false);
    if (type == "impedance") {
      Eigen::Matrix4d X;
      Numbers(*child_, a, "X_NK_ref", 16, X.data(), true);
      c.X_WK_ref.matrix() = X;
    }
    out.done = a.value("done", false);
    out.give_up = a.value("give_up", false);
    out.phase = a.value("phase", "");
    return out;
  }

 private:
  std::shared_ptr<Child> child_;
};

}  // namespace

std::string CheckAgentProcess(const ProcessCommand& command) {
  if (command.argv.empty() || command.argv[0].empty()) return "expected a command: a non-empty array of strings";
  try {
    Child c(command.argv, command.working_dir, command.timeout_ms);
    const Json hello = c.Ask(Json{{"type", "hello"}, {"protocol", kAgentProtocolVersion}});
    if (hello.value("protocol", -1) != kAgentProtocolVersion)
      return "the agent speaks protocol " + hello.value("protocol", Json(nullptr)).dump() + "; this kpam2 speaks " +
             std::to_string(kAgentProtocolVersion);
  } catch (const AgentError& e) {
    return std::string("the agent process \"") + command.argv[0] + "\" did not start the protocol: " + e.what();
  }
  return "";
}

std::unique_ptr<Agent> MakeProcessAgent(const ProcessCommand& command, const PluginTrial& t) {
  std::shared_ptr<Child> c = ThreadChild(command);
  Json params = Json::parse(t.params_json, nullptr, false);
  c->Ask(Json{{"type", "start"}, {"task", t.task}, {"method", t.method}, {"instance", t.instance},
              {"trial", t.trial}, {"seed", t.seed}, {"params", params}});
  return std::make_unique<ProcessAgent>(c);
}

}  // namespace kpam2
