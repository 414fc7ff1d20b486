#include "run/sweep.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "common/error.h"
#include "common/version.h"

namespace kpam2::experiment {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

std::string SystemError(const std::string& what, const std::string& path) {
  return what + " " + path + ": " + std::strerror(errno);
}

// Writes all of `text` to `fd`: one write() unless the kernel takes less.
void WriteAll(int fd, const std::string& text, const std::string& path) {
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(SystemError("cannot write", path));
    }
    done += static_cast<size_t>(n);
  }
}

std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open the file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

bool IsBlank(const std::string& s) { return s.find_first_not_of(" \t\r") == std::string::npos; }

std::string ShardEntry(const Shard& shard) { return ",\n    \"shard\": \"" + shard.ToString() + "\""; }

int CountWholeLines(const std::string& path) {
  const TrialLines t = ReadTrialLines(path, true);
  return static_cast<int>(t.lines.size());
}

}  // namespace

std::string Shard::ToString() const { return std::to_string(index) + "/" + std::to_string(count); }

Shard ParseShard(const std::string& text, const std::string& option) {
  const auto bad = [&]() {
    return InputError("", option, "expected I/N with integers 0 <= I < N (e.g. 0/4), got '" + text + "'");
  };
  const size_t slash = text.find('/');
  if (slash == std::string::npos) throw bad();
  const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
  const auto digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 9 && s.find_first_not_of("0123456789") == std::string::npos;
  };
  if (!digits(a) || !digits(b)) throw bad();
  Shard s{std::stoi(a), std::stoi(b)};
  if (s.count < 1 || s.index >= s.count) throw bad();
  return s;
}

std::string Job::id() const { return method + "/" + std::to_string(index); }

std::vector<Job> ListJobs(const std::vector<MethodSpec>& methods) {
  std::vector<Job> jobs;
  for (const MethodSpec& m : methods)
    for (int i = 0; i < m.trials; ++i) jobs.push_back({static_cast<int>(jobs.size()), m.name, i});
  return jobs;
}

std::vector<Job> ShardJobs(const std::vector<Job>& jobs, const Shard& shard) {
  std::vector<Job> out;
  for (const Job& j : jobs)
    if (j.position % shard.count == shard.index) out.push_back(j);
  return out;
}

AppendOnlyFile::AppendOnlyFile(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(SystemError("cannot open", path));
}

AppendOnlyFile::~AppendOnlyFile() {
  if (fd_ >= 0) ::close(fd_);
}

void AppendOnlyFile::Append(const std::string& text, bool sync) {
  WriteAll(fd_, text, path_);
  if (sync && ::fdatasync(fd_) != 0) throw std::runtime_error(SystemError("cannot sync", path_));
}

void WriteFileAtomically(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(SystemError("cannot create", tmp));
  try {
    WriteAll(fd, content, tmp);
    if (::fsync(fd) != 0) throw std::runtime_error(SystemError("cannot sync", tmp));
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error(SystemError("cannot rename", tmp));
  std::string dir = fs::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);  // best effort: some file systems refuse fsync on directories
    ::close(dfd);
  }
}

DirectoryLock::DirectoryLock(const std::string& dir) {
  fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd_ < 0) throw std::runtime_error(SystemError("cannot open the directory", dir));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK) {
    ::close(fd_);
    fd_ = -1;
    throw InputError(dir, "", "another kpam2 process is writing this result directory");
  }
  // Other errors (e.g. no lock support on the file system) leave the directory unlocked.
}

DirectoryLock::~DirectoryLock() {
  if (fd_ >= 0) ::close(fd_);
}

std::string ResolvedScenarioText(const Scenario& scenario, const Shard& shard, const std::string& dir) {
  std::string text = ResolvedScenarioJson(scenario, dir);
  std::string extra = ",\n    \"scenario_hash\": \"" + ScenarioHash(scenario) + "\"";
  if (!shard.whole()) extra += ShardEntry(shard);
  // The "kpam2" block is the last member: insert before its closing brace.
  const std::string tail = "\n  }\n}\n";
  if (text.size() > tail.size() && text.compare(text.size() - tail.size(), tail.size(), tail) == 0) {
    text.insert(text.size() - tail.size(), extra);
    return text;
  }
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);  // another layout: re-dump
  j["kpam2"]["scenario_hash"] = ScenarioHash(scenario);
  if (!shard.whole()) j["kpam2"]["shard"] = shard.ToString();
  return j.dump(2) + "\n";
}

namespace {

// The resolved text's relative file paths (instances' meshes and keypoint files, agents' plug-ins
// and working directories), relative to `from_dir`, re-expressed relative to `to_dir`.
std::string RebasePaths(std::string text, const std::string& from_dir, const std::string& to_dir) {
  const fs::path from = fs::absolute(from_dir).lexically_normal(), to = fs::absolute(to_dir).lexically_normal();
  if (from == to) return text;
  const nlohmann::json j = nlohmann::json::parse(text);
  const auto rebase = [&](const nlohmann::json& object, const char* key) {
    if (!object.is_object() || !object.contains(key) || !object[key].is_string()) return;
    const std::string v = object[key].get<std::string>();
    if (v.empty() || fs::path(v).is_absolute()) return;
    const std::string w = (from / v).lexically_normal().lexically_relative(to).string();
    const std::string a = "\"" + std::string(key) + "\": " + nlohmann::json(v).dump();
    const std::string b = "\"" + std::string(key) + "\": " + nlohmann::json(w.empty() ? "." : w).dump();
    for (size_t at = text.find(a); at != std::string::npos; at = text.find(a, at + b.size())) text.replace(at, a.size(), b);
  };
  for (const auto& i : j.value("instances", nlohmann::json::array())) {
    rebase(i, "mesh");
    rebase(i, "keypoints");
  }
  for (const auto& m : j.value("methods", nlohmann::json::array())) {
    if (!m.is_object() || !m.contains("agent")) continue;
    rebase(m["agent"], "plugin");
    rebase(m["agent"], "working_dir");
  }
  return text;
}

}  // namespace

std::string WithoutShard(const std::string& in, const std::string& from_dir, const std::string& to_dir) {
  const std::string text = RebasePaths(in, from_dir, to_dir);
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);
  if (!j.contains("kpam2") || !j["kpam2"].contains("shard")) return text;
  const std::string entry = ",\n    \"shard\": " + j["kpam2"]["shard"].dump();
  const size_t at = text.find(entry);
  if (at != std::string::npos) return text.substr(0, at) + text.substr(at + entry.size());
  j["kpam2"].erase("shard");
  return j.dump(2) + "\n";
}

ResultDirInfo InspectResultDir(const std::string& dir) {
  ResultDirInfo info;
  info.dir = dir;
  const std::string scenario_path = dir + "/scenario.resolved.json";
  info.has_trials = fs::exists(dir + "/trials.jsonl");
  info.has_scenario = fs::exists(scenario_path);
  if (!info.has_scenario) return info;
  info.scenario_text = ReadWholeFile(scenario_path);
  const Json j = Json::parse(info.scenario_text, nullptr, false);
  if (!j.is_object()) throw InputError(scenario_path, "", "not a resolved scenario (not a JSON object)");
  try {
    info.scenario_name = j.value("name", "");
    for (const Json& m : j.at("methods")) {
      MethodSpec spec;
      spec.name = m.at("name").get<std::string>();
      spec.trials = m.at("trials").get<int>();
      info.methods.push_back(spec);
    }
    if (j.contains("kpam2")) {
      const Json& k = j["kpam2"];
      info.scenario_hash = k.value("scenario_hash", "");
      info.version = k.value("version", "");
      info.git_revision = k.value("git_revision", "");
      if (k.contains("shard")) info.shard = ParseShard(k["shard"].get<std::string>(), "/kpam2/shard");
    }
  } catch (const Json::exception& e) {
    throw InputError(scenario_path, "", std::string("not a resolved scenario: ") + e.what());
  }
  return info;
}

TrialLines ReadTrialLines(const std::string& path, bool drop_torn_last) {
  TrialLines out;
  if (!fs::exists(path)) return out;
  const std::string text = ReadWholeFile(path);
  std::map<std::string, int> first_line_of_id;
  size_t begin = 0;
  int line_number = 0;
  while (begin < text.size()) {
    ++line_number;
    const size_t newline = text.find('\n', begin);
    const bool terminated = newline != std::string::npos;
    std::string line = text.substr(begin, terminated ? newline - begin : std::string::npos);
    begin = terminated ? newline + 1 : text.size();
    if (IsBlank(line)) continue;
    const bool last = text.find_first_not_of(" \t\r\n", begin) == std::string::npos;
    TrialRecord r;
    try {
      r = FromJsonLine(line, path, line_number);
    } catch (const InputError& e) {
      // A torn write leaves a last line without its newline, or bytes that are not JSON; a whole
      // JSON record with a bad field is bad input, not an interruption.
      const bool torn = !terminated || !Json::accept(line);
      if (!(last && drop_torn_last && torn)) {
        throw InputError(path, e.where(),
                         std::string(terminated ? "" : "partial last line (an interrupted write?): ") + e.detail());
      }
      out.dropped_torn_line = true;
      break;
    }
    const auto [it, inserted] = first_line_of_id.emplace(r.id, line_number);
    if (!inserted) {
      throw InputError(path, "line " + std::to_string(line_number),
                       "duplicate trial id \"" + r.id + "\" (first at line " + std::to_string(it->second) + ")");
    }
    out.lines.push_back(std::move(line));
    out.records.push_back(std::move(r));
  }
  return out;
}

PreviousResults PrepareOutputDir(const Scenario& scenario, const Shard& shard, const std::vector<Job>& jobs,
                                 const std::string& dir, ExistingResults mode) {
  const ResultDirInfo info = InspectResultDir(dir);
  const std::string hash = ScenarioHash(scenario);
  const std::string trials_path = dir + "/trials.jsonl";
  const bool same_scenario = info.has_scenario && info.scenario_hash == hash;
  const std::string theirs = "scenario '" + info.scenario_name + "' (hash " +
                             (info.scenario_hash.empty() ? "unknown" : info.scenario_hash) + ")";
  const std::string ours = "scenario '" + scenario.name + "' (hash " + hash + ")";
  PreviousResults prev;

  if (mode == ExistingResults::kResume && (info.has_scenario || info.has_trials)) {
    if (!info.has_scenario) {
      throw InputError(trials_path, "", "cannot resume: no scenario.resolved.json next to it tells which scenario "
                                        "these trials belong to; use --overwrite or another --out");
    }
    if (!same_scenario) {
      throw InputError(dir, "", "cannot resume: it holds results of " + theirs + ", not of " + ours +
                                    "; use another --out, or --overwrite to replace them");
    }
    if (info.shard.index != shard.index || info.shard.count != shard.count) {
      throw InputError(dir, "", "cannot resume: it holds shard " + info.shard.ToString() + " and this run is shard " +
                                    shard.ToString() + "; resume with --shard " + info.shard.ToString());
    }
    if (info.version != std::string(Version()) || info.git_revision != std::string(GitRevision())) {
      std::fprintf(stderr, "kpam2: warning: %s was started by kpam2 %s (git %s), this is kpam2 %s (git %s): the "
                   "results may mix two versions\n", dir.c_str(), info.version.c_str(), info.git_revision.c_str(),
                   Version(), GitRevision());
    }
    const TrialLines done = ReadTrialLines(trials_path, true);
    if (done.dropped_torn_line) {
      std::fprintf(stderr, "kpam2: warning: %s: dropped a torn last line (an interrupted write); that trial runs "
                   "again\n", trials_path.c_str());
    }
    std::set<std::string> ids;
    for (const Job& j : jobs) ids.insert(j.id());
    for (size_t i = 0; i < done.records.size(); ++i) {
      if (!ids.count(done.records[i].id)) {
        throw InputError(trials_path, "", "cannot resume: trial \"" + done.records[i].id + "\" is not one of the " +
                                              "trials of this scenario and shard");
      }
      prev.trial_lines[done.records[i].id] = done.lines[i];
    }
    for (auto& [id, line] : ReadTimingLines(dir + "/timing.jsonl"))
      if (prev.trial_lines.count(id)) prev.timing_lines[id] = line;
    WriteCanonicalResults(dir, jobs, prev.trial_lines, prev.timing_lines);
    prev.resumed = true;
    return prev;
  }
  if (mode == ExistingResults::kResume) {
    std::fprintf(stderr, "kpam2: nothing to resume in %s: starting a fresh run\n", dir.c_str());
  }
  if (info.has_trials && mode == ExistingResults::kRefuse) {
    if (same_scenario && info.shard.index == shard.index && info.shard.count == shard.count) {
      throw InputError(dir, "", "already holds " + std::to_string(CountWholeLines(trials_path)) + " of the " +
                                    std::to_string(jobs.size()) + " trials of " + ours +
                                    "; pass --resume to run the missing ones, or --overwrite to start over");
    }
    throw InputError(dir, "", "already holds results of " + (info.has_scenario ? theirs : "an unknown scenario") +
                                  (same_scenario ? " as shard " + info.shard.ToString() : ", not of " + ours) +
                                  "; choose another --out, or pass --overwrite to replace them");
  }
  fs::create_directories(dir);
  RemoveResults(dir);
  WriteFileAtomically(dir + "/scenario.resolved.json", ResolvedScenarioText(scenario, shard, dir));
  WriteCanonicalResults(dir, jobs, {}, {});
  return prev;
}

void RemoveResults(const std::string& dir) {
  for (const char* f : {"trials.jsonl", "timing.jsonl", "table.md", "table.csv", "table_instances.csv", "table.tex",
                        "table_wrench_spread.csv"})
    fs::remove(dir + "/" + f);
  fs::remove_all(dir + "/renders");
}

std::map<std::string, std::string> ReadTimingLines(const std::string& path) {
  std::map<std::string, std::string> out;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  while (std::getline(in, line)) {
    const Json j = Json::parse(line, nullptr, false);
    if (j.is_object() && j.contains("id") && j["id"].is_string()) out[j["id"].get<std::string>()] = line;
  }
  return out;
}

std::vector<std::string> WriteCanonicalResults(const std::string& dir, const std::vector<Job>& jobs,
                                               const std::map<std::string, std::string>& trial_lines,
                                               const std::map<std::string, std::string>& timing_lines) {
  std::vector<std::string> lines;
  std::string trials, timing;
  for (const Job& j : jobs) {
    const std::string id = j.id();
    if (auto it = trial_lines.find(id); it != trial_lines.end()) {
      lines.push_back(it->second);
      trials += it->second + "\n";
    }
    if (auto it = timing_lines.find(id); it != timing_lines.end()) timing += it->second + "\n";
  }
  WriteFileAtomically(dir + "/trials.jsonl", trials);
  WriteFileAtomically(dir + "/timing.jsonl", timing);
  return lines;
}

std::vector<TrialRecord> ParseTrialLines(const std::vector<std::string>& lines, const std::string& file) {
  std::vector<TrialRecord> records;
  records.reserve(lines.size());
  for (size_t i = 0; i < lines.size(); ++i) records.push_back(FromJsonLine(lines[i], file, static_cast<int>(i + 1)));
  return records;
}

}  // namespace kpam2::experiment
