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

// Bytes an agent wrote, fit for a message: printable ASCII as it is, the rest escaped.
std::string Printable(const std::string& bytes) {
  std::string out;
  for (unsigned char c : bytes) {
    if (c >= 0x20 && c < 0x7f) {
      out.push_back(static_cast<char>(c));
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    }
  }
  return out;
}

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

  void Send(const std::string& line) { Write(line + "\n"); }

  void Write(const std::string& text) {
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
    size_t nl;
    while ((nl = buffer_.find('\n')) == std::string::npos) Fill(deadline);
    std::string line = buffer_.substr(0, nl);
    buffer_.erase(0, nl + 1);
    return line;
  }

  // A message: one JSON line, or with the binary framing a frame "JSON" + length + text.
  void SendText(const std::string& text) {
    if (binary_) {
      SendFrame("JSON", text.data(), text.size());
    } else {
      Send(text);
    }
  }

  // One frame (the binary framing): a 4-byte tag, the payload's byte count as a little-endian
  // uint32, the payload.
  void SendFrame(const char* tag, const void* payload, size_t bytes) {
    std::string frame(tag, 4);
    const uint32_t n = static_cast<uint32_t>(bytes);
    for (int i = 0; i < 4; ++i) frame.push_back(static_cast<char>((n >> (8 * i)) & 0xff));
    frame.append(static_cast<const char*>(payload), bytes);
    Write(frame);
  }

  // The next frame's tag and payload, within the timeout.
  std::pair<std::string, std::string> ReceiveFrame() {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms_);
    while (buffer_.size() < 8) Fill(deadline);
    std::string tag = buffer_.substr(0, 4);
    uint32_t n = 0;
    for (int i = 0; i < 4; ++i) n |= static_cast<uint32_t>(static_cast<unsigned char>(buffer_[4 + i])) << (8 * i);
    if (tag != "JSON" && tag != "CMND") Fail("the agent answered with a frame tagged \"" + Printable(tag) + "\", not JSON or CMND");
    if (n > (1u << 20)) Fail("the agent's frame claims " + std::to_string(n) + " bytes");
    while (buffer_.size() < 8 + n) Fill(deadline);
    std::string payload = buffer_.substr(8, n);
    buffer_.erase(0, 8 + n);
    return {tag, payload};
  }

  Json Ask(const Json& message) {
    SendText(message.dump());
    std::string line;
    if (binary_) {
      auto [tag, payload] = ReceiveFrame();
      if (tag != "JSON") Fail("the agent answered a " + message.value("type", std::string()) + " message with a " + tag + " frame");
      line = std::move(payload);
    } else {
      line = Receive();
    }
    return Parse(line);
  }

  // An answer in JSON: an object, or the agent's error.
  Json Parse(const std::string& line) {
    Json answer = Json::parse(line, nullptr, false);
    if (!answer.is_object()) Fail("the agent answered with what is not a JSON object: " + Printable(line.substr(0, 200)));
    if (answer.contains("error")) {
      const Json& e = answer.at("error");
      throw AgentError("the agent reported: " + (e.is_string() ? e.get<std::string>() : e.dump()));
    }
    return answer;
  }

  void set_binary(bool binary) { binary_ = binary; }
  bool binary() const { return binary_; }

  [[noreturn]] void Fail(const std::string& why) {
    alive_ = false;
    throw AgentError(why);
  }

 private:
  // Reads what the agent has written so far into the buffer, waiting until the deadline.
  void Fill(std::chrono::steady_clock::time_point deadline) {
    for (;;) {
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
      return;
    }
  }

  bool binary_ = false;
  int timeout_ms_;
  pid_t pid_ = -1;
  int to_ = -1, from_ = -1;
  std::string buffer_;
  bool alive_ = true;
};

// Says hello: the protocol version, and the framing the agent chose for the steps ("json", the
// default, or "binary"). Returns "" or why the agent cannot be used.
std::string Hello(Child& c) {
  const Json hello = c.Ask(Json{{"type", "hello"}, {"protocol", kAgentProtocolVersion}, {"framings", {"json", "binary"}}});
  if (hello.value("protocol", -1) != kAgentProtocolVersion)
    return "the agent speaks protocol " + hello.value("protocol", Json(nullptr)).dump() + "; this kpam2 speaks " +
           std::to_string(kAgentProtocolVersion);
  const Json framing = hello.value("framing", Json("json"));
  if (framing != "json" && framing != "binary")
    return "the agent asks for the framing " + framing.dump() + "; this kpam2 speaks \"json\" and \"binary\"";
  c.set_binary(framing == "binary");
  return "";
}

// This thread's processes, by command (a process is one worker's: trials run one at a time on it).
std::shared_ptr<Child> ThreadChild(const ProcessCommand& command) {
  thread_local std::map<std::pair<std::vector<std::string>, std::string>, std::shared_ptr<Child>> children;
  auto& c = children[{command.argv, command.working_dir}];
  if (!c || !c->alive()) {
    c.reset();
    c = std::make_shared<Child>(command.argv, command.working_dir, command.timeout_ms);
    const std::string why = Hello(*c);
    if (!why.empty()) c->Fail(why);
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
      if (child_->alive()) child_->SendText(Json{{"type", "end"}}.dump());
    } catch (const AgentError&) {
    }
  }

  AgentOutput Step(const AgentInput& in) override { return child_->binary() ? BinaryStep(in) : JsonStep(in); }

 private:
  // The binary framing's step (examples/agents/README.md): a STEP frame of little-endian doubles
  // t, dt, the keypoint count, each X_NK (16, column-major), F_K_K, F_S_S, the joint count, q, v;
  // the answer a CMND frame of doubles type (0 twist, 1 wrench, 2 impedance), done, give_up,
  // V_NK, F_K, stiffness, damping, X_NK_ref, then the phase's UTF-8 bytes.
  AgentOutput BinaryStep(const AgentInput& in) {
    std::vector<double> m{in.time_s, in.dt_s, static_cast<double>(in.keypoints_N.size())};
    for (const auto& k : in.keypoints_N) {
      const Eigen::Matrix4d X = k.X_WK.matrix();
      m.insert(m.end(), X.data(), X.data() + 16);
    }
    m.insert(m.end(), in.F_K_K.data(), in.F_K_K.data() + 6);
    m.insert(m.end(), in.F_S_S.data(), in.F_S_S.data() + 6);
    m.push_back(static_cast<double>(in.q.size()));
    m.insert(m.end(), in.q.data(), in.q.data() + in.q.size());
    m.insert(m.end(), in.v.data(), in.v.data() + in.v.size());
    child_->SendFrame("STEP", m.data(), m.size() * sizeof(double));
    auto [tag, payload] = child_->ReceiveFrame();
    if (tag == "JSON") {
      child_->Parse(payload);  // throws the agent's error
      child_->Fail("the agent answered a step with a JSON frame that is not an error");
    }
    constexpr size_t kNumbers = 3 + 4 * 6 + 16;
    if (payload.size() < kNumbers * sizeof(double))
      child_->Fail("the agent's CMND frame has " + std::to_string(payload.size()) + " bytes, fewer than " +
                   std::to_string(kNumbers * sizeof(double)));
    double a[kNumbers];
    std::memcpy(a, payload.data(), sizeof a);
    for (size_t i = 0; i < kNumbers; ++i)
      if (!std::isfinite(a[i])) throw AgentError("the agent returned a non-finite number (CMND double " + std::to_string(i) + ")");
    AgentOutput out;
    KeypointCommand& c = out.command_N;
    if (a[0] == 0) {
      c.type = KeypointCommand::Type::kTwist;
    } else if (a[0] == 1) {
      c.type = KeypointCommand::Type::kWrench;
    } else if (a[0] == 2) {
      c.type = KeypointCommand::Type::kImpedance;
    } else {
      child_->Fail("the agent's CMND type is " + std::to_string(a[0]) + ", not 0 (twist), 1 (wrench) or 2 (impedance)");
    }
    out.done = a[1] != 0;
    out.give_up = a[2] != 0;
    std::memcpy(c.V_WK_W.data(), a + 3, 6 * sizeof(double));
    std::memcpy(c.F_K_W.data(), a + 9, 6 * sizeof(double));
    std::memcpy(c.stiffness.data(), a + 15, 6 * sizeof(double));
    std::memcpy(c.damping.data(), a + 21, 6 * sizeof(double));
    if (c.type == KeypointCommand::Type::kImpedance) {
      Eigen::Matrix4d X;
      std::memcpy(X.data(), a + 27, 16 * sizeof(double));
      c.X_WK_ref.matrix() = X;
    }
    out.phase = Printable(payload.substr(kNumbers * sizeof(double)));
    return out;
  }

  AgentOutput JsonStep(const AgentInput& in) {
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

  std::shared_ptr<Child> child_;
};

}  // namespace

std::string CheckAgentProcess(const ProcessCommand& command) {
  if (command.argv.empty() || command.argv[0].empty()) return "expected a command: a non-empty array of strings";
  try {
    Child c(command.argv, command.working_dir, command.timeout_ms);
    const std::string why = Hello(c);
    if (!why.empty()) return why;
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
