#include "run/merge.h"

#include <cstdio>
#include <filesystem>
#include <map>

#include "common/error.h"
#include "run/sweep.h"
#include "report/tables.h"

namespace kpam2::experiment {
namespace {

namespace fs = std::filesystem;

std::string Describe(const ResultDirInfo& info) {
  return "scenario '" + info.scenario_name + "' (hash " + info.scenario_hash + ")";
}

bool SameDirectory(const std::string& a, const std::string& b) {
  std::error_code ec;
  return fs::exists(a) && fs::exists(b) && fs::equivalent(a, b, ec);
}

// Copies the files of from/sub into to/sub (overwriting).
void CopyTree(const std::string& from, const std::string& to, const std::string& sub) {
  if (!fs::is_directory(from + "/" + sub)) return;
  fs::create_directories(to + "/" + sub);
  fs::copy(from + "/" + sub, to + "/" + sub, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
}

}  // namespace

MergeResult MergeResultDirs(const MergeOptions& o) {
  if (o.dirs.empty()) throw InputError("kpam2 merge", "", "no result directories given");
  std::vector<ResultDirInfo> infos;
  for (const std::string& dir : o.dirs) {
    ResultDirInfo info = InspectResultDir(dir);
    if (!info.has_scenario || !info.has_trials) {
      throw InputError(dir, "", "not a kpam2 result directory (expected scenario.resolved.json and trials.jsonl)");
    }
    if (info.scenario_hash.empty()) {
      throw InputError(dir + "/scenario.resolved.json", "/kpam2/scenario_hash",
                       "no scenario hash recorded (written by an older kpam2): cannot check it is the same scenario");
    }
    if (!infos.empty() && info.scenario_hash != infos.front().scenario_hash) {
      throw InputError(dir, "", "holds results of " + Describe(info) + " but " + infos.front().dir + " holds " +
                                    Describe(infos.front()) + ": shards of different scenarios cannot be merged");
    }
    if (!infos.empty() && (info.version != infos.front().version || info.git_revision != infos.front().git_revision)) {
      std::fprintf(stderr, "kpam2: warning: %s was written by kpam2 %s (git %s), %s by kpam2 %s (git %s)\n",
                   dir.c_str(), info.version.c_str(), info.git_revision.c_str(), infos.front().dir.c_str(),
                   infos.front().version.c_str(), infos.front().git_revision.c_str());
    }
    if (SameDirectory(dir, o.out_dir)) {
      throw InputError(o.out_dir, "--out", "the output directory is one of the directories to merge");
    }
    infos.push_back(std::move(info));
  }

  const std::vector<Job> jobs = ListJobs(infos.front().methods);
  std::map<std::string, std::string> lines, timing, source;
  for (const Job& j : jobs) source[j.id()];  // the ids of the scenario, mapped to where each was found
  for (const ResultDirInfo& info : infos) {
    const std::string path = info.dir + "/trials.jsonl";
    const TrialLines t = ReadTrialLines(path, o.allow_partial);
    if (t.dropped_torn_line) std::fprintf(stderr, "kpam2: warning: %s: dropped a torn last line\n", path.c_str());
    for (size_t i = 0; i < t.records.size(); ++i) {
      const std::string& id = t.records[i].id;
      auto it = source.find(id);
      if (it == source.end()) throw InputError(path, "", "trial \"" + id + "\" is not a trial of the scenario");
      if (!it->second.empty()) {
        throw InputError(path, "", "trial \"" + id + "\" is also in " + it->second +
                                       ": duplicated trials (the same shard given twice, or overlapping shards?)");
      }
      it->second = info.dir;
      lines[id] = t.lines[i];
    }
    for (auto& [id, line] : ReadTimingLines(info.dir + "/timing.jsonl")) {
      const auto it = source.find(id);
      if (it != source.end() && it->second == info.dir) timing[id] = line;
    }
  }
  MergeResult result;
  result.expected = static_cast<int>(jobs.size());
  for (const Job& j : jobs)
    if (!lines.count(j.id())) result.missing.push_back(j.id());
  if (!result.missing.empty()) {
    std::string some;
    for (size_t i = 0; i < result.missing.size() && i < 5; ++i) some += (i ? ", " : "") + result.missing[i];
    if (result.missing.size() > 5) some += ", …";
    const std::string what = std::to_string(result.missing.size()) + " of the " + std::to_string(jobs.size()) +
                             " trials are in none of the directories (" + some + ")";
    if (!o.allow_partial) {
      throw InputError("kpam2 merge", "",
                       what + ": a shard is missing or unfinished; finish it with kpam2 run … --resume, or pass "
                              "--allow-partial");
    }
    std::fprintf(stderr, "kpam2: warning: %s; merging what there is (--allow-partial)\n", what.c_str());
  }

  const auto check_out = [&]() {
    if (fs::exists(o.out_dir + "/trials.jsonl") && !o.overwrite) {
      throw InputError(o.out_dir, "--out", "already holds trials.jsonl; choose another --out, or pass --overwrite to "
                                           "replace it");
    }
  };
  if (o.check_only) {
    check_out();
    return result;
  }
  fs::create_directories(o.out_dir);
  const DirectoryLock lock(o.out_dir);
  check_out();
  RemoveResults(o.out_dir);
  WriteFileAtomically(o.out_dir + "/scenario.resolved.json", WithoutShard(infos.front().scenario_text, infos.front().dir, o.out_dir));
  const std::vector<std::string> written = WriteCanonicalResults(o.out_dir, jobs, lines, timing);
  for (const ResultDirInfo& info : infos) CopyTree(info.dir, o.out_dir, "renders");
  CopyTree(infos.front().dir, o.out_dir, "objects");
  result.records = ParseTrialLines(written, o.out_dir + "/trials.jsonl");
  WriteTables(result.records, o.out_dir);
  return result;
}

}  // namespace kpam2::experiment
