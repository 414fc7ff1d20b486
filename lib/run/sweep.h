// Sweeps at scale: the canonical job list and its shards, durable result files, and the checks on
// an existing result directory (refuse, resume or overwrite it). Merging shard directories is in
// merge.h; running the jobs is in runner.h.
//
// Durability. trials.jsonl is append-only while a run is going: each finished trial is one line,
// written with a single write() of the whole line and fdatasync'd, in the order the trials finish.
// After a crash (kill -9, power loss) every line is therefore whole, except possibly the last one,
// which readers in resume mode drop with a warning. When a run ends (complete, interrupted, or
// failed), the file is rewritten in canonical trial order through a temporary file, fsync and
// rename, so the final bytes do not depend on -j, on interruptions or on resumption.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "scenario/scenario.h"
#include "results/trial_record.h"

namespace kpam2::experiment {

// The I-th of N deterministic slices of a scenario's job list: 0 ≤ index < count. {0, 1} is the
// whole list.
struct Shard {
  int index = 0;
  int count = 1;
  bool whole() const { return count == 1; }
  // "I/N".
  std::string ToString() const;
};

// Parses "I/N" (decimal integers, 0 ≤ I < N). Throws InputError naming `option` otherwise.
Shard ParseShard(const std::string& text, const std::string& option = "--shard");

// One trial to run: `method` on the draws of trial `index`.
struct Job {
  int position = 0;  // in the canonical job list
  std::string method;
  int index = 0;
  // "<method>/<index>", the same as TrialRecord::id.
  std::string id() const;
};

// The canonical job list: method by method in scenario order, trial index ascending ("method
// major"). trials.jsonl is always written in this order.
std::vector<Job> ListJobs(const std::vector<MethodSpec>& methods);

// The jobs of `shard`: those whose canonical position k has k mod count == index, in order.
std::vector<Job> ShardJobs(const std::vector<Job>& jobs, const Shard& shard);

// A file opened for appending. Each Append is one write() of the whole buffer (repeated only if
// the kernel writes less), optionally followed by fdatasync. Throws std::runtime_error on errors.
class AppendOnlyFile {
 public:
  explicit AppendOnlyFile(const std::string& path);
  ~AppendOnlyFile();
  AppendOnlyFile(const AppendOnlyFile&) = delete;
  AppendOnlyFile& operator=(const AppendOnlyFile&) = delete;
  void Append(const std::string& text, bool sync);

 private:
  std::string path_;
  int fd_ = -1;
};

// Replaces `path` by `content` atomically: writes path.tmp, fsyncs it, renames it over path and
// fsyncs the directory. Throws std::runtime_error on errors.
void WriteFileAtomically(const std::string& path, const std::string& content);

// An exclusive advisory lock (flock) on a directory, held while the object lives, so that two
// processes never write the same result directory. Throws InputError when another holds it.
class DirectoryLock {
 public:
  explicit DirectoryLock(const std::string& dir);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

// The resolved scenario as a run writes it to scenario.resolved.json: ResolvedScenarioJson plus,
// in its "kpam2" block, "scenario_hash" (ScenarioHash) and, for a shard, "shard": "I/N". The files
// it names are relative to `dir`, where it is written.
std::string ResolvedScenarioText(const Scenario& scenario, const Shard& shard, const std::string& dir);

// `text` (a ResolvedScenarioText written to `from_dir`) without its shard entry, the files it
// names relative to `to_dir`: the resolved scenario of the whole run, to be written there.
std::string WithoutShard(const std::string& text, const std::string& from_dir, const std::string& to_dir);

// What DIR/scenario.resolved.json says about the run that wrote DIR.
struct ResultDirInfo {
  std::string dir;
  bool has_scenario = false;   // DIR/scenario.resolved.json exists
  bool has_trials = false;     // DIR/trials.jsonl exists
  std::string scenario_text;   // the file's text
  std::string scenario_name;
  std::string scenario_hash;   // recorded hash ("" when the file has none)
  Shard shard;                 // recorded shard (whole when none)
  std::string version;         // kpam2 version and git revision that wrote it
  std::string git_revision;
  std::vector<MethodSpec> methods;  // the scenario's methods (names and trial counts)
};

// Reads DIR/scenario.resolved.json (if present). Throws InputError when it exists but cannot be
// read or parsed.
ResultDirInfo InspectResultDir(const std::string& dir);

// The lines of a trials.jsonl, each with its parsed record, in file order.
struct TrialLines {
  std::vector<std::string> lines;  // without the newline
  std::vector<TrialRecord> records;
  bool dropped_torn_line = false;  // the last line was torn (see ReadTrialLines) and dropped
};

// Reads `path` (a missing file is empty). Blank lines are skipped. When `drop_torn_last` is set,
// a bad last line that lacks its newline or is not JSON — an interrupted write — is dropped (and
// reported in the result); otherwise (and for a whole JSON line with a bad field) it is an error. A malformed line elsewhere or an id seen
// twice throws InputError naming the file and the line.
TrialLines ReadTrialLines(const std::string& path, bool drop_torn_last);

// What to do when the output directory already holds trials.jsonl.
enum class ExistingResults {
  kRefuse,     // exit 2: suggest --resume (same scenario) or --overwrite / another --out
  kResume,     // keep the finished trials of the same scenario and shard, run the rest
  kOverwrite,  // delete the previous results and start over
};

// The finished trials found in an output directory when resuming, by trial id.
struct PreviousResults {
  std::map<std::string, std::string> trial_lines;   // id → its trials.jsonl line (no newline)
  std::map<std::string, std::string> timing_lines;  // id → its timing.jsonl line (no newline)
  bool resumed = false;                             // there was a run to resume
};

// Gets `dir` ready for a run of `jobs` (the shard's) of `scenario`: refuses (InputError) a
// directory holding trials.jsonl unless told to resume or overwrite; when resuming, checks that
// the recorded scenario hash and shard are this run's, reads the finished trials (dropping a torn
// last line with a warning on stderr) and rewrites trials.jsonl and timing.jsonl canonically;
// otherwise deletes previous results and writes scenario.resolved.json. Only a refusal writes
// nothing.
PreviousResults PrepareOutputDir(const Scenario& scenario, const Shard& shard, const std::vector<Job>& jobs,
                                 const std::string& dir, ExistingResults mode);

// Deletes what a run writes into `dir` that depends on the trials: trials.jsonl, timing.jsonl,
// the tables and renders/ (a fresh run or merge into a directory given --overwrite).
void RemoveResults(const std::string& dir);

// timing.jsonl lines (no newline) by trial id; lines that do not parse are skipped.
std::map<std::string, std::string> ReadTimingLines(const std::string& path);

// Writes dir/trials.jsonl and dir/timing.jsonl atomically with the lines of `jobs` present in the
// maps, in the order of `jobs`. Returns the trials.jsonl lines written.
std::vector<std::string> WriteCanonicalResults(const std::string& dir, const std::vector<Job>& jobs,
                                               const std::map<std::string, std::string>& trial_lines,
                                               const std::map<std::string, std::string>& timing_lines);

// Parses trials.jsonl lines (as written) back into records; `file` names them in errors.
std::vector<TrialRecord> ParseTrialLines(const std::vector<std::string>& lines, const std::string& file);

}  // namespace kpam2::experiment
