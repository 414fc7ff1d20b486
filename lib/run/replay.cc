#include "run/replay.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/version.h"
#include "render/png_writer.h"
#include "run/sweep.h"

namespace kpam2::experiment {
namespace {

namespace fs = std::filesystem;
using OJson = nlohmann::ordered_json;

// The job of `id` in the scenario's job list.
Job FindJob(const Scenario& s, const std::string& id, const std::string& dir) {
  const std::vector<Job> jobs = ListJobs(s.methods);
  const auto it = std::find_if(jobs.begin(), jobs.end(), [&](const Job& j) { return j.id() == id; });
  if (it == jobs.end()) {
    std::string trials;
    for (const MethodSpec& m : s.methods) {
      trials += (trials.empty() ? "" : ", ") + m.name + "/0" + (m.trials > 1 ? "–" + std::to_string(m.trials - 1) : "");
    }
    throw InputError(dir, "TRIAL_ID", "'" + id + "' is not a trial of the run's scenario (its trials: " + trials + ")");
  }
  return *it;
}

}  // namespace

std::string FirstDifference(const std::string& stored, const std::string& now) {
  if (stored == now) return "";
  const OJson a = OJson::parse(stored, nullptr, false);
  const OJson b = OJson::parse(now, nullptr, false);
  if (a.is_object() && b.is_object()) {
    for (const auto& [key, value] : a.items()) {
      if (!b.contains(key)) return key + ": " + value.dump() + " stored, missing now";
      if (b[key].dump() != value.dump()) return key + ": " + value.dump() + " stored, " + b[key].dump() + " now";
    }
    for (const auto& [key, value] : b.items()) {
      if (!a.contains(key)) return key + ": not stored, " + value.dump() + " now";
    }
  }
  size_t at = 0;
  while (at < stored.size() && at < now.size() && stored[at] == now[at]) ++at;
  return "the bytes differ from byte " + std::to_string(at) + " on";
}

ReplayResult ReplayTrial(const ReplayOptions& o) {
  // Everything about the input is checked before anything is written.
  const ResultDirInfo info = InspectResultDir(o.dir);
  if (!info.has_scenario || !info.has_trials) {
    throw InputError(o.dir, "", "not a kpam2 result directory (expected scenario.resolved.json and trials.jsonl)");
  }
  const std::string scenario_path = o.dir + "/scenario.resolved.json";
  const std::string trials_path = o.dir + "/trials.jsonl";
  const Scenario s = LoadScenario(scenario_path, o.objects_dir);
  const Job job = FindJob(s, o.trial_id, o.dir);
  const TrialLines stored = ReadTrialLines(trials_path, true);
  ReplayResult result;
  for (size_t i = 0; i < stored.records.size(); ++i) {
    if (stored.records[i].id == o.trial_id) result.stored_line = stored.lines[i];
  }
  if (result.stored_line.empty()) {
    throw InputError(trials_path, "", "trial '" + o.trial_id + "' is not recorded here (another shard, or not run yet?)");
  }
  if (!info.scenario_hash.empty() && info.scenario_hash != ScenarioHash(s)) {
    result.notes.push_back("the resolved scenario loads with hash " + ScenarioHash(s) + ", not the recorded " +
                           info.scenario_hash + " (the scenario format changed since the run?)");
  }
  if (!info.git_revision.empty() && info.git_revision != GitRevision()) {
    result.notes.push_back(o.dir + " was written by kpam2 " + info.version + " (git " + info.git_revision +
                           "); this is kpam2 " + Version() + " (git " + GitRevision() + ")");
  }

  const std::string stem = JobFileStem(job);
  result.out_dir = o.dir + "/replay/" + stem;
  fs::remove_all(result.out_dir);  // a previous replay's files
  fs::create_directories(result.out_dir + "/objects");
  const TrialResources resources = BuildTrialResources(s, result.out_dir + "/objects");
  JobArtifacts artifacts;
  artifacts.render = o.render;
  artifacts.render_dir = result.out_dir;
  artifacts.video_fps = o.video_fps;
  if (o.log) artifacts.log_path = result.out_dir + "/" + stem + ".csv";
  artifacts.log_every = o.log_every;
  result.record = RunJobTrial(s, resources, job, artifacts, nullptr).record;
  render::FlushPendingWrites();
  result.new_line = ToJsonLine(result.record);
  WriteFileAtomically(result.out_dir + "/trial.jsonl", result.new_line + "\n");
  result.identical = result.new_line == result.stored_line;
  result.first_difference = FirstDifference(result.stored_line, result.new_line);
  for (const char* suffix : {".mp4", "_first.png", "_contact.png", "_last.png", ".csv"}) {
    const std::string path = result.out_dir + "/" + stem + suffix;
    if (fs::exists(path)) result.files.push_back(path);
  }
  return result;
}

}  // namespace kpam2::experiment
